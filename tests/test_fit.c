/* Power laws with and without a threshold, Herschel–Bulkley flow curves
 * (GSL multifit_nlinear). */
#include "testlib.h"

#include "softdisk/fit.h"

#include <gsl/gsl_cdf.h>
#include <gsl/gsl_randist.h>

/* Coverage checks. A correct 1-sigma error bar covers the truth with a
 * known probability p (68.27 % for a Gaussian estimate with its exact
 * standard deviation), so the number of covered trials out of M is
 * binomial(M, p). The window is M p +- 3 sqrt(M p (1 - p)), whatever the
 * seed; the probability that a correct error bar falls outside it is
 * printed (about 0.3 % per check, from the exact binomial tails), so any
 * seed passes each check with probability about 99.7 %. */
#define COVERAGE_TRIALS 500

/* P(|Z| <= 1) for a standard normal Z. */
static const double coverage_gauss = 0.682689492137086;

static void assert_coverage(const char *what, size_t hits, size_t M, double p)
{
    const double mean = (double)M * p, sd = sqrt(mean * (1.0 - p));
    const size_t lo = (size_t)ceil(mean - 3.0 * sd);
    const size_t hi = (size_t)floor(mean + 3.0 * sd);
    const double outside =
        gsl_cdf_binomial_P((unsigned)lo - 1, p, (unsigned)M) +
        gsl_cdf_binomial_Q((unsigned)hi, p, (unsigned)M);
    print_message("coverage of %s: %zu of %zu (%.1f %%); expected %.2f %%, "
                  "window [%zu, %zu] (+-3 sigma), which a correct error "
                  "misses with probability %.2g: %s\n",
                  what, hits, M, 100.0 * (double)hits / (double)M, 100.0 * p,
                  lo, hi, outside,
                  hits >= lo && hits <= hi ? "inside" : "OUTSIDE");
    assert_true(hits >= lo && hits <= hi);
}

/* The coverage of an error that is scaled by sqrt(chi^2/dof) when that
 * exceeds 1 (sd_fit_power_threshold). In the linear regime the estimate
 * (standardised, Z) and chi^2 (C, chi-squared with nu = dof degrees of
 * freedom) are independent, so the coverage is
 * P(|Z| <= max(1, sqrt(C/nu))) = P(C <= nu) P(|Z| <= 1)
 *   + integral_nu^inf f_nu(c) erf(sqrt(c / (2 nu))) dc,
 * here by the midpoint rule on [nu, nu + 400] (the density beyond is below
 * 1e-80). For nu = 9 it is 71.59 %; 20 000 threshold fits of the kind in
 * test_fit_errors_cover_truth_on_noisy_data gave 71.78 % (seed 99), and
 * the value did not move with the noise level (0.1 % .. 2 %). */
static double coverage_scaled(size_t dof)
{
    const double nu = (double)dof, h = 400.0 / 400000.0;
    double sum = 0.0;
    size_t k;
    for (k = 0; k < 400000; k++) {
        const double c = nu + ((double)k + 0.5) * h;
        sum += gsl_ran_chisq_pdf(c, nu) * erf(sqrt(c / (2.0 * nu)));
    }
    return gsl_cdf_chisq_P(nu, nu) * coverage_gauss + sum * h;
}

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
    /* COVERAGE_TRIALS synthetic data sets of 12 points with 2 % Gaussian
     * noise. The error of beta is scaled by sqrt(chi^2/dof) when that
     * exceeds 1, so the 1-sigma interval covers the truth more often than
     * 68.27 %: in coverage_scaled(9) = 71.59 % of the data sets. */
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    size_t trial, covered = 0;
    (void)state;
    gsl_rng_set(rng, sd_test_seed(2026));
    for (trial = 0; trial < COVERAGE_TRIALS; trial++) {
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
        assert_int_equal(r.dof, 9);
        covered += fabs(r.beta - 1.0) <= r.beta_err;
    }
    assert_coverage("beta (scaled error)", covered, COVERAGE_TRIALS,
                    coverage_scaled(9));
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
    assert_int_equal(sd_fit_offset_power(x, y, s, 3, 1.0, &r, &err), SD_EINVAL);
    gsl_rng_free(rng);
}

