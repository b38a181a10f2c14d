/* Phase-separation measures: A_eff against a closed form, bimodality. */
#include "testlib.h"

#include "softdisk/io.h"
#include "softdisk/mips.h"

#include <gsl/gsl_randist.h>
#include <sys/stat.h>

/* A square lattice (spacing s = 1.9) of unit disks, each touching its 4
 * neighbours, with a band of g rows of small disks (radius 0.2, no
 * contacts): the gas. Every row has the same x positions, so the power
 * cells are rectangles; between a unit-disk row and a gas row the boundary
 * sits s/2 + (1 - 0.2^2)/(2 s) from the unit-disk row. The gas area is
 * exactly L (g s - 2 delta), delta = (1 - 0.04)/(2 s). */
static struct sd_state *band(size_t M, size_t g)
{
    struct sd_state *s = sd_state_alloc(M * M);
    const double sp = 1.9;
    size_t i, j;
    assert_int_equal(sd_box_init(&s->box, (double)M * sp, 0, NULL), SD_OK);
    for (j = 0; j < M; j++)
        for (i = 0; i < M; i++) {
            size_t k = j * M + i;
            s->x[k] = ((double)i + 0.5) * sp;
            s->y[k] = ((double)j + 0.37) * sp;
            s->a[k] = (j >= 8 && j < 8 + g) ? 0.2 : 1.0;
        }
    return s;
}

static void test_mips_liquid_area_of_a_band_matches_closed_form(void **state)
{
    const size_t M = 20, g = 4;
    const double sp = 1.9, L = 20 * 1.9;
    const double delta = (1.0 - 0.04) / (2.0 * sp);
    const double exact = L * L - L * ((double)g * sp - 2.0 * delta);
    const double errs[] = {0.015, 0.005};
    struct sd_state *s = band(M, g);
    size_t k;
    (void)state;
    for (k = 0; k < 2; k++) {
        struct sd_mips_area a;
        struct sd_error err;
        assert_int_equal(sd_mips_area(s, errs[k], &a, &err), SD_OK);
        print_message("rel error %.3g: A_eff %.6g (exact %.6g), bound %.3g, "
                      "h %.4g, %zu gas disks\n",
                      errs[k], a.a_eff, exact, a.bound, a.h, a.gas_disks);
        assert_int_equal(a.gas_disks, M * g);
        assert_true(a.bound <= errs[k] * a.a_eff);
        sd_assert_close(a.a_eff, exact, errs[k], 0);
        /* The bound is honest: the true error is within it. */
        assert_true(fabs(a.a_eff - exact) <= a.bound);
    }
    sd_state_free(s);
}

static void test_mips_no_gas_gives_the_whole_box(void **state)
{
    struct sd_state *s = band(12, 0);
    struct sd_mips_area a;
    struct sd_error err;
    (void)state;
    assert_int_equal(sd_mips_area(s, 0.015, &a, &err), SD_OK);
    sd_assert_bits_equal(a.fraction, 1.0);
    assert_int_equal(a.gas_disks, 0);
    assert_int_equal(sd_mips_area(s, 0.0, &a, &err), SD_EINVAL);
    sd_state_free(s);
}

static void test_mips_bimodality_and_mode_weights(void **state)
{
    /* Normal: BC near 1/3; an even mixture of two well separated
     * log-normal modes (speeds 1e-3 and 3e-2): BC above 5/9, Otsu's
     * threshold between the modes, the fast weight near the mixture's. */
    const size_t n = 20000;
    double *x = malloc(n * sizeof *x), t, w = 0.0;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    size_t i;
    (void)state;
    gsl_rng_set(r, sd_test_seed(555));
    for (i = 0; i < n; i++)
        x[i] = 1.0 + gsl_ran_gaussian(r, 0.1);
    sd_assert_close(sd_mips_bimodality(x, n), 1.0 / 3.0, 0.05, 0);
    for (i = 0; i < n; i++)
        x[i] = (i % 10 < 4 ? 3e-2 : 1e-3) * exp(gsl_ran_gaussian(r, 0.2));
    assert_true(sd_mips_bimodality(x, n) > 5.0 / 9.0);
    t = sd_mips_threshold(x, n);
    assert_true(t > 2e-3 && t < 1.5e-2);
    for (i = 0; i < n; i++)
        w += x[i] > t;
    sd_assert_close(w / (double)n, 0.4, 0, 0.01);
    free(x);
    gsl_rng_free(r);
}

