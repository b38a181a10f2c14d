/**
 * @file fit.h
 * Power law with a threshold, y = A (x - xc)^beta for x > xc, by weighted
 * nonlinear least squares (GSL multifit_nlinear, trust-region
 * Levenberg–Marquardt), minimising chi^2 (physics.md §9).
 *
 * The fit is done on log y, with residuals
 *   r_i = (ln y_i - ln A - beta ln(x_i - xc)) / (sigma_i / y_i),
 * and xc = min_i x_i - exp(u) so that every x_i - xc stays positive. Used
 * for p0 against phi (p ~ (phi - phi_J)^(alpha - 1)).
 *
 * Herschel–Bulkley flow curves, rate = A (s - sc)^beta, are fitted by
 * sd_fit_hb with the errors on s (physics.md §9, §10), and plain power laws
 * y = A x^b by sd_fit_pow; see docs/fit.md for the residuals, the error
 * estimates and their measured coverage.
 */
#ifndef SOFTDISK_FIT_H
#define SOFTDISK_FIT_H

#include "softdisk/error.h"

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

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
                                      const double *sigma, size_t n, double xc0,
                                      double beta0, struct sd_fit_power *out,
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

/*
 * How far a fit can be trusted (docs/fit.md, "When a fit is doubtful").
 * Every printed fit of softdisk (flowcurve, corr, tools/powfit) is
 * checked against these and says so next to its numbers.
 */

/** Smallest p-value P(chi2_dof >= chi2) of a fit taken as describing its
 *  points; below it chi2/dof is "much larger than 1": at dof = 1, 2, 5
 *  that is chi2/dof above 6.6, 4.6, 3.0. */
#define SD_FIT_CHI2_P_MIN 0.01

/** Fewest degrees of freedom of a fit whose chi2 says anything: with 0 or
 *  1 the fit can pass through the points whatever the law. */
#define SD_FIT_DOF_MIN 2

/** Fewest bootstrap refits of resamples that differ from the data for a
 *  bootstrap error: the half-width of the central 68 % of m refits is
 *  itself uncertain by about 1/sqrt(m), 14 % at m = 50. */
#define SD_FIT_BOOT_MIN 50

/** Doubts about a fit, a bit mask (sd_fit_hb.flags, sd_fit_doubts). */
enum sd_fit_doubt {
    SD_FIT_DOUBT_CHI2 = 1,  /**< p-value below SD_FIT_CHI2_P_MIN */
    SD_FIT_DOUBT_DOF = 2,   /**< fewer than SD_FIT_DOF_MIN dof */
    SD_FIT_DOUBT_SC_NEG = 4 /**< HB threshold (yield value) below 0 */
};

/** What came of a bootstrap (sd_fit_hb.boot). */
enum sd_fit_boot {
    SD_FIT_BOOT_NONE = 0,       /**< not asked for (nboot = 0) */
    SD_FIT_BOOT_OK = 1,         /**< errors from at least SD_FIT_BOOT_MIN
                                     refits of resamples unlike the data */
    SD_FIT_BOOT_NO_FREEDOM = 2, /**< n <= free parameters + 1: a resample
                                     with enough distinct points holds
                                     every point once, i.e. is the data */
    SD_FIT_BOOT_TOO_FEW = 3     /**< fewer than SD_FIT_BOOT_MIN refits of
                                     resamples that differ from the data */
};

/**
 * The p-value of a fit, Q(chi2 | dof) = P(chi2_dof >= chi2), by
 * gsl_cdf_chisq_Q.
 * @return NaN for dof < 1 or a non-finite chi2
 */
double sd_fit_chi2_p(double chi2, int dof);

/**
 * The factor sqrt(chi2/dof) by which a covariance error is scaled when
 * the scatter of the points, not their stated errors, is trusted.
 * @return NaN for dof < 1
 */
double sd_fit_chi2_scale(double chi2, int dof);

/**
 * The doubts of a fit of @p dof degrees of freedom from its chi2 alone:
 * SD_FIT_DOUBT_CHI2 (p-value below SD_FIT_CHI2_P_MIN) and
 * SD_FIT_DOUBT_DOF (dof below SD_FIT_DOF_MIN).
 */
unsigned sd_fit_doubts(double chi2, int dof);

/**
 * Write the errors of one fitted value in the one convention of every
 * printed fit (docs/fit.md): " +- E (cov) +- S (cov*sqrt(chi2/dof))",
 * E the covariance error (the stated errors of the points taken as
 * known), S = E sqrt(chi2/dof) (the errors scaled to the scatter of the
 * points); %.3g, "nan" where a number is not defined.
 */
