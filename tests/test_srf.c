/* Self random force scenes (physics.md §3, §5, §6): directions, CSF and CPV. */
#include "testlib.h"

#include "softdisk/integrate.h"
#include "softdisk/io.h"
#include "softdisk/packing.h"
#include "softdisk/rng.h"
#include "softdisk/run.h"

static void test_srf_directions_sum_to_zero_exactly(void **state)
{
    /* For many N and seeds: the components are multiples of 2^-52 whose
     * integer sums are zero, and |n_i|^2 = 1 within 8 ulps. */
    const size_t Ns[] = {2, 3, 5, 16, 64, 257, 1024, 4096, 65536};
    uint64_t seed;
    size_t k;
    (void)state;
    for (k = 0; k < sizeof Ns / sizeof Ns[0]; k++)
        for (seed = 1; seed <= 5; seed++) {
            const size_t N = Ns[k];
            double *nx = malloc(N * sizeof *nx), *ny = malloc(N * sizeof *ny);
            struct sd_error err;
            gsl_rng *r = sd_rng_alloc(seed, SD_RNG_DIRECTIONS, &err);
            uint64_t sx = 0, sy = 0;
            size_t i;
            assert_int_equal(sd_rng_directions(r, N, nx, ny, &err), SD_OK);
            for (i = 0; i < N; i++) {
                double qx = nx[i] * 0x1p52, qy = ny[i] * 0x1p52;
                assert_true(qx == floor(qx) && qy == floor(qy));
                sx += (uint64_t)(int64_t)qx;
                sy += (uint64_t)(int64_t)qy;
                sd_assert_close(nx[i] * nx[i] + ny[i] * ny[i], 1.0, 0,
                                8 * 0x1p-52);
            }
            assert_true(sx == 0 && sy == 0);
            gsl_rng_free(r);
            free(nx);
            free(ny);
        }
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void test_srf_direction_angles_pass_kolmogorov_smirnov(void **state)
{
    /* Angles of N = 100000 directions against the uniform law on
     * (-pi, pi]: the KS statistic D, and the asymptotic p-value
     * Q(sqrt(N) D) = 2 sum (-1)^(k-1) exp(-2 k^2 x^2) above 0.01. */
    const size_t N = 100000;
    const double pi = 3.141592653589793;
    double *nx = malloc(N * sizeof *nx), *ny = malloc(N * sizeof *ny);
    double *th = malloc(N * sizeof *th), D = 0.0, x, p = 0.0;
    struct sd_error err;
    gsl_rng *r = sd_rng_alloc(sd_test_seed(2027), SD_RNG_DIRECTIONS, &err);
    size_t i;
    int k;
    (void)state;
    assert_int_equal(sd_rng_directions(r, N, nx, ny, &err), SD_OK);
    for (i = 0; i < N; i++)
        th[i] = atan2(ny[i], nx[i]);
    qsort(th, N, sizeof *th, cmp_double);
    for (i = 0; i < N; i++) {
        double F = (th[i] + pi) / (2.0 * pi);
        D = fmax(D, fmax((double)(i + 1) / (double)N - F,
                         F - (double)i / (double)N));
    }
    x = sqrt((double)N) * D;
    for (k = 1; k < 100; k++)
        p += 2.0 * ((k % 2) ? 1.0 : -1.0) * exp(-2.0 * k * k * x * x);
    print_message("KS: D = %.5f, sqrt(N) D = %.3f, p = %.3f\n", D, x, p);
    assert_true(p > 0.01);
    /* A must-fail control: directions squeezed toward +x fail it. */
    for (i = 0; i < N; i++)
        th[i] = atan2(ny[i], nx[i] + 0.05);
    qsort(th, N, sizeof *th, cmp_double);
    D = 0.0;
    for (i = 0; i < N; i++) {
        double F = (th[i] + pi) / (2.0 * pi);
        D = fmax(D, fmax((double)(i + 1) / (double)N - F,
                         F - (double)i / (double)N));
    }
    assert_true(sqrt((double)N) * D > 2.0);
    gsl_rng_free(r);
    free(nx);
    free(ny);
    free(th);
}

/* A packing with directions from the same seed, periodic box. */
static struct sd_state *srf_packing(size_t N, double phi, uint64_t seed)
{
    return sd_test_packing(N, phi, SD_POTENTIAL_HARMONIC, seed, 1);
}

static void test_srf_cpv_holds_vpar_at_every_stage(void **state)
{
    /* In CPV, f is solved at each force evaluation, so (1/N) sum k.n
     * equals the target at stage 1 and at stage 2, to the rounding of the
     * sums; sum F = 0 exactly in the accumulator at every step. */
    struct sd_state *s = srf_packing(256, 0.925, 101);
    struct sd_drive d = {.scene = &sd_scene_cpv, .vpar = 1.3e-3};
    struct sd_error err;
    struct sd_integrate *in;
    int step;
    (void)state;
    d.nx = s->nx;
    d.ny = s->ny;
    in = sd_integrate_alloc(s, SD_INTEGRATOR_HEUN, 0.1, 0.4, &err);
    for (step = 0; step < 2000; step++) {
        double v1 = 0.0, v2 = 0.0, scale = 0.0;
        uint64_t qx = 0, qy = 0;
        size_t i;
        assert_int_equal(sd_integrate_forces(in, s, &d, 0, &err), SD_OK);
        for (i = 0; i < s->N; i++) {
            v1 += in->k1x[i] * s->nx[i] + in->k1y[i] * s->ny[i];
            scale += fabs(in->f1->fx[i]) + fabs(in->f1->fy[i]);
            qx += (uint64_t)in->f1->qx[i];
            qy += (uint64_t)in->f1->qy[i];
        }
        assert_true(qx == 0 && qy == 0);
        assert_int_equal(sd_integrate_advance(in, s, &d, &err), SD_OK);
        for (i = 0; i < s->N; i++)
            v2 += in->k2x[i] * s->nx[i] + in->k2y[i] * s->ny[i];
        /* Rounding bound: a few ulps of the terms summed, per term. */
        scale =
            8.0 * 0x1p-52 *
            (scale + fabs(in->fself1) * (double)s->N + d.vpar * (double)s->N);
        sd_assert_close(v1 / (double)s->N, d.vpar, 0, scale);
        sd_assert_close(v2 / (double)s->N, d.vpar, 0, scale);
    }
    assert_true(in->fself1 > 0.0);
    sd_integrate_free(in);
    sd_state_free(s);
}

/* Run a scene given as key=value words; returns the result. */
/* Column k of every data row of out/series.csv, by header name. */
static size_t read_column(const char *out, const char *name, double *v,
                          size_t max)
{
    char path[600], *text, *line, *save = NULL;
    int col = -1, k = 0;
    size_t n = 0;
    snprintf(path, sizeof path, "%s/%s/series.csv", sd_test_base, out);
    text = sd_test_slurp(path, NULL);
    assert_non_null(text);
    line = strtok_r(text, "\n", &save);
    {
        char *hsave = NULL, *h = strtok_r(line, ",", &hsave);
        for (; h != NULL; h = strtok_r(NULL, ",", &hsave), k++)
            if (strcmp(h, name) == 0)
                col = k;
    }
    assert_true(col >= 0);
    while ((line = strtok_r(NULL, "\n", &save)) != NULL && n < max) {
        char *p = line;
        for (k = 0; k < col; k++)
            p = strchr(p, ',') + 1;
        v[n++] = strtod(p, NULL);
    }
    free(text);
    return n;
}

static void check_identity(const char *out, double L, size_t N)
{
    /* sigma_R = sqrt(N)/(2L) f - gdot_R/(4D) in every row (physics.md §5). */
    static double f[4096], g[4096], sr[4096];
    size_t n = read_column(out, "f[eps/r0]", f, 4096), k;
    double scale = 0.0;
    assert_int_equal(read_column(out, "gdot_R[1/t0]", g, 4096), n);
    assert_int_equal(read_column(out, "sigma_R[eps/r0^2]", sr, 4096), n);
    for (k = 0; k < n; k++)
        scale = fmax(scale, sqrt((double)N) / (2.0 * L) * fabs(f[k]));
    for (k = 0; k < n; k++)
        sd_assert_close(sr[k], sqrt((double)N) / (2.0 * L) * f[k] - g[k] / 4.0,
                        0, 1e-12 * scale);
    assert_true(n > 10);
}

static void test_srf_random_stress_identity_in_every_row(void **state)
{
    const char *cpv[] = {"scene=srf-cpv", "n=256",    "phi=0.925",
                         "vpar=2e-3",     "time=200", "sample_every=5",
                         "seed=102"};
    const char *csf[] = {"scene=srf-csf", "n=256",    "phi=0.925",
                         "f=0.02",        "time=200", "sample_every=5",
                         "seed=102"};
    struct sd_run_result res;
    char path[600];
    struct sd_state *s = NULL;
    struct sd_error err;
    double v[4096];
    size_t n, k;
    (void)state;
    assert_int_equal(sd_test_run_words(cpv, 7, "cpv", 0, &res), SD_OK);
    assert_int_equal(sd_test_run_words(csf, 7, "csf", 0, &res), SD_OK);
    snprintf(path, sizeof path, "%s/cpv/final.xyz", sd_test_base);
    assert_int_equal(sd_io_read_xyz(path, -1, &s, &err), SD_OK);
    assert_non_null(s->nx);
    check_identity("cpv", s->box.L, s->N);
    check_identity("csf", s->box.L, s->N);
    /* CPV: vpar is the target in every row. */
    n = read_column("cpv", "vpar[r0/t0]", v, 4096);
    for (k = 0; k < n; k++)
        sd_assert_close(v[k], 2e-3, 0, 1e-16);
    sd_state_free(s);
}

static void test_srf_csf_stagnates_below_yield_and_flows_above(void **state)
{
    const char *low[] = {"scene=srf-csf", "n=128",     "phi=0.925",
                         "f=2e-4",        "time=3000", "stop_speed=1e-6",
                         "seed=103"};
    const char *high[] = {"scene=srf-csf", "n=128",    "phi=0.925",
                          "f=0.05",        "time=300", "stop_speed=1e-6",
                          "seed=103"};
    struct sd_run_result res;
    (void)state;
    assert_int_equal(sd_test_run_words(low, 7, "low", 0, &res), SD_OK);
    print_message("f = 2e-4: stagnated %d at t = %g\n", res.stagnated,
                  res.stagnation_time);
    assert_true(res.stagnated);
    assert_true(res.stagnation_time < 3000.0);
    assert_int_equal(sd_test_run_words(high, 7, "high", 0, &res), SD_OK);
    assert_false(res.stagnated);
    assert_true(res.step == 3000);
}

static void test_srf_restart_is_bitwise_cpv_and_stagnating_csf(void **state)
{
    const char *cpv[] = {"scene=srf-cpv",
                         "n=128",
                         "phi=0.925",
                         "vpar=1e-3",
                         "steps=800",
                         "sample_every=3",
                         "checkpoint_every=200",
                         "seed=104",
                         "integrator=heun"};
    const char *csf[] = {"scene=srf-csf",   "n=128",
                         "phi=0.925",       "f=2e-4",
                         "time=3000",       "stop_speed=1e-6",
                         "seed=103",        "checkpoint_every=500",
                         "integrator=euler"};
    struct sd_run_result res;
    struct sd_run_control ctl;
    struct sd_error err;
    char dir[600];
    (void)state;
    memset(&ctl, 0, sizeof ctl);
    assert_int_equal(sd_test_run_words(cpv, 9, "cpv_full", 0, &res), SD_OK);
    assert_int_equal(sd_test_run_words(cpv, 9, "cpv_stop", 401, &res),
                     SD_CONTINUE);
    snprintf(dir, sizeof dir, "%s/cpv_stop", sd_test_base);
    assert_int_equal(sd_run_resume(dir, &ctl, &res, &err), SD_OK);
    sd_test_assert_same_file("cpv_full", "cpv_stop", "series.csv");
    sd_test_assert_same_file("cpv_full", "cpv_stop", "final.xyz");
    sd_test_assert_same_file("cpv_full", "cpv_stop", "summary.txt");
    /* A stagnating run: stopped before stagnation, and resumed after it
     * has stagnated (nothing more is written). */
    assert_int_equal(sd_test_run_words(csf, 9, "csf_full", 0, &res), SD_OK);
    assert_true(res.stagnated);
    assert_int_equal(sd_test_run_words(csf, 9, "csf_stop", 1001, &res),
                     SD_CONTINUE);
    snprintf(dir, sizeof dir, "%s/csf_stop", sd_test_base);
    assert_int_equal(sd_run_resume(dir, &ctl, &res, &err), SD_OK);
    assert_true(res.stagnated);
    sd_test_assert_same_file("csf_full", "csf_stop", "series.csv");
    sd_test_assert_same_file("csf_full", "csf_stop", "summary.txt");
    assert_int_equal(sd_run_resume(dir, &ctl, &res, &err), SD_OK);
    sd_test_assert_same_file("csf_full", "csf_stop", "series.csv");
    sd_test_assert_same_file("csf_full", "csf_stop", "final.xyz");
}

static double average(const struct sd_run_result *res, const char *name,
                      double *err)
{
    int k;
    for (k = 0; k < res->navg; k++)
        if (strcmp(res->avg_name[k], name) == 0) {
            *err = res->avg_err[k];
            return res->avg_mean[k];
        }
    fail_msg("no average of %s", name);
    return 0.0;
}

static void test_srf_csf_at_the_mean_force_of_cpv_gives_its_vpar(void **state)
{
    /* Away from f_c both controls agree (the paper's appendix): a CPV run
     * at vpar gives a mean force fbar +- e_f; CSF runs at fbar - 2 e_f and
     * fbar + 2 e_f must bracket vpar, each widened by 2 of its own errors
     * (v_par grows with f). Measured: at vpar = 1e-2 CSF at fbar gives
     * 1.015e-2 +- 1.7e-4 and 1.058e-2 +- 1.1e-4 for two CPV trajectories
     * that differ by rounding; nearer f_c, at vpar = 3e-3, N = 256 CSF is 14%
     * (5 sigma) low, a finite-size effect of small CSF systems near f_c. */
    const char *cpv[] = {"scene=srf-cpv", "n=256",     "phi=0.925",
                         "vpar=1e-2",     "time=3000", "transient=500",
                         "seed=105"};
    char fword[64];
    const char *csf[] = {"scene=srf-csf", "n=256",         "phi=0.925", fword,
                         "time=3000",     "transient=500", "seed=105"};
    struct sd_run_result res;
    double fbar, ef, v_lo, e_lo, v_hi, e_hi, v_mid, e_mid;
    (void)state;
    assert_int_equal(sd_test_run_words(cpv, 7, "agree_cpv", 0, &res), SD_OK);
    fbar = average(&res, "f[eps/r0]", &ef);
    snprintf(fword, sizeof fword, "f=%.17g", fbar - 2.0 * ef);
    assert_int_equal(sd_test_run_words(csf, 7, "agree_lo", 0, &res), SD_OK);
    v_lo = average(&res, "vpar[r0/t0]", &e_lo);
    snprintf(fword, sizeof fword, "f=%.17g", fbar + 2.0 * ef);
    assert_int_equal(sd_test_run_words(csf, 7, "agree_hi", 0, &res), SD_OK);
    v_hi = average(&res, "vpar[r0/t0]", &e_hi);
    snprintf(fword, sizeof fword, "f=%.17g", fbar);
    assert_int_equal(sd_test_run_words(csf, 7, "agree_mid", 0, &res), SD_OK);
    v_mid = average(&res, "vpar[r0/t0]", &e_mid);
    print_message("CPV vpar 1e-2: f = %.6g +- %.2g; CSF vpar at f - 2e, f, "
                  "f + 2e: %.5g +- %.2g, %.5g +- %.2g, %.5g +- %.2g\n",
                  fbar, ef, v_lo, e_lo, v_mid, e_mid, v_hi, e_hi);
    assert_false(res.stagnated);
    assert_true(v_lo - 2.0 * e_lo <= 1e-2);
    assert_true(v_hi + 2.0 * e_hi >= 1e-2);
    /* CSF at fbar itself: within the bracket and within 8% of vpar. Its
     * own block error (about 1e-4) understates the run-to-run scatter at
     * N = 256: after a rounding-level change of the CPV trajectory it gave
     * 1.0576e-2 +- 1.1e-4 while CSF at fbar + 2 e_f gave 1.0368e-2, so it
     * is not the tolerance here; 8% is. */
    assert_true(v_mid >= v_lo - 2.0 * e_lo && v_mid <= v_hi + 2.0 * e_hi);
    sd_assert_close(v_mid, 1e-2, 0.08, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_srf_directions_sum_to_zero_exactly),
        cmocka_unit_test(test_srf_direction_angles_pass_kolmogorov_smirnov),
        cmocka_unit_test(test_srf_cpv_holds_vpar_at_every_stage),
        cmocka_unit_test(test_srf_random_stress_identity_in_every_row),
        cmocka_unit_test(test_srf_csf_stagnates_below_yield_and_flows_above),
        cmocka_unit_test(test_srf_restart_is_bitwise_cpv_and_stagnating_csf),
        cmocka_unit_test(test_srf_csf_at_the_mean_force_of_cpv_gives_its_vpar),
    };
    return cmocka_run_group_tests_name("srf", tests, sd_test_base_setup,
                                       sd_test_base_teardown);
}
