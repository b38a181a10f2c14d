/* Block averaging against the AR(1) closed form. */
#include "testlib.h"

#include "softdisk/stats.h"

#include <gsl/gsl_randist.h>

static void test_stats_block_error_of_ar1_matches_closed_form(void **state)
{
    /* x_t = c x_{t-1} + e_t, Var e = 1: Var x = 1/(1 - c^2) and, for long
     * series, the standard error of the mean is
     * sqrt(Var x (1 + c)/(1 - c) / n). Averaged over 20 series the
     * estimate must match within 10%, and each within 25%. */
    const size_t n = 1u << 17;
    const double c = 0.8;
    const double want =
        sqrt(1.0 / (1.0 - c * c) * (1.0 + c) / (1.0 - c) / (double)n);
    double *x = malloc(n * sizeof *x), mean_ratio = 0.0;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    int rep;
    (void)state;
    gsl_rng_set(r, sd_test_seed(8080));
    for (rep = 0; rep < 20; rep++) {
        struct sd_stats_block b;
        struct sd_error err;
        size_t i;
        double v = gsl_ran_gaussian(r, 1.0) / sqrt(1.0 - c * c);
        for (i = 0; i < n; i++) {
            v = c * v + gsl_ran_gaussian(r, 1.0);
            x[i] = v;
        }
        assert_int_equal(sd_stats_block(x, n, &b, &err), SD_OK);
        assert_true(b.plateau);
        sd_assert_close(b.err, want, 0.25, 0);
        mean_ratio += b.err / want / 20.0;
        /* tau_int = (1 + c)/(2 (1 - c)) = 4.5 samples. */
        sd_assert_close(b.tau_int, 4.5, 0.5, 0);
    }
    print_message("mean ratio of estimated to exact error %.3f\n", mean_ratio);
    sd_assert_close(mean_ratio, 1.0, 0.1, 0);
    free(x);
    gsl_rng_free(r);
}

static void test_stats_block_independent_and_constant(void **state)
{
    double x[1000];
    struct sd_stats_block b;
    struct sd_error err;
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    size_t i;
    (void)state;
    gsl_rng_set(r, 81);
    for (i = 0; i < 1000; i++)
        x[i] = 3.0 + gsl_ran_gaussian(r, 2.0);
    assert_int_equal(sd_stats_block(x, 1000, &b, &err), SD_OK);
    /* Independent samples: the error is sigma/sqrt(n) = 0.063. */
    sd_assert_close(b.err, 2.0 / sqrt(1000.0), 0.3, 0);
    sd_assert_close(b.mean, 3.0, 0, 0.25);
    for (i = 0; i < 1000; i++)
        x[i] = 0.125;
    assert_int_equal(sd_stats_block(x, 1000, &b, &err), SD_OK);
    sd_assert_bits_equal(b.err, 0.0);
    sd_assert_bits_equal(b.mean, 0.125);
    assert_int_equal(sd_stats_block(x, 1, &b, &err), SD_EINVAL);
    x[7] = (double)NAN;
    assert_int_equal(sd_stats_block(x, 1000, &b, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "sample 7"));
    gsl_rng_free(r);
}

/* The mean and its standard error from the scatter: 1, 2, 3, 4 by hand
 * (2.5, and sqrt(5/3 / 4): the squares sum to 5 over n - 1 = 3, over n
 * = 4), one sample (no error), none. */
static void test_stats_mean_se_by_hand(void **state)
{
    const double x[4] = {1.0, 2.0, 3.0, 4.0};
    double m, se;
    (void)state;
    sd_stats_mean_se(x, 4, &m, &se);
    sd_assert_close(m, 2.5, 0.0, 0.0);
    sd_assert_close(se, sqrt(5.0 / 3.0 / 4.0), 1e-15, 0.0);
    sd_stats_mean_se(x + 2, 1, &m, &se);
    sd_assert_close(m, 3.0, 0.0, 0.0);
    assert_true(isnan(se));
    sd_stats_mean_se(NULL, 0, &m, &se);
    assert_true(isnan(m) && isnan(se));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stats_block_error_of_ar1_matches_closed_form),
        cmocka_unit_test(test_stats_block_independent_and_constant),
        cmocka_unit_test(test_stats_mean_se_by_hand),
    };
    return cmocka_run_group_tests_name("stats", tests, NULL, NULL);
}