/* A synthetic SS flow curve: gdot = A (sigma - sc)^beta with A = 2.0,
 * sc = 1.5e-3, beta = 2.3 (physics.md §10's SS exponent) at HB_N rates spaced
 * evenly in log over 2.5 decades, 1e-6 .. 3.16e-4, so sigma - sc runs
 * from 1.8e-3 to 2.2e-2. The error of each sigma is 1.5 % of it; with
 * `rng`, sigma gets Gaussian noise of that standard deviation. */
#define HB_N 8
static const double hb_A = 2.0, hb_sc = 1.5e-3, hb_beta = 2.3;

static void hb_curve(gsl_rng *rng, double rate[HB_N], double s[HB_N],
                     double s_err[HB_N])
{
    size_t i;
    for (i = 0; i < HB_N; i++) {
        rate[i] = 1e-6 * pow(10.0, 2.5 * (double)i / (double)(HB_N - 1));
        s[i] = hb_sc + pow(rate[i] / hb_A, 1.0 / hb_beta);
        s_err[i] = 0.015 * s[i];
        if (rng != NULL)
            s[i] += gsl_ran_gaussian(rng, s_err[i]);
    }
}

static void test_fit_hb_recovers_known_parameters(void **state)
{
    double rate[HB_N], s[HB_N], s_err[HB_N];
    struct sd_fit_hb r;
    struct sd_error err;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    (void)state;
    /* Exact points: the truth to near rounding and chi^2 ~ 0. */
    hb_curve(NULL, rate, s, s_err);
    assert_int_equal(sd_fit_hb(rate, s, s_err, HB_N, 0, 0.0, 0, 1, &r, &err),
                     SD_OK);
    sd_assert_close(r.A, hb_A, 1e-7, 0);
    sd_assert_close(r.sc, hb_sc, 1e-9, 0);
    sd_assert_close(r.beta, hb_beta, 1e-8, 0);
    assert_true(r.chi2 < 1e-12);
    assert_int_equal(r.dof, HB_N - 3);
    assert_int_equal(r.fixed_sc, 0);
    assert_true(isnan(r.A_boot) && isnan(r.sc_boot) && isnan(r.beta_boot));
    assert_true(r.nboot_ok == 0);
    /* Noisy points: the truth within 3 of the fit's errors. */
    gsl_rng_set(rng, sd_test_seed(4711));
    hb_curve(rng, rate, s, s_err);
    assert_int_equal(sd_fit_hb(rate, s, s_err, HB_N, 0, 0.0, 0, 1, &r, &err),
                     SD_OK);
    print_message("A %.4g +- %.2g, sc %.5g +- %.2g, beta %.4g +- %.2g, "
                  "chi2 %.3g / %d\n",
                  r.A, r.A_err, r.sc, r.sc_err, r.beta, r.beta_err, r.chi2,
                  r.dof);
    assert_true(r.A_err > 0.0 && r.sc_err > 0.0 && r.beta_err > 0.0);
    sd_assert_close(r.A, hb_A, 0, 3.0 * r.A_err);
    sd_assert_close(r.sc, hb_sc, 0, 3.0 * r.sc_err);
    sd_assert_close(r.beta, hb_beta, 0, 3.0 * r.beta_err);
    gsl_rng_free(rng);
}

