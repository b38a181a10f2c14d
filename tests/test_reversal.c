/* Shear reversal: the steps of the flips, t* on known series, the run's
 * gdot column and strain, resume across a reversal, refusals. */
#include "testlib.h"

#include "softdisk/io.h"
#include "softdisk/reversal.h"

static void test_reversal_step_is_first_step_reaching_the_strain(void **state)
{
    /* |gdot| dt = 3.7e-4: 0.0925 / 3.7e-4 = 250 up to rounding, so 250
     * (not 251); 0.1 / 3.7e-4 = 270.27 gives 271; k = 2 gives 541. */
    (void)state;
    assert_int_equal(sd_reversal_step(0.0925, 3.7e-3, 0.1, 1), 250);
    assert_int_equal(sd_reversal_step(0.0925, -3.7e-3, 0.1, 2), 500);
    assert_int_equal(sd_reversal_step(0.1, 3.7e-3, 0.1, 1), 271);
    assert_int_equal(sd_reversal_step(0.1, 3.7e-3, 0.1, 2), 541);
    assert_int_equal(sd_reversal_sign(0.1, 3.7e-3, 0.1, 270), 1);
    assert_int_equal(sd_reversal_sign(0.1, 3.7e-3, 0.1, 271), -1);
    assert_int_equal(sd_reversal_sign(0.1, 3.7e-3, 0.1, 540), -1);
    assert_int_equal(sd_reversal_sign(0.1, 3.7e-3, 0.1, 541), 1);
}

/* sigma(t) = sb before t_i; after it sb (1 - 2.5 tanh((t - t_i)/tau)),
 * which reaches -sb where tanh = 0.8, at t - t_i = tau atanh(0.8) =
 * tau ln 3. Before t_i the window alternates sb +- 0.3 sb (mean sb). */
static void test_reversal_tanh_response_gives_known_t_star(void **state)
{
    const double sb = 2.37e-3, tau = 13.7, t_i = 100.0, h = 0.01;
    const size_t n = 20000;
    double *t = malloc(n * sizeof *t), *sg = malloc(n * sizeof *sg);
    struct sd_reversal rev[1];
    struct sd_error err;
    size_t j;
    (void)state;
    for (j = 0; j < n; j++) {
        t[j] = h * (double)j;
        sg[j] = t[j] < t_i ? sb * (1.0 + ((j % 2) ? 0.3 : -0.3))
                           : sb * (1.0 - 2.5 * tanh((t[j] - t_i) / tau));
    }
    memset(rev, 0, sizeof rev);
    rev[0].t_i = t_i;
    assert_int_equal(sd_reversal_measure(t, sg, n, 0.0, rev, 1, &err), SD_OK);
    assert_int_equal(rev[0].window, 5000);
    sd_assert_close(rev[0].sigma_bar, sb, 1e-12, 0);
    assert_int_equal(rev[0].reached, 1);
    /* Linear interpolation on a grid of 0.01: error ~ h^2 |s''| / 8. */
    sd_assert_close(rev[0].t_star, tau * log(3.0), 1e-6, 0);
    sd_assert_close(rev[0].t_f, t_i + tau * log(3.0), 1e-8, 0);
    free(t);
    free(sg);
}

/* A piecewise-linear series with two reversals, the sign alternating:
 * interpolation is exact; a third reversal whose target is never reached
 * is reported as not reached; a window without rows is an error. */
static void test_reversal_linear_series_exact_and_unreached(void **state)
{
    double t[40], sg[40];
    struct sd_reversal rev[3];
    struct sd_error err;
    size_t j;
    (void)state;
    for (j = 0; j < 40; j++) {
        t[j] = (double)j;
        /* +1 until t = 10 (t_i), then falls by 0.5 per unit: -1 (the
         * target) at t = 14, t* = 4; reversal 2 at t = 20 (window
         * [15, 20) at -1): rises by 0.25 per unit, +1 at t = 28, t* = 8;
         * reversal 3 at t = 36 (window [28, 36) at +1) with sigma stuck
         * at 1. */
        if (t[j] <= 10.0)
            sg[j] = 1.0;
        else if (t[j] <= 20.0)
            sg[j] = t[j] <= 14.0 ? 1.0 - 0.5 * (t[j] - 10.0) : -1.0;
        else
            sg[j] = t[j] <= 28.0 ? -1.0 + 0.25 * (t[j] - 20.0) : 1.0;
    }
    memset(rev, 0, sizeof rev);
    rev[0].t_i = 10.0;
    rev[1].t_i = 20.0;
    rev[2].t_i = 36.0;
    assert_int_equal(sd_reversal_measure(t, sg, 40, 0.0, rev, 3, &err), SD_OK);
    assert_true(rev[0].sigma_bar == 1.0 && rev[0].window == 5);
    assert_true(rev[0].reached && rev[0].t_star == 4.0);
    assert_true(rev[1].sigma_bar == -1.0 && rev[1].window == 5);
    assert_true(rev[1].reached && rev[1].t_star == 8.0);
    assert_true(rev[2].window == 8);
    assert_true(rev[2].sigma_bar == 1.0 && !rev[2].reached);
    {
        double mean, se;
        size_t r;
        sd_reversal_mean(rev, 3, &mean, &se, &r);
        assert_int_equal(r, 2);
        assert_true(mean == 6.0);
        sd_assert_close(se, 2.0, 1e-15, 0);
    }
    /* Reversals 0.2 apart on a grid of 1: the window has no row. */
    rev[1].t_i = 10.2;
    assert_int_equal(sd_reversal_measure(t, sg, 40, 0.0, rev, 2, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "reversal 2"));
}

