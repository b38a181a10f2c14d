/* Writes labelled regression goldens of the dynamics in hex floats:
 *   golden_ss      -> golden/integrate/ss_heun_n64_200.txt: 200 Heun steps
 *                     of simple shear from a fixed FIRE packing;
 *   golden_ss srf  -> golden/integrate/cpv_heun_n64_200.txt: 200 Heun steps
 *                     of SRF-CPV from the same packing.
 * Parameters must match tests/test_golden.c. */
#include "softdisk/integrate.h"
#include "softdisk/packing.h"
#include "softdisk/rng.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv)
{
    const int srf = argc > 1 && strcmp(argv[1], "srf") == 0;
    struct sd_packing_params par;
    struct sd_packing_report rep;
    struct sd_state *s = NULL;
    struct sd_error err;
    struct sd_integrate *in;
    struct sd_drive d = {.scene = &sd_scene_ss, .gdot = 3.7e-3};
    size_t i;
    int k;
    sd_packing_defaults(&par);
    par.N = 64;
    par.phi = 0.9137;
    par.seed = 20261212;
    if (sd_packing_make(&par, &s, &rep, NULL, &err) != SD_OK)
        return 1;
    if (srf) {
        gsl_rng *r = sd_rng_alloc(20261212, SD_RNG_DIRECTIONS, &err);
        s->nx = malloc(64 * sizeof *s->nx);
        s->ny = malloc(64 * sizeof *s->ny);
        if (r == NULL || s->nx == NULL || s->ny == NULL ||
            sd_rng_directions(r, 64, s->nx, s->ny, &err) != SD_OK)
            return 1;
        gsl_rng_free(r);
        d.scene = &sd_scene_cpv;
        d.vpar = 1.3e-3;
        d.nx = s->nx;
        d.ny = s->ny;
    } else {
        s->box.lees_edwards = 1;
    }
    in = sd_integrate_alloc(s, SD_INTEGRATOR_HEUN, 0.1, 0.4, &err);
    if (in == NULL)
        return 1;
    for (k = 0; k < 200; k++)
        if (sd_integrate_forces(in, s, &d, 0, &err) != SD_OK ||
            sd_integrate_advance(in, s, &d, &err) != SD_OK)
            return 1;
    printf("# softdisk regression golden (produced by softdisk itself; pins "
           "behaviour, proves nothing)\n"
           "# command: make golden (tools/golden_ss.c)\n"
           "# scene: %s, N 64, phi 0.9137, harmonic, FIRE packing seed "
           "20261212, heun, dt 0.1, %s, skin 0.4, 200 steps\n"
           "# GSL 2.7.1, gsl_rng_mt19937; tolerance: exact (hex floats)\n",
           srf ? "srf-cpv" : "ss",
           srf ? "vpar 1.3e-3, directions seed 20261212" : "gdot 3.7e-3");
    if (srf)
        printf("f %a\n", in->fself1);
    else
        printf("gamma %a\noffset %a\n", s->box.gamma, s->box.offset);
    for (i = 0; i < s->N; i++)
        printf("disk %zu %a %a\n", i, s->x[i], s->y[i]);
    sd_integrate_free(in);
    sd_state_free(s);
    return 0;
}