static void test_fit_hb_errors_cover_truth(void **state)
{
    /* COVERAGE_TRIALS noisy flow curves: the 1-sigma covariance intervals
     * (unscaled) of beta, sc and A should each cover the truth in 68.27 %
     * of them. Over 80000 such curves (seeds 1, 2, 3, 2027) the coverage
     * is 68.4 % (beta), 68.5 % (sc) and 69.3 % (A), docs/fit.md: the fit
     * is nonlinear enough to move it by up to 1 %, which raises the
     * probability of a false failure of the A check from 0.3 % to 0.6 %. */
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    size_t trial, cov_beta = 0, cov_sc = 0, cov_A = 0;
    (void)state;
    gsl_rng_set(rng, sd_test_seed(2027));
    for (trial = 0; trial < COVERAGE_TRIALS; trial++) {
        double rate[HB_N], s[HB_N], s_err[HB_N];
        struct sd_fit_hb r;
        struct sd_error err;
        hb_curve(rng, rate, s, s_err);
        assert_int_equal(
            sd_fit_hb(rate, s, s_err, HB_N, 0, 0.0, 0, 1, &r, &err), SD_OK);
        cov_beta += fabs(r.beta - hb_beta) <= r.beta_err;
        cov_sc += fabs(r.sc - hb_sc) <= r.sc_err;
        cov_A += fabs(r.A - hb_A) <= r.A_err;
    }
    assert_coverage("HB beta", cov_beta, COVERAGE_TRIALS, coverage_gauss);
    assert_coverage("HB sc", cov_sc, COVERAGE_TRIALS, coverage_gauss);
    assert_coverage("HB A", cov_A, COVERAGE_TRIALS, coverage_gauss);
    gsl_rng_free(rng);
}

static void test_fit_hb_fixed_sc_recovers_A_and_beta(void **state)
{
    double rate[HB_N], s[HB_N], s_err[HB_N];
    struct sd_fit_hb r;
    struct sd_error err;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    (void)state;
    gsl_rng_set(rng, sd_test_seed(913));
    hb_curve(rng, rate, s, s_err);
    assert_int_equal(sd_fit_hb(rate, s, s_err, HB_N, 1, hb_sc, 0, 1, &r, &err),
                     SD_OK);
    print_message("fixed sc: A %.4g +- %.2g, beta %.4g +- %.2g\n", r.A, r.A_err,
                  r.beta, r.beta_err);
    assert_int_equal(r.dof, HB_N - 2);
    assert_int_equal(r.fixed_sc, 1);
    sd_assert_bits_equal(r.sc, hb_sc);
    sd_assert_bits_equal(r.sc_err, 0.0);
    sd_assert_close(r.A, hb_A, 0, 3.0 * r.A_err);
    sd_assert_close(r.beta, hb_beta, 0, 3.0 * r.beta_err);
    /* Knowing sc tightens beta compared with fitting it. */
    {
        struct sd_fit_hb f;
        assert_int_equal(
            sd_fit_hb(rate, s, s_err, HB_N, 0, 0.0, 0, 1, &f, &err), SD_OK);
        assert_true(r.beta_err < f.beta_err);
    }
    /* The smallest allowed size: 3 points with sc fixed. */
    assert_int_equal(sd_fit_hb(rate, s, s_err, 3, 1, hb_sc, 0, 1, &r, &err),
                     SD_OK);
    assert_int_equal(r.dof, 1);
    gsl_rng_free(rng);
}