/* The run: N = 64, gdot = 3.7e-3, dt = 0.1, reversals every 0.0925 of
 * strain = every 250 steps. */
static const char *const words[] = {"scene=ss",
                                    "n=64",
                                    "phi=0.9137",
                                    "seed=5",
                                    "gdot=3.7e-3",
                                    "dt=0.1",
                                    "steps=1100",
                                    "sample_every=5",
                                    "checkpoint_every=200",
                                    "reverse_every=0.0925"};
#define NWORDS (sizeof words / sizeof words[0])

static int have_baseline;

static void ensure_baseline(void)
{
    struct sd_run_result res;
    if (!have_baseline)
        assert_int_equal(sd_test_run_words(words, NWORDS, "a", 0, &res), SD_OK);
    have_baseline = 1;
}

static void test_reversal_run_flips_at_the_steps(void **state)
{
    static const char *const names[] = {"step", "strain", "gdot[1/t0]"};
    double *c[3];
    size_t n, j;
    char dir[600];
    struct sd_error err;
    (void)state;
    ensure_baseline();
    snprintf(dir, sizeof dir, "%s/a", sd_test_base);
    assert_int_equal(sd_io_read_columns(dir, names, 3, 0, c, &n, &err), SD_OK);
    assert_non_null(c[2]);
    assert_int_equal(n, 221);
    for (j = 0; j < n; j++) {
        const uint64_t step = (uint64_t)c[0][j];
        /* Legs [0,250) +, [250,500) -, [500,750) +, [750,1000) -, then +. */
        const double want = ((step / 250) % 2 == 0) ? 3.7e-3 : -3.7e-3;
        assert_true(c[2][j] == want);
        /* The strain rises to 0.0925 at step 250 and turns back: a
         * triangle wave of amplitude 0.0925. */
        {
            const double ph = (double)(step % 500) * 3.7e-4;
            const double g = ph <= 0.0925 ? ph : 0.185 - ph;
            sd_assert_close(c[1][j], g, 0, 1e-12);
        }
    }
    for (j = 0; j < 3; j++)
        free(c[j]);
}

static void test_reversal_resume_across_a_reversal_is_bitwise(void **state)
{
    /* Stops just before, at and after the reversal at step 250, and
     * between samples after the second one (step 503). */
    const uint64_t ks[] = {249, 250, 251, 503};
    const char *const files[] = {"series.csv", "final.xyz", "summary.txt",
                                 "checkpoint.bin", "reversal.csv"};
    struct sd_run_result res;
    struct sd_run_control ctl;
    struct sd_error err;
    char name[32], dir[600];
    size_t k, f;
    (void)state;
    ensure_baseline();
    memset(&ctl, 0, sizeof ctl);
    for (k = 0; k < sizeof ks / sizeof ks[0]; k++) {
        snprintf(name, sizeof name, "stop%llu", (unsigned long long)ks[k]);
        assert_int_equal(sd_test_run_words(words, NWORDS, name, ks[k], &res),
                         SD_CONTINUE);
        snprintf(dir, sizeof dir, "%s/%s", sd_test_base, name);
        assert_int_equal(sd_run_resume(dir, &ctl, &res, &err), SD_OK);
        for (f = 0; f < sizeof files / sizeof files[0]; f++)
            sd_test_assert_same_file("a", name, files[f]);
    }
}

