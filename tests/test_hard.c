/* Hard numerical cases (reliability): long strain, shear reversals, the
 * smallest box, CPV at zero velocity. The others (dt above the limit,
 * coincident disks, a start at phi = 0.95, Hertzian continuity, the
 * fixed-point bound) are tested next to their modules; docs/reliability.md
 * lists them all. */
#include "testlib.h"

#include "softdisk/integrate.h"
#include "softdisk/packing.h"
#include "softdisk/rng.h"

static void assert_forces_are_brute(const struct sd_state *s,
                                    const struct sd_forces *f)
{
    struct sd_forces *fb = sd_test_forces_brute(s, 0);
    size_t i;
    for (i = 0; i < s->N; i++) {
        sd_assert_bits_equal(f->fx[i], fb->fx[i]);
        sd_assert_bits_equal(f->fy[i], fb->fy[i]);
    }
    sd_force_free(fb);
}

static void test_hard_offset_after_a_million_strain_units(void **state)
{
    /* 1.37 million strain steps of 0.731: gamma ~ 1e6, the reduced offset
     * stays in [0, L) at every step, and the pair set and forces at the
     * end equal brute force. */
    struct sd_state *s =
        sd_test_random_state(300, 0.9, SD_POTENTIAL_HARMONIC, 1, 121);
    struct sd_error err;
    struct sd_pairs pc, pb;
    struct sd_forces *f = sd_force_alloc(s, &err);
    uint64_t *kc, *kb;
    size_t k, nc, nb;
    (void)state;
    for (k = 0; k < 1370000; k++) {
        sd_box_shear(&s->box, 0.731);
        assert_true(s->box.offset >= 0.0 && s->box.offset < s->box.L);
    }
    assert_true(s->box.gamma > 1e6);
    sd_cells_pairs_init(&pc);
    sd_cells_pairs_init(&pb);
    assert_int_equal(sd_cells_pairs_cell(s, 0.4, &pc, &err), SD_OK);
    assert_int_equal(sd_cells_pairs_brute(s, 0.4, &pb, &err), SD_OK);
    nc = sd_test_pair_keys(&pc, s->N, &kc);
    nb = sd_test_pair_keys(&pb, s->N, &kb);
    assert_int_equal(nc, nb);
    assert_memory_equal(kc, kb, nc * sizeof *kc);
    assert_int_equal(sd_force_compute(s, &pc, 0, f, &err), SD_OK);
    assert_forces_are_brute(s, f);
    free(kc);
    free(kb);
    sd_cells_pairs_free(&pc);
    sd_cells_pairs_free(&pb);
    sd_force_free(f);
    sd_state_free(s);
}

static struct sd_state *packing(size_t N, double phi, uint64_t seed)
{
    return sd_test_packing(N, phi, SD_POTENTIAL_HARMONIC, seed, 0);
}

static void test_hard_shear_rate_changing_sign_mid_run(void **state)
{
    /* gdot = +-0.02 flipping every 300 steps: the Verlet list and forces
     * stay exact (checked every 25 steps) and the strain comes back. */
    struct sd_state *s = packing(200, 0.9, 122);
    struct sd_drive d = {.scene = &sd_scene_ss, .gdot = 0.02};
    struct sd_error err;
    struct sd_integrate *in;
    int step;
    (void)state;
    s->box.lees_edwards = 1;
    in = sd_integrate_alloc(s, SD_INTEGRATOR_HEUN, 0.1, 0.4, &err);
    for (step = 0; step < 3000; step++) {
        if (step % 300 == 0 && step > 0)
            d.gdot = -d.gdot;
        assert_int_equal(sd_integrate_forces(in, s, &d, 0, &err), SD_OK);
        if (step % 25 == 0)
            assert_forces_are_brute(s, in->f1);
        assert_int_equal(sd_integrate_advance(in, s, &d, &err), SD_OK);
    }
    /* Five reversals after 10 legs of 30 strain units: back to ~0. */
    sd_assert_close(s->box.gamma, 0.0, 0, 1e-12);
    sd_integrate_free(in);
    sd_state_free(s);
}

