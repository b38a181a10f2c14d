/* lambda_max and the step-size margin (SPEC §8). */
#include "testlib.h"

#include "softdisk/integrate.h"
#include "softdisk/packing.h"
#include "softdisk/stability.h"

static void test_stability_two_disks_closed_form(void **state)
{
    /* Two harmonic disks, d = 2: the relative normal mode has eigenvalue
     * 2 U'' = 2/d^2 = 0.5 (the tangential one is negative, 2 U'/r). */
    struct sd_state *s = sd_state_alloc(2);
    struct sd_error err;
    struct sd_pairs p;
    struct sd_stability st;
    (void)state;
    assert_int_equal(sd_box_init(&s->box, 20.0, 0, &err), SD_OK);
    s->a[0] = s->a[1] = 1.0;
    s->x[0] = 10.875;
    s->x[1] = 9.125;
    s->y[0] = s->y[1] = 10.0;
    sd_cells_pairs_init(&p);
    assert_int_equal(sd_cells_pairs_brute(s, 0.0, &p, &err), SD_OK);
    assert_int_equal(sd_stability_estimate(s, &p, 0.3, 500, &st, &err),
                     SD_OK);
    sd_assert_close(st.lambda_max, 0.5, 1e-6, 0);
    sd_assert_close(st.margin, 0.075, 1e-6, 0);
    sd_cells_pairs_free(&p);
    sd_state_free(s);
}

static void test_stability_hessian_product_is_force_derivative(void **state)
{
    /* H v = -(F(r + h v) - F(r - h v)) / (2h), both potentials. */
    int pot;
    (void)state;
    for (pot = 0; pot < 2; pot++) {
        struct sd_state *s = sd_test_random_state(
            60, 0.9, (enum sd_potential)pot, 1, 95 + (uint64_t)pot);
        struct sd_state *t = sd_state_alloc(60);
        struct sd_error err;
        struct sd_pairs p;
        double vx[60], vy[60], wx[60], wy[60], fp[120], scale = 0.0;
        const double h = 1e-7;
        size_t i;
        int sign;
        s->box.offset = 0.4 * s->box.L;
        for (i = 0; i < 60; i++) {
            vx[i] = sin(1.3 * (double)i);
            vy[i] = cos(0.7 * (double)i);
        }
        sd_cells_pairs_init(&p);
        assert_int_equal(sd_cells_pairs_brute(s, 0.0, &p, &err), SD_OK);
        sd_stability_hessian_apply(s, &p, vx, vy, wx, wy);
        for (sign = 1; sign >= -1; sign -= 2) {
            struct sd_forces *f;
            assert_int_equal(sd_state_copy(t, s, &err), SD_OK);
            for (i = 0; i < 60; i++) {
                t->x[i] += sign * h * vx[i];
                t->y[i] += sign * h * vy[i];
                sd_box_wrap(&t->box, &t->x[i], &t->y[i]);
            }
            f = sd_test_forces_brute(t, 0);
            for (i = 0; i < 60; i++) {
                if (sign == 1) {
                    fp[2 * i] = f->fx[i];
                    fp[2 * i + 1] = f->fy[i];
                } else {
                    fp[2 * i] = -(fp[2 * i] - f->fx[i]) / (2 * h);
                    fp[2 * i + 1] = -(fp[2 * i + 1] - f->fy[i]) / (2 * h);
                }
            }
            sd_force_free(f);
        }
        for (i = 0; i < 60; i++)
            scale = fmax(scale, fmax(fabs(wx[i]), fabs(wy[i])));
        for (i = 0; i < 60; i++) {
            sd_assert_close(wx[i], fp[2 * i], 0, 1e-6 * scale);
            sd_assert_close(wy[i], fp[2 * i + 1], 0, 1e-6 * scale);
        }
        sd_cells_pairs_free(&p);
        sd_state_free(s);
        sd_state_free(t);
    }
}

static void test_stability_huge_step_stops_on_overlap(void **state)
{
    /* Euler at dt = 30 shears a packing by gdot y dt ~ 1 r0 in one step:
     * the overlap bound stops it, naming step and disks, before any
     * non-finite value. */
    struct sd_packing_params par;
    struct sd_packing_report rep;
    struct sd_state *s = NULL;
    struct sd_error err;
    struct sd_integrate *in;
    struct sd_drive d = {.scene = SD_SCENE_SS, .gdot = 1e-3};
    enum sd_status st = SD_OK;
    int step;
    (void)state;
    sd_packing_defaults(&par);
    par.N = 128;
    par.seed = 96;
    assert_int_equal(sd_packing_make(&par, &s, &rep, NULL, &err), SD_OK);
    s->box.lees_edwards = 1;
    in = sd_integrate_alloc(s, SD_INTEGRATOR_EULER, 30.0, 0.4, &err);
    for (step = 0; step < 100 && st == SD_OK; step++) {
        st = sd_integrate_forces(in, s, &d, 0, &err);
        if (st == SD_OK)
            st = sd_integrate_advance(in, s, &d, &err);
    }
    print_message("stopped after %d steps: %s\n", step, err.msg);
    assert_int_equal(st, SD_EBOUND);
    assert_non_null(strstr(err.msg, "use a smaller dt"));
    assert_non_null(strstr(err.msg, "disks"));
    assert_int_equal(sd_state_validate(s, &err), SD_OK);
    sd_integrate_free(in);
    sd_state_free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stability_two_disks_closed_form),
        cmocka_unit_test(test_stability_hessian_product_is_force_derivative),
        cmocka_unit_test(test_stability_huge_step_stops_on_overlap),
    };
    return cmocka_run_group_tests_name("stability", tests, NULL, NULL);
}
