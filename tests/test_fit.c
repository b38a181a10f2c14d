/* Power law with a threshold (GSL multifit_nlinear). */
#include "testlib.h"

#include "softdisk/fit.h"

#include <gsl/gsl_randist.h>

static void test_fit_recovers_exact_power_law(void **state)
{
    /* y = 0.37 (x - 0.8415)^1.5 on exact values: the fit must return the
     * parameters to near rounding. */
    double x[9], y[9], s[9];
    struct sd_fit_power r;
    struct sd_error err;
    size_t i;
    (void)state;
    for (i = 0; i < 9; i++) {
        x[i] = 0.845 + 0.0123 * (double)i * (double)i;
        y[i] = 0.37 * pow(x[i] - 0.8415, 1.5);
        s[i] = 0.01 * y[i];
    }
    assert_int_equal(sd_fit_power_threshold(x, y, s, 9, 0.83, 1.0, &r, &err),
                     SD_OK);
    sd_assert_close(r.A, 0.37, 1e-8, 0);
    sd_assert_close(r.xc, 0.8415, 1e-9, 0);
    sd_assert_close(r.beta, 1.5, 1e-8, 0);
    assert_true(r.chi2 < 1e-12);
    assert_int_equal(r.dof, 6);
}

static void test_fit_errors_cover_truth_on_noisy_data(void **state)
{
    /* 200 synthetic data sets with 2% Gaussian noise: the 1-sigma interval
     * of beta covers the truth in about 68% of them (binomial 1-sigma is
     * 3.3%, so accept 58%..78%). */
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    size_t trial, covered = 0;
    (void)state;
    gsl_rng_set(rng, sd_test_seed(2026));
    for (trial = 0; trial < 200; trial++) {
        double x[12], y[12], s[12];
        struct sd_fit_power r;
        struct sd_error err;
        size_t i;
        for (i = 0; i < 12; i++) {
            x[i] = 0.85 + 0.01 * (double)i;
            s[i] = 0.02 * 0.2 * pow(x[i] - 0.843, 1.0);
            y[i] = 0.2 * pow(x[i] - 0.843, 1.0) + gsl_ran_gaussian(rng, s[i]);
        }
        assert_int_equal(
            sd_fit_power_threshold(x, y, s, 12, 0.83, 1.2, &r, &err), SD_OK);
        covered += fabs(r.beta - 1.0) <= r.beta_err;
    }
    print_message("beta covered in %zu of 200\n", covered);
    assert_true(covered >= 116 && covered <= 156);
    gsl_rng_free(rng);
}

static void test_fit_rejects_bad_input(void **state)
{
    double x[4] = {1, 2, 3, 4}, y[4] = {1, 2, -3, 4}, s[4] = {1, 1, 1, 1};
    struct sd_fit_power r;
    struct sd_error err;
    (void)state;
    assert_int_equal(sd_fit_power_threshold(x, y, s, 3, 0.0, 1.0, &r, &err),
                     SD_EINVAL);
    assert_int_equal(sd_fit_power_threshold(x, y, s, 4, 0.0, 1.0, &r, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "point 2"));
    y[2] = 3.0;
    assert_int_equal(sd_fit_power_threshold(x, y, s, 4, 1.5, 1.0, &r, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "below the smallest"));
}

static void test_fit_offset_power_recovers_finite_size_law(void **state)
{
    /* f_c(N) = 0.0123 + 0.8 N^-0.6 at N = 64 .. 16384 with 0.5% noise:
     * the fit recovers f_c^inf within 3 of its errors. */
    double x[7], y[7], s[7];
    struct sd_fit_power r;
    struct sd_error err;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    size_t i;
    (void)state;
    gsl_rng_set(rng, 77);
    for (i = 0; i < 7; i++) {
        x[i] = 64.0 * pow(2.0, (double)i * 4.0 / 3.0);
        y[i] = 0.0123 + 0.8 * pow(x[i], -0.6);
        s[i] = 0.005 * y[i];
        y[i] += gsl_ran_gaussian(rng, s[i]);
    }
    assert_int_equal(sd_fit_offset_power(x, y, s, 7, 1.0, &r, &err), SD_OK);
    print_message("f_inf %.5g +- %.2g, a %.3g, b %.3g +- %.2g\n", r.xc,
                  r.xc_err, r.A, r.beta, r.beta_err);
    sd_assert_close(r.xc, 0.0123, 0, 3.0 * r.xc_err);
    sd_assert_close(r.beta, 0.6, 0, 3.0 * r.beta_err);
    assert_int_equal(sd_fit_offset_power(x, y, s, 3, 1.0, &r, &err),
                     SD_EINVAL);
    gsl_rng_free(rng);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fit_recovers_exact_power_law),
        cmocka_unit_test(test_fit_errors_cover_truth_on_noisy_data),
        cmocka_unit_test(test_fit_rejects_bad_input),
        cmocka_unit_test(test_fit_offset_power_recovers_finite_size_law),
    };
    return cmocka_run_group_tests_name("fit", tests, NULL, NULL);
}