static void test_fit_hb_bootstrap_matches_covariance(void **state)
{
    /* On a curve with Gaussian errors of the stated size the bootstrap
     * over points and the covariance estimate the same spread; accept a
     * factor 2 either way (8 points make the bootstrap itself noisy). */
    double rate[HB_N], s[HB_N], s_err[HB_N];
    struct sd_fit_hb r, again, other, fixed;
    struct sd_error err;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    (void)state;
    gsl_rng_set(rng, sd_test_seed(4711));
    hb_curve(rng, rate, s, s_err);
    assert_int_equal(sd_fit_hb(rate, s, s_err, HB_N, 0, 0.0, 400, 99, &r, &err),
                     SD_OK);
    print_message("bootstrap %zu of 400: A %.2g (cov %.2g), sc %.2g (%.2g), "
                  "beta %.2g (%.2g)\n",
                  r.nboot_ok, r.A_boot, r.A_err, r.sc_boot, r.sc_err,
                  r.beta_boot, r.beta_err);
    assert_true(r.nboot_ok >= 360);
    assert_int_equal(r.boot, SD_FIT_BOOT_OK);
    assert_true(r.nboot_differ >= SD_FIT_BOOT_MIN && r.nboot == 400);
    assert_true(isfinite(r.A_boot) && isfinite(r.sc_boot) &&
                isfinite(r.beta_boot));
    assert_true(r.A_boot > 0.5 * r.A_err && r.A_boot < 2.0 * r.A_err);
    assert_true(r.sc_boot > 0.5 * r.sc_err && r.sc_boot < 2.0 * r.sc_err);
    assert_true(r.beta_boot > 0.5 * r.beta_err &&
                r.beta_boot < 2.0 * r.beta_err);
    /* The same seed gives the same bits; another seed other numbers. */
    assert_int_equal(
        sd_fit_hb(rate, s, s_err, HB_N, 0, 0.0, 400, 99, &again, &err), SD_OK);
    assert_true(again.nboot_ok == r.nboot_ok);
    sd_assert_bits_equal(again.A_boot, r.A_boot);
    sd_assert_bits_equal(again.sc_boot, r.sc_boot);
    sd_assert_bits_equal(again.beta_boot, r.beta_boot);
    sd_assert_bits_equal(again.beta, r.beta);
    assert_int_equal(
        sd_fit_hb(rate, s, s_err, HB_N, 0, 0.0, 400, 100, &other, &err), SD_OK);
    assert_false(sd_test_bits_equal(other.beta_boot, r.beta_boot));
    /* The bootstrap does not move the best fit. */
    sd_assert_bits_equal(other.beta, r.beta);
    /* With sc held, sc_boot is 0 and the others are finite. */
    assert_int_equal(
        sd_fit_hb(rate, s, s_err, HB_N, 1, hb_sc, 200, 99, &fixed, &err),
        SD_OK);
    sd_assert_bits_equal(fixed.sc_boot, 0.0);
    assert_true(isfinite(fixed.A_boot) && fixed.beta_boot > 0.0);
    gsl_rng_free(rng);
}

/* The first n points of a 5-rate noisy curve of the kind of hb_curve,
 * 2.5 decades of rate, seed 1: with n = 4 the old bootstrap refitted 21
 * of 200 resamples, each a permutation of the data, and reported a
 * bootstrap error of exactly 0 for beta. */
static void hb_curve5(double rate[5], double s[5], double s_err[5])
{
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    size_t i;
    gsl_rng_set(rng, sd_test_seed(1));
    for (i = 0; i < 5; i++) {
        rate[i] = 1e-6 * pow(10.0, 2.5 * (double)i / 4.0);
        s[i] = hb_sc + pow(rate[i] / hb_A, 1.0 / hb_beta);
        s_err[i] = 0.015 * s[i];
        s[i] += gsl_ran_gaussian(rng, s_err[i]);
    }
    gsl_rng_free(rng);
}

