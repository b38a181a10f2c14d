/* The RNG and its seed derivation (physics.md §6, docs/rng.md). */
#include "testlib.h"

#include "softdisk/rng.h"

#include <math.h>

static void test_rng_mt19937_reference_output(void **state)
{
    /* The first output of MT19937 seeded with 5489 is 3499211612
     * (Matsumoto & Nishimura's reference; also std::mt19937's 1st value). */
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    (void)state;
    gsl_rng_set(r, 5489);
    assert_int_equal(gsl_rng_get(r), 3499211612UL);
    gsl_rng_free(r);
}

static void test_rng_splitmix64_reference_output(void **state)
{
    /* splitmix64 with state 0: the first output mixes 0x9E3779B97F4A7C15
     * and is 0xE220A8397B1DCDAF (Vigna's reference implementation). */
    (void)state;
    assert_true(sd_rng_splitmix64(UINT64_C(0x9E3779B97F4A7C15)) ==
                UINT64_C(0xE220A8397B1DCDAF));
    /* So seed 0, stream 0 derives the upper half, 0xE220A839. */
    assert_true(sd_rng_derive(0, SD_RNG_POSITIONS) == 0xE220A839UL);
}

static void test_rng_streams_differ_and_repeat(void **state)
{
    struct sd_error err;
    gsl_rng *a = sd_rng_alloc(7, SD_RNG_POSITIONS, &err);
    gsl_rng *b = sd_rng_alloc(7, SD_RNG_POSITIONS, &err);
    gsl_rng *c = sd_rng_alloc(7, SD_RNG_DIRECTIONS, &err);
    int k, same_c = 0;
    (void)state;
    for (k = 0; k < 1000; k++) {
        unsigned long va = gsl_rng_get(a), vb = gsl_rng_get(b);
        assert_true(va == vb);
        same_c += va == gsl_rng_get(c);
    }
    assert_true(same_c < 3);
    assert_true(sd_rng_derive(7, SD_RNG_POSITIONS) !=
                sd_rng_derive(8, SD_RNG_POSITIONS));
    gsl_rng_free(a);
    gsl_rng_free(b);
    gsl_rng_free(c);
}

static void test_rng_positions_inside_box(void **state)
{
    struct sd_state *s =
        sd_test_random_state(20000, 0.9, SD_POTENTIAL_HARMONIC, 0, 11);
    size_t i;
    double mx = 0.0;
    (void)state;
    for (i = 0; i < s->N; i++) {
        assert_true(s->x[i] >= 0.0 && s->x[i] < s->box.L);
        assert_true(s->y[i] >= 0.0 && s->y[i] < s->box.L);
        mx += s->x[i];
    }
    /* Uniform: the mean is L/2 within 5 standard errors L/sqrt(12 N). */
    mx /= (double)s->N;
    sd_assert_close(mx, 0.5 * s->box.L, 0,
                    5.0 * s->box.L / sqrt(12.0 * (double)s->N));
    sd_state_free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rng_mt19937_reference_output),
        cmocka_unit_test(test_rng_splitmix64_reference_output),
        cmocka_unit_test(test_rng_streams_differ_and_repeat),
        cmocka_unit_test(test_rng_positions_inside_box),
    };
    return cmocka_run_group_tests_name("rng", tests, NULL, NULL);
}
