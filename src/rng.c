/* The RNG and its seed derivation (SPEC §6, docs/rng.md). */
#include "softdisk/rng.h"

uint64_t sd_rng_splitmix64(uint64_t z)
{
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

unsigned long sd_rng_derive(uint64_t seed, enum sd_rng_stream stream)
{
    uint64_t z = seed + ((uint64_t)stream + 1u) * UINT64_C(0x9E3779B97F4A7C15);
    return (unsigned long)(sd_rng_splitmix64(z) >> 32);
}

gsl_rng *sd_rng_alloc(uint64_t seed, enum sd_rng_stream stream,
                      struct sd_error *err)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    if (r == NULL) {
        sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                     "no memory for the random number generator");
        return NULL;
    }
    gsl_rng_set(r, sd_rng_derive(seed, stream));
    return r;
}

void sd_rng_positions(gsl_rng *r, struct sd_state *s)
{
    size_t i;
    for (i = 0; i < s->N; i++) {
        s->x[i] = s->box.L * gsl_rng_uniform(r);
        s->y[i] = s->box.L * gsl_rng_uniform(r);
        sd_box_wrap(&s->box, &s->x[i], &s->y[i]);
    }
}