static void test_fit_hb_bootstrap_na_when_resamples_cannot_differ(void **state)
{
    /* 4 points, 3 free parameters: a resample needs 4 distinct points,
     * i.e. all of them once each, so every refit is the best fit and the
     * bootstrap spread is 0 by construction, not a small error. */
    double rate[5], s[5], s_err[5];
    struct sd_fit_hb r;
    struct sd_error err;
    char note[SD_ERROR_MSG_LEN];
    (void)state;
    hb_curve5(rate, s, s_err);
    assert_int_equal(
        sd_fit_hb(rate, s, s_err, 4, 0, 0.0, 200, 20240613u, &r, &err), SD_OK);
    print_message("4 points: %zu of %zu refitted, %zu differ, beta_boot %g\n",
                  r.nboot_ok, r.nboot, r.nboot_differ, r.beta_boot);
    assert_int_equal(r.boot, SD_FIT_BOOT_NO_FREEDOM);
    assert_true(r.nboot == 200 && r.nboot_differ == 0);
    assert_true(isnan(r.beta_boot) && isnan(r.sc_boot) && isnan(r.A_boot));
    sd_fit_hb_boot_note(&r, note, sizeof note);
    assert_string_equal(note, "n/a: 4 points, 3 free parameters: a "
                              "resample cannot differ from the data");
    /* The same with s_c fixed: 3 points, 2 parameters. */
    assert_int_equal(
        sd_fit_hb(rate, s, s_err, 3, 1, hb_sc, 200, 20240613u, &r, &err),
        SD_OK);
    assert_int_equal(r.boot, SD_FIT_BOOT_NO_FREEDOM);
    assert_true(isnan(r.beta_boot));
    /* 5 points but only 60 resamples: about 20 refits, fewer than
     * SD_FIT_BOOT_MIN of them unlike the data (the old code gave 0.011). */
    assert_int_equal(
        sd_fit_hb(rate, s, s_err, 5, 0, 0.0, 60, 20240613u, &r, &err), SD_OK);
    print_message("5 points, 60 resamples: %zu refitted, %zu differ\n",
                  r.nboot_ok, r.nboot_differ);
    assert_int_equal(r.boot, SD_FIT_BOOT_TOO_FEW);
    assert_true(r.nboot_differ < SD_FIT_BOOT_MIN);
    assert_true(r.nboot_differ > 0 && r.nboot_differ <= r.nboot_ok);
    assert_true(isnan(r.beta_boot));
    sd_fit_hb_boot_note(&r, note, sizeof note);
    assert_non_null(strstr(note, "at least 50 needed"));
    /* nboot = 0: not asked for. */
    assert_int_equal(sd_fit_hb(rate, s, s_err, 5, 0, 0.0, 0, 1, &r, &err),
                     SD_OK);
    assert_int_equal(r.boot, SD_FIT_BOOT_NONE);
}

static void test_fit_chi2_p_and_doubts(void **state)
{
    /* Known answers: for 2 dof Q(x) = exp(-x/2), so Q(2) = exp(-1) and
     * Q(9.21034) = 0.01 (9.21034 = -2 ln 0.01); for 1 dof Q(1) =
     * erfc(1/sqrt 2) = 0.3173105. */
    (void)state;
    sd_assert_close(sd_fit_chi2_p(2.0, 2), exp(-1.0), 1e-12, 0);
    sd_assert_close(sd_fit_chi2_p(-2.0 * log(0.01), 2), 0.01, 1e-12, 0);
    sd_assert_close(sd_fit_chi2_p(1.0, 1), 0.3173105078629141, 1e-12, 0);
    assert_true(isnan(sd_fit_chi2_p(1.0, 0)));
    sd_assert_close(sd_fit_chi2_scale(18.0, 2), 3.0, 1e-15, 0);
    assert_true(isnan(sd_fit_chi2_scale(1.0, 0)));
    /* Just above and below the p = 0.01 line at 2 dof, and the dof rule. */
    assert_true(sd_fit_doubts(9.20, 2) == 0u);
    assert_true(sd_fit_doubts(9.22, 2) == SD_FIT_DOUBT_CHI2);
    assert_true(sd_fit_doubts(0.3, 1) == SD_FIT_DOUBT_DOF);
    assert_true(sd_fit_doubts(30.0, 1) ==
                (SD_FIT_DOUBT_DOF | SD_FIT_DOUBT_CHI2));
}

