/**
 * @file fit.h
 * Power law with a threshold, y = A (x - xc)^beta for x > xc, by weighted
 * nonlinear least squares (GSL multifit_nlinear, trust-region
 * Levenberg–Marquardt), minimising chi^2 (SPEC §9).
 *
 * The fit is done on log y, with residuals
 *   r_i = (ln y_i - ln A - beta ln(x_i - xc)) / (sigma_i / y_i),
 * and xc = min_i x_i - exp(u) so that every x_i - xc stays positive. Used
 * for p0 against phi (p ~ (phi - phi_J)^(alpha - 1)).
 *
 * Herschel–Bulkley flow curves, rate = A (s - sc)^beta, are fitted by
 * sd_fit_hb with the errors on s (SPEC §9, §10), and plain power laws
 * y = A x^b by sd_fit_pow; see docs/fit.md for the residuals, the error
 * estimates and their measured coverage.
 */
#ifndef SOFTDISK_FIT_H
#define SOFTDISK_FIT_H

#include "softdisk/error.h"

#include <stddef.h>
#include <stdint.h>

/** Result of a power-law fit with its 1-sigma errors. */
struct sd_fit_power {
    double A, A_err;       /**< prefactor, units of y / units of x^beta */
    double xc, xc_err;     /**< threshold, units of x */
    double beta, beta_err; /**< exponent */
    double chi2;           /**< chi^2 at the minimum */
    size_t dof;            /**< n - 3 */
    size_t iterations;     /**< solver iterations */
};

/**
 * Fit y = A (x - xc)^beta.
 * @param[in] x, y, sigma n points with y > 0 and sigma > 0
 * @param[in] xc0, beta0 starting guesses, xc0 < min x
 * @return SD_EINVAL for fewer than 4 points or bad values;
 *         SD_EMAXITER if GSL does not converge
 */
enum sd_status sd_fit_power_threshold(const double *x, const double *y,
                                      const double *sigma, size_t n,
                                      double xc0, double beta0,
                                      struct sd_fit_power *out,
                                      struct sd_error *err);

/**
 * Fit y = c + a x^(-b) (finite-size scaling, e.g. f_c(N) = f_c^inf +
 * a N^-b) by weighted least squares with GSL multifit_nlinear. The result
 * uses the fields of struct sd_fit_power: xc = c, A = a, beta = b.
 * @param[in] b0 starting exponent
 * @return SD_EINVAL for fewer than 4 points, x <= 0 or sigma <= 0;
 *         SD_EMAXITER if GSL does not converge
 */
enum sd_status sd_fit_offset_power(const double *x, const double *y,
                                   const double *sigma, size_t n, double b0,
                                   struct sd_fit_power *out,
                                   struct sd_error *err);

/**
 * A Herschel-Bulkley fit rate = A (s - sc)^beta (s: stress sigma for SS,
 * self-force f for SRF). Units: s and sc in units of s (eps/r0^2 for
 * sigma, eps/r0 for f), rate in units of the rate (1/t0 for gdot and
 * gdot^R), A in rate / s^beta; beta is a number.
 */
struct sd_fit_hb {
    double A, sc, beta;              /**< best fit */
    double A_err, sc_err, beta_err;  /**< 1-sigma errors from the covariance (J^T J)^-1 of GSL multifit_nlinear, not scaled by chi2/dof: s_err are taken as known standard errors (docs/fit.md); sc_err = 0 if fixed_sc */
    double A_boot, sc_boot, beta_boot; /**< bootstrap standard errors over points (resampling the points with replacement, refitting), NaN if nboot == 0 (or fewer than 2 refits converged); sc_boot = 0 if fixed_sc */
    size_t nboot_ok;                 /**< bootstrap refits that converged */
    double chi2;                     /**< chi^2 at the minimum */
    int dof;                         /**< n - free parameters */
    int fixed_sc;                    /**< 1 if sc was held at the given value */
};

/**
 * Fit rate_i = A (s_i - sc)^beta by weighted nonlinear least squares, the
 * errors being on s (s_err_i > 0; rates exact and > 0). The residual is
 * that of the inverse form s = sc + (rate/A)^(1/beta), with the error on
 * the measured quantity s:
 *   r_i = (sc + (rate_i/A)^(1/beta) - s_i) / s_err_i,
 * so no s_i - sc need be positive during the search. Internally the
 * parameters are (ln D, beta, sc) with D = (r_ref/A)^(1/beta), r_ref the
 * geometric mean of the rates, i.e. s = sc + D (rate/r_ref)^(1/beta),
 * which keeps the problem well conditioned; errors go back to A by the
 * full covariance. Start: for several sc0 = min s - c (max s - min s)
 * (c = 0.02 .. 2; only sc_fixed with fix_sc), a weighted straight line
 * ln(s - sc0) = ln D + ln(rate/r_ref)/beta, keeping the start of least
 * chi^2. Trust-region Levenberg–Marquardt (GSL multifit_nlinear).
 * fix_sc: hold sc = sc_fixed (2 free parameters) instead of fitting it.
 * nboot: bootstrap resamples (0: none); seed: their RNG seed
 * (deterministic: stream SD_RNG_BOOTSTRAP of @p seed, docs/rng.md). Each
 * resample draws n point indices with replacement and refits from the
 * best fit; a resample with fewer distinct points than free parameters + 1,
 * or whose refit does not converge, is not counted in nboot_ok.
 * @param[in] rate, s, s_err n points each (rate_i > 0, s_err_i > 0, all
 *            finite, not all s_i equal)
 * @param[out] out the fit; unchanged on error
 * @param[out] err filled on error
 * @return SD_EINVAL naming the bad point/value (fewer than 4 points, or 3
 *         with fix_sc; non-positive rate or error; non-finite); SD_ENOMEM;
 *         SD_EMAXITER if the fit does not converge
 */
enum sd_status sd_fit_hb(const double *rate, const double *s, const double *s_err, size_t n,
                         int fix_sc, double sc_fixed, size_t nboot, uint64_t seed,
                         struct sd_fit_hb *out, struct sd_error *err);

/**
 * A power law y = A x^b (A in units of y / x^b). A_err, b_err are 1-sigma
 * errors from the covariance, not scaled by chi2/dof (y_err are taken as
 * known standard errors); dof = n - 2.
 */
struct sd_fit_pow {
    double A, b, A_err, b_err, chi2;
    int dof;
};

/**
 * Fit y_i = A x_i^b with errors y_err_i on y (x > 0, y > 0) by weighted
 * least squares: residual r_i = (A x_i^b - y_i)/y_err_i, minimised with
 * GSL multifit_nlinear from the weighted straight line through
 * (ln x, ln y); internally y = A' (x/x_ref)^b with x_ref the geometric
 * mean of x, errors carried to A by the full covariance.
 * @param[in] x, y, y_err n points each, all > 0 and finite, not all x equal
 * @param[out] out the fit; unchanged on error
 * @return SD_EINVAL for fewer than 3 points or bad values (naming the
 *         point); SD_ENOMEM; SD_EMAXITER if the fit does not converge
 */
enum sd_status sd_fit_pow(const double *x, const double *y, const double *y_err, size_t n,
                          struct sd_fit_pow *out, struct sd_error *err);

#endif