static void test_mips_fstar_interpolates_the_half_weight(void **state)
{
    const double f[] = {0.01, 0.02, 0.03, 0.04};
    const double w[] = {0.0, 0.1, 0.7, 1.0};
    const double never[] = {0.0, 0.1, 0.2, 0.3};
    (void)state;
    /* Between 0.02 (0.1) and 0.03 (0.7): 0.02 + 0.4/0.6 * 0.01. */
    sd_assert_close(sd_mips_fstar(f, w, 4), 0.02 + 0.01 * 0.4 / 0.6, 1e-14, 0);
    assert_true(isnan(sd_mips_fstar(f, never, 4)));
}

/* Rows of a synthetic run: t = 0, 5, ..., 1500 t0 (dt 0.1, sample_every
 * 50), the window from t = 300 (step 3000): 241 samples. */
#define ROWS 301

/* A synthetic SRF run folder sd_test_base/NAME: params.ini, series.csv
 * with the mean speeds v[0..rows-1] at t = 5 k and f fixed, and final.xyz
 * (a square lattice without gas). */
static const char *synthetic_run(const char *name, const char *scene, double f,
                                 double stop_speed, const double *v,
                                 size_t rows)
{
    static char dir[8][512];
    static size_t next;
    char *d = dir[next++ % 8], path[600];
    struct sd_state *s = band(12, 0);
    struct sd_error err;
    FILE *fp;
    size_t k;
    snprintf(d, 512, "%s/%s", sd_test_base, name);
    assert_int_equal(mkdir(d, 0777), 0);
    snprintf(path, sizeof path, "%s/params.ini", d);
    fp = fopen(path, "w");
    assert_non_null(fp);
    fprintf(fp,
            "scene = %s\nf = %.17g\nvpar = 0.001\nstop_speed = %.17g\n"
            "time = 1500\ntransient = 300\ndt = 0.1\nsample_every = 50\n"
            "out = %s\n",
            scene, f, stop_speed, d);
    fclose(fp);
    snprintf(path, sizeof path, "%s/series.csv", d);
    fp = fopen(path, "w");
    assert_non_null(fp);
    fprintf(fp, "step,t[t0],f[eps/r0],mean_speed[r0/t0]\n");
    for (k = 0; k < rows; k++)
        fprintf(fp, "%zu,%.17g,%.17g,%.17g\n", 50 * k, 5.0 * (double)k, f,
                v[k]);
    fclose(fp);
    snprintf(path, sizeof path, "%s/final.xyz", d);
    assert_int_equal(sd_io_write_xyz(path, s, &err), SD_OK);
    sd_state_free(s);
    return d;
}

/* Speeds of a steady flow: a slow mode (1e-3) and a fast one (3e-2) with
 * weight w, each log-normal of width 0.2. */
static void flow_speeds(gsl_rng *r, double w, double *v)
{
    size_t k;
    for (k = 0; k < ROWS; k++)
        v[k] = (gsl_rng_uniform(r) < w ? 3e-2 : 1e-3) *
               exp(gsl_ran_gaussian(r, 0.2));
}

/* A solid relaxing: v = 2e-5 (t/300)^-0.6 with 2% noise (v(0) = 1e-3). */
static void relaxing_speeds(gsl_rng *r, double *v)
{
    size_t k;
    v[0] = 1e-3;
    for (k = 1; k < ROWS; k++)
        v[k] = 2e-5 * pow(5.0 * (double)k / 300.0, -0.6) *
               exp(gsl_ran_gaussian(r, 0.02));
}

