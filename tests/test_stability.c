/* lambda_max and the step-size margin (physics.md §8). */
#include "testlib.h"

#include "softdisk/integrate.h"
#include "softdisk/packing.h"
#include "softdisk/stability.h"

#include <gsl/gsl_eigen.h>
#include <gsl/gsl_matrix.h>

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
    assert_int_equal(sd_stability_estimate(s, &p, 0.3, 500, &st, &err), SD_OK);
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
                    /* The pass with sign = 1 came first and set fp; cppcheck
                     * does not follow the order of the two passes. */
                    /* cppcheck-suppress uninitvar */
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

/* The largest eigenvalue of the dense Hessian of s (GSL's symmetric
 * eigensolver on the 2N x 2N matrix built column by column from
 * Hessian-vector products), and its smallest one. */
static void exact_extremes(const struct sd_state *s, const struct sd_pairs *p,
                           double *lmax, double *lmin)
{
    const size_t N = s->N, M = 2 * N;
    gsl_matrix *H = gsl_matrix_alloc(M, M);
    gsl_vector *ev = gsl_vector_alloc(M);
    gsl_eigen_symm_workspace *w = gsl_eigen_symm_alloc(M);
    double *vx = calloc(N, sizeof *vx), *vy = calloc(N, sizeof *vy);
    double *wx = malloc(N * sizeof *wx), *wy = malloc(N * sizeof *wy);
    size_t c, i;
    for (c = 0; c < M; c++) {
        (c % 2 ? vy : vx)[c / 2] = 1.0;
        sd_stability_hessian_apply(s, p, vx, vy, wx, wy);
        (c % 2 ? vy : vx)[c / 2] = 0.0;
        for (i = 0; i < N; i++) {
            gsl_matrix_set(H, 2 * i, c, wx[i]);
            gsl_matrix_set(H, 2 * i + 1, c, wy[i]);
        }
    }
    assert_int_equal(gsl_eigen_symm(H, ev, w), GSL_SUCCESS);
    *lmax = gsl_vector_max(ev);
    *lmin = gsl_vector_min(ev);
    gsl_eigen_symm_free(w);
    gsl_vector_free(ev);
    gsl_matrix_free(H);
    free(vx);
    free(vy);
    free(wx);
    free(wy);
}

/* How reliable the estimate is: against the exact largest eigenvalue of
 * the dense Hessian, on jammed packings of both potentials, periodic and
 * strained affinely by 0.37 without relaxation (a state far from a
 * minimum, whose Hessian has negative eigenvalues down to -1.36), N = 64
 * and 256. The largest Ritz value never exceeds lambda_max; measured, it
 * is within 3e-11 of it in 14 to 33 Lanczos steps in every case here.
 * Power iteration, used before, converged to the eigenvalue of largest
 * magnitude: -1.09 for the sheared Hertzian N = 64 state, whose
 * lambda_max is 0.557, a negative "margin" for an unstable dt. */
static void test_stability_estimate_against_dense_eigensolver(void **state)
{
    static const size_t Ns[] = {64, 256};
    int pot;
    size_t q;
    (void)state;
    for (q = 0; q < 2; q++)
        for (pot = 0; pot < 2; pot++) {
            int sheared;
            for (sheared = 0; sheared < 2; sheared++) {
                struct sd_state *s = sd_test_packing(
                    Ns[q], 0.9137, (enum sd_potential)pot, 40 + (uint64_t)q, 0);
                struct sd_error err;
                struct sd_pairs p;
                struct sd_stability st;
                double lmax, lmin;
                if (sheared) {
                    s->box.lees_edwards = 1;
                    assert_int_equal(
                        sd_box_set_shear(&s->box, 0.37, 0.37 * s->box.L, &err),
                        SD_OK);
                }
                sd_cells_pairs_init(&p);
                assert_int_equal(sd_cells_pairs_brute(s, 0.0, &p, &err), SD_OK);
                assert_int_equal(
                    sd_stability_estimate(s, &p, 0.85, 1000, &st, &err), SD_OK);
                exact_extremes(s, &p, &lmax, &lmin);
                print_message("N %zu %s%s: lambda_max %.6g exact %.6g "
                              "(rel %.2g, %zu iterations), lambda_min %.3g\n",
                              Ns[q], pot ? "hertzian" : "harmonic",
                              sheared ? " sheared" : "", st.lambda_max, lmax,
                              (lmax - st.lambda_max) / lmax, st.iterations,
                              lmin);
                assert_true(st.lambda_max <= lmax * (1.0 + 1e-12));
                sd_assert_close(st.lambda_max, lmax, 1e-9, 0);
                sd_cells_pairs_free(&p);
                sd_state_free(s);
            }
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
    struct sd_drive d = {.scene = &sd_scene_ss, .gdot = 1e-3};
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
        cmocka_unit_test(test_stability_estimate_against_dense_eigensolver),
        cmocka_unit_test(test_stability_huge_step_stops_on_overlap),
    };
    return cmocka_run_group_tests_name("stability", tests, NULL, NULL);
}
