/**
 * @file fit.h
 * Power law with a threshold, y = A (x - xc)^beta for x > xc, by weighted
 * nonlinear least squares (GSL multifit_nlinear, trust-region
 * Levenberg–Marquardt), minimising chi^2 (SPEC §9).
 *
 * The fit is done on log y, with residuals
 *   r_i = (ln y_i - ln A - beta ln(x_i - xc)) / (sigma_i / y_i),
 * and xc = min_i x_i - exp(u) so that every x_i - xc stays positive. Used
 * for p0 against phi (p ~ (phi - phi_J)^(alpha - 1)) and, later, for
 * Herschel–Bulkley flow curves.
 */
#ifndef SOFTDISK_FIT_H
#define SOFTDISK_FIT_H

#include "softdisk/error.h"

#include <stddef.h>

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

#endif