void sd_fit_print_errors(FILE *fp, double err, double chi2, int dof);

/**
 * Write one line "PREFIXwarning: WHAT: REASON" on @p fp for each doubt
 * of @p flags that SD_FIT_DOUBT_CHI2 or SD_FIT_DOUBT_DOF stand for, with
 * chi2, dof and the p-value in it. @p prefix may be "" (stdout) or a
 * key stem ("hb_" in fit.txt).
 */
void sd_fit_print_doubts(FILE *fp, const char *prefix, const char *what,
                         unsigned flags, double chi2, int dof);

/**
 * A Herschel-Bulkley fit rate = A (s - sc)^beta (s: stress sigma for SS,
 * self-force f for SRF). Units: s and sc in units of s (eps/r0^2 for
 * sigma, eps/r0 for f), rate in units of the rate (1/t0 for gdot and
 * gdot^R), A in rate / s^beta; beta is a number.
 */
struct sd_fit_hb {
    double A, sc, beta; /**< best fit */
    double A_err, sc_err,
        beta_err; /**< 1-sigma errors from the covariance (J^T J)^-1 of GSL
                     multifit_nlinear, not scaled: s_err are taken as known
                     standard errors (docs/fit.md; sd_fit_chi2_scale gives the
                     factor of the scaled ones); sc_err = 0 if fixed_sc */
    double A_boot, sc_boot,
        beta_boot;   /**< bootstrap standard errors over points (resampling the
                        points with replacement, refitting) when boot ==
                        SD_FIT_BOOT_OK, NaN otherwise; sc_boot = 0 if fixed_sc */
    size_t nboot;    /**< resamples drawn (the nboot asked for) */
    size_t nboot_ok; /**< bootstrap refits that converged */
    size_t nboot_differ; /**< of those, the refits of resamples that differ from
                            the data (not every point exactly once) */
    int boot;            /**< enum sd_fit_boot */
    unsigned flags;      /**< enum sd_fit_doubt bits */
    double chi2;         /**< chi^2 at the minimum */
    double chi2_p;       /**< its p-value (sd_fit_chi2_p) */
    int dof;             /**< n - free parameters */
    int fixed_sc;        /**< 1 if sc was held at the given value */
};

/**
 * What the bootstrap of @p h rests on, or why it gives no errors, as one
 * phrase for after "bootstrap_ok K of N": "78 differ from the data",
 * "n/a: 4 points, 3 free parameters: a resample cannot differ from the
 * data", "n/a: 12 of them differ from the data, at least 50 needed" or
 * "n/a: not asked for".
 */
void sd_fit_hb_boot_note(const struct sd_fit_hb *h, char *buf, size_t len);

/**
 * The doubts of @p h as one short phrase for a plot title, e.g.
 * "sigma_c < 0, chi2/dof = 5.62 (p = 0.0036), 1 dof"; "" if none.
 * @param[in] stress the name of s ("sigma" or "f")
 */
void sd_fit_hb_doubt_note(const struct sd_fit_hb *h, const char *stress,
                          char *buf, size_t len);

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
 * or whose refit does not converge, is not counted in nboot_ok. The
 * bootstrap errors are given (boot = SD_FIT_BOOT_OK) only when
 * n > free parameters + 1 and at least SD_FIT_BOOT_MIN refits come from
 * resamples that differ from the data; otherwise they are NaN and boot
 * says why. flags: SD_FIT_DOUBT_CHI2, SD_FIT_DOUBT_DOF (sd_fit_doubts)
 * and SD_FIT_DOUBT_SC_NEG (sc < 0: no physical yield value).
 * @param[in] rate, s, s_err n points each (rate_i > 0, s_err_i > 0, all
 *            finite, not all s_i equal)
 * @param[out] out the fit; unchanged on error
 * @param[out] err filled on error
 * @return SD_EINVAL naming the bad point/value (fewer than 4 points, or 3
 *         with fix_sc; non-positive rate or error; non-finite); SD_ENOMEM;
 *         SD_EMAXITER if the fit does not converge
 */
enum sd_status sd_fit_hb(const double *rate, const double *s,
                         const double *s_err, size_t n, int fix_sc,
                         double sc_fixed, size_t nboot, uint64_t seed,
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
enum sd_status sd_fit_pow(const double *x, const double *y, const double *y_err,
                          size_t n, struct sd_fit_pow *out,
                          struct sd_error *err);

#endif