static void test_mips_speed_decay_of_known_series(void **state)
{
    double t[241], v[241], b, be, sxx = 0.0, mx = 0.0;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    struct sd_error err;
    size_t k;
    (void)state;
    gsl_rng_set(r, sd_test_seed(77));
    /* A pure power law t^-0.6: b = -0.6 exactly, residuals at rounding. */
    for (k = 0; k < 241; k++) {
        t[k] = 300.0 + 5.0 * (double)k;
        v[k] = 3.7e-4 * pow(t[k], -0.6);
        mx += log(t[k]) / 241.0;
    }
    assert_int_equal(sd_mips_speed_decay(t, v, 241, &b, &be, &err), SD_OK);
    sd_assert_close(b, -0.6, 1e-12, 0);
    assert_true(be < 1e-10);
    /* A steady series with independent log-normal noise of width 0.3: b
     * near 0 within its error, and the error that of independent
     * residuals, 0.3 / sqrt(Sxx) (tau_int <= 1/2 keeps g = 1). */
    for (k = 0; k < 241; k++) {
        v[k] = 1e-3 * exp(gsl_ran_gaussian(r, 0.3));
        sxx += (log(t[k]) - mx) * (log(t[k]) - mx);
    }
    assert_int_equal(sd_mips_speed_decay(t, v, 241, &b, &be, &err), SD_OK);
    print_message("steady: b %.4f +- %.4f (0.3/sqrt(Sxx) = %.4f)\n", b, be,
                  0.3 / sqrt(sxx));
    assert_true(fabs(b) < 3.0 * be);
    sd_assert_close(be, 0.3 / sqrt(sxx), 0.2, 0);
    /* Too few samples with t > 0: no decay. */
    t[0] = 0.0;
    assert_int_equal(sd_mips_speed_decay(t, v, 4, &b, &be, &err), SD_OK);
    assert_true(isnan(b) && isnan(be));
    gsl_rng_free(r);
}

/* One run alone: Otsu's method would split any sample in two; no split,
 * no fast weight, no f*. The old code gave a threshold and a weight. */
static void test_mips_single_run_has_no_split(void **state)
{
    double v[ROWS];
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    struct sd_mips_run run;
    struct sd_mips_pool pool;
    struct sd_error err;
    const char *dir;
    (void)state;
    gsl_rng_set(r, sd_test_seed(78));
    flow_speeds(r, 0.3, v);
    dir = synthetic_run("single", "srf-csf", 0.02, 0.0, v, ROWS);
    assert_int_equal(sd_mips_runs(&dir, 1, 0.015, &run, &pool, &err), SD_OK);
    assert_int_equal(run.state, SD_MIPS_FLOWING);
    assert_int_equal(run.samples, 241);
    assert_true(run.bimodality > 5.0 / 9.0);
    assert_int_equal(pool.flowing, 1);
    assert_int_equal(pool.verdict, SD_MIPS_POOL_ONE_RUN);
    assert_true(isnan(pool.threshold));
    assert_true(isnan(run.fast_weight));
    assert_true(isnan(pool.fstar));
    gsl_rng_free(r);
}

/* A relaxing solid (speed ~ t^-0.6) and a stagnated one (stopped by
 * stop_speed) among three flowing runs: both named, without P(|v|)
 * statistics, and left out of the pool. Pooled, their slow speeds drag
 * Otsu's threshold below every flowing speed, and the old code put f*
 * between the solids and the first flow (0.005 to 0.01) instead of
 * between the flows with weights 0.3 and 0.9 (0.02 to 0.03). */