static void test_fit_hb_flags_doubtful_fits(void **state)
{
    double rate[HB_N], s[HB_N], s_err[HB_N], small[HB_N];
    struct sd_fit_hb r;
    struct sd_error err;
    char note[SD_ERROR_MSG_LEN];
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    size_t i;
    (void)state;
    /* A good curve: no doubt (seed 4711 gives chi2 well inside). */
    gsl_rng_set(rng, sd_test_seed(4711));
    hb_curve(rng, rate, s, s_err);
    assert_int_equal(sd_fit_hb(rate, s, s_err, HB_N, 0, 0.0, 0, 1, &r, &err),
                     SD_OK);
    print_message("good curve: chi2 %.3g / %d, p %.3g\n", r.chi2, r.dof,
                  r.chi2_p);
    assert_true(r.flags == 0u);
    sd_fit_hb_doubt_note(&r, "sigma", note, sizeof note);
    assert_string_equal(note, "");
    /* The same points with errors 10 times too small: chi2/dof ~ 100. */
    for (i = 0; i < HB_N; i++)
        small[i] = 0.1 * s_err[i];
    assert_int_equal(sd_fit_hb(rate, s, small, HB_N, 0, 0.0, 0, 1, &r, &err),
                     SD_OK);
    print_message("errors / 10: chi2 %.3g / %d, p %.3g\n", r.chi2, r.dof,
                  r.chi2_p);
    assert_true(r.flags == SD_FIT_DOUBT_CHI2);
    assert_true(r.chi2_p < SD_FIT_CHI2_P_MIN);
    sd_assert_close(r.chi2_p, sd_fit_chi2_p(r.chi2, r.dof), 1e-15, 0);
    /* An exact curve with a negative threshold sc = -4e-4: fitted back
     * to rounding, and flagged as no physical yield value. */
    for (i = 0; i < HB_N; i++)
        s[i] = -4e-4 + pow(rate[i] / hb_A, 1.0 / hb_beta);
    assert_int_equal(sd_fit_hb(rate, s, s_err, HB_N, 0, 0.0, 0, 1, &r, &err),
                     SD_OK);
    sd_assert_close(r.sc, -4e-4, 1e-8, 0);
    assert_true(r.flags == SD_FIT_DOUBT_SC_NEG);
    /* 4 of those points: 1 dof as well. */
    assert_int_equal(sd_fit_hb(rate, s, s_err, 4, 0, 0.0, 0, 1, &r, &err),
                     SD_OK);
    assert_true(r.flags == (SD_FIT_DOUBT_SC_NEG | SD_FIT_DOUBT_DOF));
    sd_fit_hb_doubt_note(&r, "f", note, sizeof note);
    assert_string_equal(note, "f_c < 0, 1 dof");
    gsl_rng_free(rng);
}

/* rms dv ~ gdot^0.67 (physics.md §10): y = 0.37 x^0.67 at 9 x spaced evenly in
 * log over 3 decades, 1e-5 .. 1e-2, y_err 3 % of y. */
#define POW_N 9
static void pow_curve(gsl_rng *rng, double x[POW_N], double y[POW_N],
                      double y_err[POW_N])
{
    size_t i;
    for (i = 0; i < POW_N; i++) {
        x[i] = 1e-5 * pow(10.0, 3.0 * (double)i / (double)(POW_N - 1));
        y[i] = 0.37 * pow(x[i], 0.67);
        y_err[i] = 0.03 * y[i];
        if (rng != NULL)
            y[i] += gsl_ran_gaussian(rng, y_err[i]);
    }
}

static void test_fit_pow_recovers_exponent(void **state)
{
    double x[POW_N], y[POW_N], y_err[POW_N];
    struct sd_fit_pow r;
    struct sd_error err;
    gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
    size_t trial, cov_b = 0, cov_A = 0;
    (void)state;
    pow_curve(NULL, x, y, y_err);
    assert_int_equal(sd_fit_pow(x, y, y_err, POW_N, &r, &err), SD_OK);
    sd_assert_close(r.b, 0.67, 1e-10, 0);
    sd_assert_close(r.A, 0.37, 1e-9, 0);
    assert_true(r.chi2 < 1e-16);
    assert_int_equal(r.dof, POW_N - 2);
    gsl_rng_set(rng, sd_test_seed(31337));
    pow_curve(rng, x, y, y_err);
    assert_int_equal(sd_fit_pow(x, y, y_err, POW_N, &r, &err), SD_OK);
    print_message("b %.4g +- %.2g, A %.4g +- %.2g\n", r.b, r.b_err, r.A,
                  r.A_err);
    sd_assert_close(r.b, 0.67, 0, 3.0 * r.b_err);
    sd_assert_close(r.A, 0.37, 0, 3.0 * r.A_err);
    /* Coverage of the unscaled errors over COVERAGE_TRIALS curves: 68.27 %
     * each (20000 curves gave 68.2 % for both, docs/fit.md). */
    for (trial = 0; trial < COVERAGE_TRIALS; trial++) {
        pow_curve(rng, x, y, y_err);
        assert_int_equal(sd_fit_pow(x, y, y_err, POW_N, &r, &err), SD_OK);
        cov_b += fabs(r.b - 0.67) <= r.b_err;
        cov_A += fabs(r.A - 0.37) <= r.A_err;
    }
    assert_coverage("power-law b", cov_b, COVERAGE_TRIALS, coverage_gauss);
    assert_coverage("power-law A", cov_A, COVERAGE_TRIALS, coverage_gauss);
    gsl_rng_free(rng);
}

