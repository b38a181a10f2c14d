/* Jammed packings (physics.md §7). */
#include "softdisk/packing.h"

#include "softdisk/cells.h"
#include "softdisk/force.h"
#include "softdisk/observe.h"
#include "softdisk/rng.h"

#include <math.h>

void sd_packing_defaults(struct sd_packing_params *par)
{
    par->N = 1024;
    par->phi = 0.9;
    par->potential = SD_POTENTIAL_HARMONIC;
    par->seed = 1;
    par->ftol = 1e-13;
    par->max_iter = 10000000u;
    sd_fire_defaults(&par->fire);
}

enum sd_status sd_packing_measure(const struct sd_state *s,
                                  struct sd_packing_report *rep,
                                  struct sd_error *err)
{
    struct sd_pairs pairs;
    struct sd_forces *f = NULL;
    struct sd_contacts c;
    enum sd_status st;
    sd_cells_pairs_init(&pairs);
    st = sd_cells_pairs_cell(s, 0.0, &pairs, err);
    if (st != SD_OK)
        goto out;
    f = sd_force_alloc(s, err);
    if (f == NULL) {
        st = err ? err->code : SD_ENOMEM;
        goto out;
    }
    st = sd_force_compute(s, &pairs, SD_FORCE_ALL, f, err);
    if (st != SD_OK)
        goto out;
    st = sd_observe_contacts(s, &pairs, NULL, &c, err);
    if (st != SD_OK)
        goto out;
    rep->max_force = sd_force_max(f);
    rep->energy_per_disk = f->energy / (double)s->N;
    rep->p0 = sd_observe_pressure(f);
    rep->sigma = sd_observe_shear_stress(f);
    rep->z = c.z;
    rep->z_no_rattlers = c.z_no_rattlers;
    rep->rattlers = c.rattlers;
    rep->contacts = c.contacts;
out:
    sd_force_free(f);
    sd_cells_pairs_free(&pairs);
    return st;
}

enum sd_status sd_packing_make(const struct sd_packing_params *par,
                               struct sd_state **out,
                               struct sd_packing_report *rep, FILE *log,
                               struct sd_error *err)
{
    struct sd_state *s = NULL;
    struct sd_fire *fire = NULL;
    gsl_rng *r = NULL;
    enum sd_status st = SD_OK;
    *out = NULL;
    if (!(par->ftol > 0.0 && isfinite(par->ftol)))
        SD_RETURN_ERROR(err, SD_EINVAL, "ftol = %.17g must be positive",
                        par->ftol);
    s = sd_state_alloc(par->N);
    if (s == NULL)
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for %zu disks", par->N);
    st = sd_state_init_mixture(s, par->phi, par->potential, 0, err);
    if (st != SD_OK)
        goto out;
    r = sd_rng_alloc(par->seed, SD_RNG_POSITIONS, err);
    if (r == NULL) {
        st = SD_ENOMEM;
        goto out;
    }
    sd_rng_positions(r, s);
    fire = sd_fire_alloc(s, &par->fire, err);
    if (fire == NULL) {
        st = err ? err->code : SD_ENOMEM;
        goto out;
    }
    st = sd_fire_minimize(fire, s, par->ftol, par->max_iter, log, err);
    if (st != SD_OK)
        goto out;
    st = sd_packing_measure(s, rep, err);
    if (st != SD_OK)
        goto out;
    rep->iterations = fire->iter;
    s->p0 = rep->p0;
out:
    gsl_rng_free(r);
    sd_fire_free(fire);
    if (st != SD_OK) {
        sd_state_free(s);
        return st;
    }
    *out = s;
    return SD_OK;
}