static void test_mips_arrested_runs_are_left_out(void **state)
{
    double v[5][ROWS];
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    struct sd_mips_run runs[5];
    struct sd_mips_pool pool;
    struct sd_error err;
    const char *dirs[5];
    size_t k;
    (void)state;
    gsl_rng_set(r, sd_test_seed(79));
    relaxing_speeds(r, v[0]);
    /* Stagnating: v = 5e-4/t falls below stop_speed 1e-6 first at t =
     * 505, the last row (run.c stops there). */
    v[1][0] = 1e-3;
    for (k = 1; k <= 101; k++)
        v[1][k] = 5e-4 / (5.0 * (double)k);
    flow_speeds(r, 0.0, v[2]);
    flow_speeds(r, 0.3, v[3]);
    flow_speeds(r, 0.9, v[4]);
    dirs[0] = synthetic_run("relaxing", "srf-csf", 0.005, 0.0, v[0], ROWS);
    dirs[1] = synthetic_run("stagnated", "srf-csf", 0.004, 1e-6, v[1], 102);
    dirs[2] = synthetic_run("slow", "srf-csf", 0.01, 0.0, v[2], ROWS);
    dirs[3] = synthetic_run("mixed", "srf-csf", 0.02, 0.0, v[3], ROWS);
    dirs[4] = synthetic_run("fast", "srf-csf", 0.03, 0.0, v[4], ROWS);
    assert_int_equal(sd_mips_runs(dirs, 5, 0.015, runs, &pool, &err), SD_OK);
    print_message("relaxing: b %.4f +- %.2g; threshold %.4g, weights %.3f "
                  "%.3f %.3f, f* %.5g\n",
                  runs[0].decay, runs[0].decay_err, pool.threshold,
                  runs[2].fast_weight, runs[3].fast_weight, runs[4].fast_weight,
                  pool.fstar);
    assert_int_equal(runs[0].state, SD_MIPS_RELAXING);
    sd_assert_close(runs[0].decay, -0.6, 0.05, 0);
    assert_int_equal(runs[1].state, SD_MIPS_STAGNATED);
    assert_int_equal(runs[1].stagnated_step, 5050);
    assert_int_equal(runs[1].samples, 42);
    for (k = 0; k < 2; k++) {
        assert_true(isnan(runs[k].bimodality));
        assert_true(isnan(runs[k].fast_weight));
    }
    for (k = 2; k < 5; k++)
        assert_int_equal(runs[k].state, SD_MIPS_FLOWING);
    assert_int_equal(pool.flowing, 3);
    assert_int_equal(pool.samples, 3 * 241);
    assert_int_equal(pool.verdict, SD_MIPS_POOL_SPLIT);
    assert_true(pool.threshold > 1.5e-3 && pool.threshold < 1.5e-2);
    sd_assert_close(runs[2].fast_weight, 0.0, 0, 0.01);
    sd_assert_close(runs[3].fast_weight, 0.3, 0, 0.07);
    sd_assert_close(runs[4].fast_weight, 0.9, 0, 0.05);
    assert_true(pool.fstar > 0.02 && pool.fstar < 0.03);
    /* The same for the mean f: the weight crosses 1/2 a third of the way
     * from 0.02 (0.3) to 0.03 (0.9), up to the sampled weights. */
    sd_assert_close(pool.fstar,
                    0.02 + 0.01 * (0.5 - runs[3].fast_weight) /
                               (runs[4].fast_weight - runs[3].fast_weight),
                    1e-12, 0);
    gsl_rng_free(r);
}

/* A relaxing solid gets no bimodality verdict: its decaying speeds are no
 * distribution of a steady state (skewed, the old code's coefficient for
 * it was > 5/9, "two modes"). A CPV run is driven at a fixed rate and
 * always flows. */