static void test_reversal_short_run_gives_positive_t_star(void **state)
{
    /* N = 128 sheared at 3.7e-3 with reversals every 0.5: at least one
     * reversal reaches -sigma_bar, with 0 < t* < the leg's duration. The
     * reversal at strain 2.5, the last step, flips no step after it and
     * is not counted; sigma, whose sign the legs alternate, has no mean
     * in the summary. */
    static const char *const w[] = {
        "scene=ss",   "n=128",          "phi=0.9137",
        "seed=11",    "gdot=3.7e-3",    "dt=0.1",
        "strain=2.5", "sample_every=5", "reverse_every=0.5"};
    struct sd_run_result res;
    char path[600], *text, *line;
    size_t len, rows = 0, reached = 0;
    (void)state;
    assert_int_equal(
        sd_test_run_words(w, sizeof w / sizeof w[0], "short", 0, &res), SD_OK);
    snprintf(path, sizeof path, "%s/short/reversal.csv", sd_test_base);
    text = sd_test_slurp(path, &len);
    assert_non_null(text);
    for (line = strchr(text, '\n'); line != NULL && line[1] != '\0';
         line = strchr(line + 1, '\n')) {
        unsigned idx, win, r;
        unsigned long long step;
        double strain, ti, sb, tf, ts;
        rows++;
        if (sscanf(line + 1, "%u,%llu,%lf,%lf,%lf,%u,%lf,%lf,%u", &idx, &step,
                   &strain, &ti, &sb, &win, &tf, &ts, &r) == 9) {
            assert_int_equal(r, 1);
            assert_true(isfinite(ts) && ts > 0.0 && ts < 0.5 / 3.7e-3);
            sd_assert_close(tf - ti, ts, 1e-12, 0);
            reached++;
        }
    }
    print_message("reversals %zu, reached %zu\n", rows, reached);
    assert_int_equal(rows, 4);
    assert_true(reached >= 1);
    free(text);
    snprintf(path, sizeof path, "%s/short/summary.txt", sd_test_base);
    text = sd_test_slurp(path, &len);
    assert_non_null(strstr(text, "\nt_star[t0] "));
    assert_non_null(strstr(text, "\nreversals 4 "));
    assert_null(strstr(text, "\nsigma[eps/r0^2] "));
    assert_non_null(strstr(text, "# sigma is not averaged: the shear "
                                 "reversals flip its sign"));
    assert_non_null(strstr(text, "\npressure[eps/r0^2] "));
    free(text);
}

/* Validate out=x steps=100 and @p extra; the status, err filled. */
static enum sd_status validate_with(const char *const *extra, size_t k,
                                    struct sd_error *err)
{
    struct sd_params p;
    enum sd_status st;
    size_t q;
    assert_int_equal(sd_params_init(&p, err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "out=x", err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "steps=100", err), SD_OK);
    for (q = 0; q < k; q++)
        assert_int_equal(sd_params_set_arg(&p, extra[q], err), SD_OK);
    st = sd_params_validate(&p, SD_PARAMS_RUN, "t", err);
    sd_params_free(&p);
    return st;
}

static void test_reversal_bad_values_name_the_key(void **state)
{
    /* 4 sample_every |gdot| dt = 4 * 10 * 1e-3 * 0.1 = 4e-3 is the
     * shortest period; 3.9e-3 is refused. */
    static const char *const srf[] = {"scene=srf-cpv", "reverse_every=0.1"};
    static const char *const shortp[] = {"scene=ss", "reverse_every=3.9e-3"};
    static const char *const okp[] = {"scene=ss", "reverse_every=4e-3"};
    static const char *const still[] = {"scene=ss", "reverse_every=0.1",
                                        "gdot=0"};
    struct sd_params p;
    struct sd_error err;
    (void)state;
    assert_int_equal(sd_params_init(&p, &err), SD_OK);
    assert_int_equal(sd_params_set_arg(&p, "reverse_every=-1", &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "reverse_every"));
    assert_int_equal(sd_params_set_arg(&p, "reverse_every=abc", &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "reverse_every"));
    sd_params_free(&p);
    assert_int_equal(validate_with(srf, 2, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "reverse_every"));
    assert_non_null(strstr(err.msg, "a key of scene ss"));
    assert_int_equal(validate_with(shortp, 2, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "reverse_every = 0.0039"));
    assert_int_equal(validate_with(okp, 2, &err), SD_OK);
    assert_int_equal(validate_with(still, 3, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "reverse_every = 0.1 needs gdot"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_reversal_step_is_first_step_reaching_the_strain),
        cmocka_unit_test(test_reversal_tanh_response_gives_known_t_star),
        cmocka_unit_test(test_reversal_linear_series_exact_and_unreached),
        cmocka_unit_test(test_reversal_run_flips_at_the_steps),
        cmocka_unit_test(test_reversal_resume_across_a_reversal_is_bitwise),
        cmocka_unit_test(test_reversal_short_run_gives_positive_t_star),
        cmocka_unit_test(test_reversal_bad_values_name_the_key),
    };
    return cmocka_run_group_tests_name("reversal", tests, sd_test_base_setup,
                                       sd_test_base_teardown);
}