static void test_hard_smallest_box_accepted(void **state)
{
    /* L = 2 (d_max + skin) exactly is accepted, a hair less refused; in
     * the smallest box 500 Heun steps under shear keep forces exact. */
    struct sd_state *s = sd_state_alloc(6);
    struct sd_drive d = {.scene = &sd_scene_ss, .gdot = 0.01};
    struct sd_error err;
    struct sd_integrate *in;
    const double skin = 0.3, L = 2.0 * (2.8 + skin);
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    size_t i;
    int step;
    (void)state;
    gsl_rng_set(r, 123);
    assert_int_equal(sd_box_init(&s->box, nextafter(L, 0.0), 1, &err), SD_OK);
    for (i = 0; i < 6; i++)
        s->a[i] = (i % 2) ? 1.4 : 1.0;
    assert_null(sd_cells_alloc(s, skin, &err));
    assert_int_equal(err.code, SD_EBOX);
    assert_int_equal(sd_box_init(&s->box, L, 1, &err), SD_OK);
    for (i = 0; i < 6; i++) {
        s->x[i] = L * gsl_rng_uniform(r);
        s->y[i] = L * gsl_rng_uniform(r);
    }
    in = sd_integrate_alloc(s, SD_INTEGRATOR_HEUN, 0.1, skin, &err);
    assert_non_null(in);
    in->max_overlap = 1.0;
    for (step = 0; step < 500; step++) {
        assert_int_equal(sd_integrate_forces(in, s, &d, 0, &err), SD_OK);
        assert_forces_are_brute(s, in->f1);
        assert_int_equal(sd_integrate_advance(in, s, &d, &err), SD_OK);
    }
    sd_integrate_free(in);
    gsl_rng_free(r);
    sd_state_free(s);
}

static void test_hard_cpv_at_zero_parallel_velocity(void **state)
{
    /* vpar = 0: f keeps v_par at zero at both stages of every step; no
     * non-finite value; f settles below 1e-3 eps/r0. */
    struct sd_state *s =
        sd_test_packing(128, 0.925, SD_POTENTIAL_HARMONIC, 124, 1);
    struct sd_drive d = {.scene = &sd_scene_cpv, .vpar = 0.0};
    struct sd_error err;
    struct sd_integrate *in;
    int step;
    (void)state;
    d.nx = s->nx;
    d.ny = s->ny;
    in = sd_integrate_alloc(s, SD_INTEGRATOR_HEUN, 0.1, 0.4, &err);
    for (step = 0; step < 3000; step++) {
        double v = 0.0, scale = 0.0;
        size_t i;
        assert_int_equal(sd_integrate_forces(in, s, &d, 0, &err), SD_OK);
        for (i = 0; i < s->N; i++) {
            v += in->k1x[i] * s->nx[i] + in->k1y[i] * s->ny[i];
            scale += fabs(in->f1->fx[i]) + fabs(in->f1->fy[i]);
        }
        assert_true(isfinite(in->fself1));
        sd_assert_close(v / (double)s->N, 0.0, 0,
                        8.0 * 0x1p-52 * (scale + fabs(in->fself1) * 128.0));
        assert_int_equal(sd_integrate_advance(in, s, &d, &err), SD_OK);
        /* Stage 2 of Heun, with its own self-force. */
        v = 0.0;
        for (i = 0; i < s->N; i++)
            v += in->k2x[i] * s->nx[i] + in->k2y[i] * s->ny[i];
        assert_true(isfinite(in->fself2));
        sd_assert_close(v / (double)s->N, 0.0, 0,
                        8.0 * 0x1p-52 * (scale + fabs(in->fself2) * 128.0));
    }
    assert_true(fabs(in->fself1) < 1e-3);
    sd_integrate_free(in);
    sd_state_free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hard_offset_after_a_million_strain_units),
        cmocka_unit_test(test_hard_shear_rate_changing_sign_mid_run),
        cmocka_unit_test(test_hard_smallest_box_accepted),
        cmocka_unit_test(test_hard_cpv_at_zero_parallel_velocity),
    };
    return cmocka_run_group_tests_name("hard", tests, NULL, NULL);
}