static void test_mips_relaxing_solid_gets_no_bimodality(void **state)
{
    double v[ROWS];
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    struct sd_mips_run run;
    struct sd_mips_pool pool;
    struct sd_error err;
    const char *dir;
    size_t k;
    (void)state;
    gsl_rng_set(r, sd_test_seed(80));
    relaxing_speeds(r, v);
    /* The coefficient the old code printed: skewed decay, > 5/9. */
    print_message("bimodality of the decay itself: %.3f\n",
                  sd_mips_bimodality(v + 60, 241));
    assert_true(sd_mips_bimodality(v + 60, 241) > 5.0 / 9.0);
    dir = synthetic_run("solid", "srf-csf", 0.001, 0.0, v, ROWS);
    assert_int_equal(sd_mips_runs(&dir, 1, 0.015, &run, &pool, &err), SD_OK);
    assert_int_equal(run.state, SD_MIPS_RELAXING);
    assert_true(isnan(run.bimodality));
    assert_true(isnan(run.fast_weight));
    assert_int_equal(pool.verdict, SD_MIPS_POOL_NO_FLOWING);
    /* The same speeds in a CPV run: flowing, no decay measured. */
    dir = synthetic_run("cpv", "srf-cpv", 0.001, 0.0, v, ROWS);
    assert_int_equal(sd_mips_runs(&dir, 1, 0.015, &run, &pool, &err), SD_OK);
    assert_int_equal(run.state, SD_MIPS_FLOWING);
    assert_true(isnan(run.decay));
    assert_true(run.bimodality > 5.0 / 9.0);
    /* A steady flow with noise is not relaxing. */
    for (k = 0; k < ROWS; k++)
        v[k] = 4e-3 * exp(gsl_ran_gaussian(r, 0.3));
    dir = synthetic_run("steady", "srf-csf", 0.016, 0.0, v, ROWS);
    assert_int_equal(sd_mips_runs(&dir, 1, 0.015, &run, &pool, &err), SD_OK);
    assert_int_equal(run.state, SD_MIPS_FLOWING);
    gsl_rng_free(r);
}

/* f* only from bimodal pooled speeds: three flows whose ln speeds form one
 * mode (widths 0.3, means 0.15 apart). Otsu still splits them, and the old
 * code gave f* from weights of about 0.2, 0.5, 0.8 of a mode that is not
 * there. */
static void test_mips_fstar_needs_bimodal_pool(void **state)
{
    double v[3][ROWS];
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    struct sd_mips_run runs[3];
    struct sd_mips_pool pool;
    struct sd_error err;
    const char *dirs[3];
    const char *names[3] = {"u1", "u2", "u3"};
    size_t q, k;
    (void)state;
    gsl_rng_set(r, sd_test_seed(81));
    for (q = 0; q < 3; q++) {
        for (k = 0; k < ROWS; k++)
            v[q][k] = 1e-3 * exp(0.15 * (double)q + gsl_ran_gaussian(r, 0.3));
        dirs[q] = synthetic_run(names[q], "srf-csf", 0.01 + 0.001 * (double)q,
                                0.0, v[q], ROWS);
    }
    assert_int_equal(sd_mips_runs(dirs, 3, 0.015, runs, &pool, &err), SD_OK);
    print_message("pooled bimodality %.3f\n", pool.bimodality);
    assert_int_equal(pool.flowing, 3);
    assert_true(pool.bimodality < 5.0 / 9.0);
    assert_int_equal(pool.verdict, SD_MIPS_POOL_UNIMODAL);
    assert_true(isnan(pool.threshold));
    assert_true(isnan(pool.fstar));
    for (q = 0; q < 3; q++)
        assert_true(isnan(runs[q].fast_weight));
    gsl_rng_free(r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mips_liquid_area_of_a_band_matches_closed_form),
        cmocka_unit_test(test_mips_no_gas_gives_the_whole_box),
        cmocka_unit_test(test_mips_bimodality_and_mode_weights),
        cmocka_unit_test(test_mips_fstar_interpolates_the_half_weight),
        cmocka_unit_test(test_mips_speed_decay_of_known_series),
        cmocka_unit_test(test_mips_single_run_has_no_split),
        cmocka_unit_test(test_mips_arrested_runs_are_left_out),
        cmocka_unit_test(test_mips_relaxing_solid_gets_no_bimodality),
        cmocka_unit_test(test_mips_fstar_needs_bimodal_pool),
    };
    return cmocka_run_group_tests_name("mips", tests, sd_test_base_setup,
                                       sd_test_base_teardown);
}