static void test_fit_hb_and_pow_reject_bad_input(void **state)
{
    double rate[HB_N], s[HB_N], s_err[HB_N];
    struct sd_fit_hb r;
    struct sd_fit_pow pr;
    struct sd_error err;
    (void)state;
    hb_curve(NULL, rate, s, s_err);
    assert_int_equal(sd_fit_hb(rate, s, s_err, 3, 0, 0.0, 0, 1, &r, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "at least 4 points, got 3"));
    assert_int_equal(sd_fit_hb(rate, s, s_err, 2, 1, hb_sc, 0, 1, &r, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "at least 3 points, got 2"));
    s_err[2] = 0.0;
    assert_int_equal(sd_fit_hb(rate, s, s_err, HB_N, 0, 0.0, 0, 1, &r, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "point 2: s_err = 0"));
    s_err[2] = 0.015 * s[2];
    rate[5] = -rate[5];
    assert_int_equal(sd_fit_hb(rate, s, s_err, HB_N, 0, 0.0, 0, 1, &r, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "point 5: rate = -"));
    rate[5] = -rate[5];
    s[6] = (double)NAN;
    assert_int_equal(sd_fit_hb(rate, s, s_err, HB_N, 0, 0.0, 0, 1, &r, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "point 6: s = nan"));
    hb_curve(NULL, rate, s, s_err);
    assert_int_equal(
        sd_fit_hb(rate, s, s_err, HB_N, 1, HUGE_VAL, 0, 1, &r, &err),
        SD_EINVAL);
    assert_non_null(strstr(err.msg, "fixed threshold"));
    assert_int_equal(sd_fit_pow(rate, s, s_err, 2, &pr, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "at least 3 points, got 2"));
    s[1] = 0.0;
    assert_int_equal(sd_fit_pow(rate, s, s_err, HB_N, &pr, &err), SD_EINVAL);
    assert_non_null(strstr(err.msg, "point 1"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fit_recovers_exact_power_law),
        cmocka_unit_test(test_fit_errors_cover_truth_on_noisy_data),
        cmocka_unit_test(test_fit_rejects_bad_input),
        cmocka_unit_test(test_fit_offset_power_recovers_finite_size_law),
        cmocka_unit_test(test_fit_hb_recovers_known_parameters),
        cmocka_unit_test(test_fit_hb_errors_cover_truth),
        cmocka_unit_test(test_fit_hb_fixed_sc_recovers_A_and_beta),
        cmocka_unit_test(test_fit_hb_bootstrap_matches_covariance),
        cmocka_unit_test(test_fit_hb_bootstrap_na_when_resamples_cannot_differ),
        cmocka_unit_test(test_fit_chi2_p_and_doubts),
        cmocka_unit_test(test_fit_hb_flags_doubtful_fits),
        cmocka_unit_test(test_fit_pow_recovers_exponent),
        cmocka_unit_test(test_fit_hb_and_pow_reject_bad_input),
    };
    return cmocka_run_group_tests_name("fit", tests, NULL, NULL);
}
