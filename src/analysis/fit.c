/* Power laws with and without a threshold, and Herschel–Bulkley flow
 * curves, by weighted nonlinear least squares (docs/fit.md). */
#include "softdisk/fit.h"

#include "softdisk/rng.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_sort.h>
#include <gsl/gsl_statistics.h>
#include <gsl/gsl_vector.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct data {
    const double *x, *y, *sigma;
    size_t n;
    double xmin;
};

/* Parameters p = (ln A, u, beta) with xc = xmin - exp(u). */
static int residual(const gsl_vector *p, void *vd, gsl_vector *r)
{
    const struct data *d = vd;
    const double lnA = gsl_vector_get(p, 0);
    const double xc = d->xmin - exp(gsl_vector_get(p, 1));
    const double beta = gsl_vector_get(p, 2);
    size_t i;
    for (i = 0; i < d->n; i++) {
        double s = d->sigma[i] / d->y[i];
        double model = lnA + beta * log(d->x[i] - xc);
        gsl_vector_set(r, i, (log(d->y[i]) - model) / s);
    }
    return GSL_SUCCESS;
}

static int jacobian(const gsl_vector *p, void *vd, gsl_matrix *J)
{
    const struct data *d = vd;
    const double eu = exp(gsl_vector_get(p, 1));
    const double xc = d->xmin - eu;
    const double beta = gsl_vector_get(p, 2);
    size_t i;
    for (i = 0; i < d->n; i++) {
        double s = d->sigma[i] / d->y[i];
        double dx = d->x[i] - xc;
        gsl_matrix_set(J, i, 0, -1.0 / s);
        /* d/du of -beta ln(x - xc) with dxc/du = -exp(u). */
        gsl_matrix_set(J, i, 1, -beta * eu / dx / s);
        gsl_matrix_set(J, i, 2, -log(dx) / s);
    }
    return GSL_SUCCESS;
}

/* The largest number of free parameters of any fit here. */
#define FIT_PMAX 3

/* Solve a weighted least-squares problem of fdf->p <= FIT_PMAX parameters
 * from `start` with trust-region Levenberg–Marquardt (GSL
 * multifit_nlinear). Returns the parameters, their covariance
 * (J^T J)^-1 unscaled, row-major p x p in `cov`, chi^2 = |r|^2 and the
 * number of iterations. SD_EMAXITER when GSL reports no convergence or the
 * parameters are not finite. */
static enum sd_status solve(gsl_multifit_nlinear_fdf *fdf, const double *start,
                            double *par, double *cov, double *chi2,
                            size_t *iters, const char *what,
                            struct sd_error *err)
{
    gsl_multifit_nlinear_parameters fpar =
        gsl_multifit_nlinear_default_parameters();
    gsl_multifit_nlinear_workspace *w = NULL;
    gsl_matrix *c = NULL;
    gsl_vector *p0 = NULL;
    enum sd_status st = SD_OK;
    const size_t p = fdf->p;
    int info = 0, gst;
    size_t j, k;
    SD_ASSERT(p >= 1 && p <= FIT_PMAX && fdf->n > p);
    SD_ASSERT(start != NULL && par != NULL && cov != NULL && chi2 != NULL);
    w = gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fpar, fdf->n,
                                   p);
    c = gsl_matrix_alloc(p, p);
    p0 = gsl_vector_alloc(p);
    if (w == NULL || c == NULL || p0 == NULL) {
        st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                          "no memory for the %s", what);
        goto out;
    }
    for (k = 0; k < p; k++)
        gsl_vector_set(p0, k, start[k]);
    gsl_multifit_nlinear_init(p0, fdf, w);
    gst = gsl_multifit_nlinear_driver(500, 1e-12, 1e-12, 1e-12, NULL, NULL,
                                      &info, w);
    if (gst != GSL_SUCCESS) {
        st = sd_error_set(err, SD_EMAXITER, __FILE__, __LINE__,
                          "%s did not converge: %s", what, gsl_strerror(gst));
        goto out;
    }
    gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w), 0.0, c);
    gsl_blas_ddot(gsl_multifit_nlinear_residual(w),
                  gsl_multifit_nlinear_residual(w), chi2);
    for (k = 0; k < p; k++) {
        par[k] = gsl_vector_get(w->x, k);
        for (j = 0; j < p; j++)
            cov[k * p + j] = gsl_matrix_get(c, k, j);
        if (!isfinite(par[k]) || !isfinite(cov[k * p + k])) {
            st = sd_error_set(err, SD_EMAXITER, __FILE__, __LINE__,
                              "%s did not converge: parameter %zu is %g "
                              "with variance %g",
                              what, k, par[k], cov[k * p + k]);
            goto out;
        }
    }
    if (iters != NULL)
        *iters = gsl_multifit_nlinear_niter(w);
out:
    gsl_multifit_nlinear_free(w);
    gsl_matrix_free(c);
    gsl_vector_free(p0);
    return st;
}

/* A 3-parameter fit by solve(), with 1-sigma errors from the covariance
 * scaled by sqrt(chi^2/dof) when that exceeds 1, so errors are not
 * underestimated when the sigmas are. */
static enum sd_status solve3(gsl_multifit_nlinear_fdf *fdf,
                             const double start[3], double par[3],
                             double perr[3], double *chi2, size_t *iters,
                             const char *what, struct sd_error *err)
{
    double cov[9], c;
    const size_t dof = fdf->n - 3;
    enum sd_status st;
    size_t k;
    SD_ASSERT(fdf->p == 3);
    st = solve(fdf, start, par, cov, chi2, iters, what, err);
    if (st != SD_OK)
        return st;
    c = (dof > 0 && *chi2 / (double)dof > 1.0) ? sqrt(*chi2 / (double)dof)
                                               : 1.0;
    for (k = 0; k < 3; k++)
        perr[k] = c * sqrt(cov[k * 3 + k]);
    return SD_OK;
}

enum sd_status sd_fit_power_threshold(const double *x, const double *y,
                                      const double *sigma, size_t n, double xc0,
                                      double beta0, struct sd_fit_power *out,
                                      struct sd_error *err)
{
    gsl_multifit_nlinear_fdf fdf;
    struct data d;
    double ymax = 0.0, start[3], par[3], perr[3];
    size_t i, imax = 0;
    enum sd_status st;
    if (n < 4)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "a 3-parameter fit needs at least 4 points, got %zu",
                        n);
    d.x = x;
    d.y = y;
    d.sigma = sigma;
    d.n = n;
    d.xmin = x[0];
    for (i = 0; i < n; i++) {
        if (!(y[i] > 0.0 && sigma[i] > 0.0 && isfinite(x[i]) &&
              isfinite(y[i]) && isfinite(sigma[i])))
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "point %zu: (x, y, sigma) = (%g, %g, %g) needs "
                            "y > 0 and sigma > 0",
                            i, x[i], y[i], sigma[i]);
        if (x[i] < d.xmin)
            d.xmin = x[i];
        if (y[i] > ymax)
            ymax = y[i];
    }
    if (!(xc0 < d.xmin))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "starting threshold %g must lie below the smallest "
                        "x = %g",
                        xc0, d.xmin);
    fdf.f = residual;
    fdf.df = jacobian;
    fdf.fvv = NULL;
    fdf.n = n;
    fdf.p = 3;
    fdf.params = &d;
    start[1] = log(d.xmin - xc0);
    start[2] = beta0;
    /* ln A from the largest point under the starting guesses. */
    for (i = 0; i < n; i++)
        if (y[i] == ymax)
            imax = i;
    start[0] = log(ymax) - beta0 * log(x[imax] - xc0);
    st = solve3(&fdf, start, par, perr, &out->chi2, &out->iterations,
                "power-law fit", err);
    if (st != SD_OK)
        return st;
    out->dof = n - 3;
    /* Back from (ln A, u, beta) to A and xc = xmin - exp(u). */
    out->A = exp(par[0]);
    out->A_err = out->A * perr[0];
    out->xc = d.xmin - exp(par[1]);
    out->xc_err = exp(par[1]) * perr[1];
    out->beta = par[2];
    out->beta_err = perr[2];
    return SD_OK;
}

/* y = c + a x^-b, parameters p = (c, a, b). */
static int op_residual(const gsl_vector *p, void *vd, gsl_vector *r)
{
    const struct data *d = vd;
    const double c = gsl_vector_get(p, 0), a = gsl_vector_get(p, 1);
    const double b = gsl_vector_get(p, 2);
    size_t i;
    for (i = 0; i < d->n; i++)
        gsl_vector_set(r, i,
                       (d->y[i] - (c + a * pow(d->x[i], -b))) / d->sigma[i]);
    return GSL_SUCCESS;
}

static int op_jacobian(const gsl_vector *p, void *vd, gsl_matrix *J)
{
    const struct data *d = vd;
    const double a = gsl_vector_get(p, 1), b = gsl_vector_get(p, 2);
    size_t i;
    for (i = 0; i < d->n; i++) {
        const double xb = pow(d->x[i], -b), s = d->sigma[i];
        gsl_matrix_set(J, i, 0, -1.0 / s);
        gsl_matrix_set(J, i, 1, -xb / s);
        gsl_matrix_set(J, i, 2, a * xb * log(d->x[i]) / s);
    }
    return GSL_SUCCESS;
}

enum sd_status sd_fit_offset_power(const double *x, const double *y,
                                   const double *sigma, size_t n, double b0,
                                   struct sd_fit_power *out,
                                   struct sd_error *err)
{
    gsl_multifit_nlinear_fdf fdf;
    struct data d;
    size_t i, imin = 0, imax = 0;
    double start[3], par[3], perr[3];
    enum sd_status st;
    if (n < 4)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "a 3-parameter fit needs at least 4 points, got %zu",
                        n);
    for (i = 0; i < n; i++) {
        if (!(x[i] > 0.0 && sigma[i] > 0.0 && isfinite(y[i])))
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "point %zu: (x, y, sigma) = (%g, %g, %g) needs "
                            "x > 0 and sigma > 0",
                            i, x[i], y[i], sigma[i]);
        if (x[i] < x[imin])
            imin = i;
        if (x[i] > x[imax])
            imax = i;
    }
    d.x = x;
    d.y = y;
    d.sigma = sigma;
    d.n = n;
    d.xmin = x[imin];
    fdf.f = op_residual;
    fdf.df = op_jacobian;
    fdf.fvv = NULL;
    fdf.n = n;
    fdf.p = 3;
    fdf.params = &d;
    /* Start: c from the largest x, a from the smallest. */
    start[0] = y[imax];
    start[1] = (y[imin] - y[imax]) * pow(x[imin], b0);
    start[2] = b0;
    st = solve3(&fdf, start, par, perr, &out->chi2, &out->iterations,
                "finite-size fit", err);
    if (st != SD_OK)
        return st;
    out->dof = n - 3;
    out->xc = par[0];
    out->xc_err = perr[0];
    out->A = par[1];
    out->A_err = perr[1];
    out->beta = par[2];
    out->beta_err = perr[2];
    return SD_OK;
}

/* Weighted straight line y = a + b x through the points with w_i > 0
 * (normal equations on sums; the points are few and well spread). Returns
 * 0 if fewer than two such points or all their x equal. */
static int line_fit(const double *x, const double *y, const double *w, size_t n,
                    double *a, double *b)
{
    double S = 0.0, Sx = 0.0, Sy = 0.0, Sxx = 0.0, Sxy = 0.0, det;
    size_t i, m = 0;
    for (i = 0; i < n; i++) {
        if (!(w[i] > 0.0))
            continue;
        S += w[i];
        Sx += w[i] * x[i];
        Sy += w[i] * y[i];
        m++;
    }
    if (m < 2)
        return 0;
    /* Centred sums, so det does not cancel. */
    for (i = 0; i < n; i++) {
        double dx;
        if (!(w[i] > 0.0))
            continue;
        dx = x[i] - Sx / S;
        Sxx += w[i] * dx * dx;
        Sxy += w[i] * dx * (y[i] - Sy / S);
    }
    det = Sxx;
    if (!(det > 0.0))
        return 0;
    *b = Sxy / det;
    *a = Sy / S - *b * Sx / S;
    return 1;
}

/* Herschel–Bulkley data. Point k of the fit is point idx[k] of the arrays
 * (a bootstrap resample), or point k when idx is NULL. */
struct hb_data {
    const double *rate, *s, *s_err;
    const size_t *idx;
    size_t n;
    double lnrref; /* ln of the geometric mean rate */
    int fix_sc;
    double sc_fixed;
};

/* Free parameters p = (ln D, beta[, sc]); the model of s is
 *   s_i = sc + e_i,  e_i = exp(ln D + q_i / beta),  q_i = ln rate_i - ln r_ref,
 * i.e. s = sc + (rate/A)^(1/beta) with ln A = ln r_ref - beta ln D. */
static double hb_sc(const struct hb_data *d, const gsl_vector *p)
{
    return d->fix_sc ? d->sc_fixed : gsl_vector_get(p, 2);
}

static int hb_residual(const gsl_vector *p, void *vd, gsl_vector *r)
{
    const struct hb_data *d = vd;
    const double lnD = gsl_vector_get(p, 0), beta = gsl_vector_get(p, 1);
    const double sc = hb_sc(d, p);
    size_t k;
    for (k = 0; k < d->n; k++) {
        const size_t i = d->idx != NULL ? d->idx[k] : k;
        const double q = log(d->rate[i]) - d->lnrref;
        /* r_i = (sc + (rate_i/A)^(1/beta) - s_i) / s_err_i */
        const double e = exp(lnD + q / beta);
        gsl_vector_set(r, k, (sc + e - d->s[i]) / d->s_err[i]);
    }
    return GSL_SUCCESS;
}

static int hb_jacobian(const gsl_vector *p, void *vd, gsl_matrix *J)
{
    const struct hb_data *d = vd;
    const double lnD = gsl_vector_get(p, 0), beta = gsl_vector_get(p, 1);
    size_t k;
    for (k = 0; k < d->n; k++) {
        const size_t i = d->idx != NULL ? d->idx[k] : k;
        const double q = log(d->rate[i]) - d->lnrref;
        const double e = exp(lnD + q / beta), se = d->s_err[i];
        gsl_matrix_set(J, k, 0, e / se);
        /* d e / d beta = -e q / beta^2 */
        gsl_matrix_set(J, k, 1, -e * q / (beta * beta) / se);
        if (!d->fix_sc)
            gsl_matrix_set(J, k, 2, 1.0 / se);
    }
    return GSL_SUCCESS;
}

/* chi^2 of the HB residual at parameters (ln D, beta, sc). */
static double hb_chi2(const struct hb_data *d, double lnD, double beta,
                      double sc)
{
    double c = 0.0;
    size_t k;
    for (k = 0; k < d->n; k++) {
        const size_t i = d->idx != NULL ? d->idx[k] : k;
        const double q = log(d->rate[i]) - d->lnrref;
        const double r = (sc + exp(lnD + q / beta) - d->s[i]) / d->s_err[i];
        c += r * r;
    }
    return c;
}

/* Starting (ln D, beta, sc) for the full data: for each trial threshold
 * sc0, the weighted line ln(s_i - sc0) = ln D + q_i / beta over the
 * points above sc0 (weights ((s_i - sc0)/s_err_i)^2, the error of
 * ln(s - sc0) being s_err/(s - sc0)); the start of least chi^2 wins. The
 * trial thresholds lie below min s by these fractions of the spread; with
 * fix_sc only sc_fixed is tried. Falls back to beta = 1 through the mean. */
static const double hb_start_fractions[] = {0.02, 0.05, 0.1, 0.2,
                                            0.5,  1.0,  2.0};

/* Smallest and largest of n >= 1 values. */
static void range(const double *v, size_t n, double *lo, double *hi)
{
    size_t i;
    SD_ASSERT(n >= 1);
    *lo = *hi = v[0];
    for (i = 1; i < n; i++) {
        *lo = fmin(*lo, v[i]);
        *hi = fmax(*hi, v[i]);
    }
}

static void hb_start(const struct hb_data *d, double smin, double smax,
                     double *work, double start[3])
{
    const size_t nfrac =
        sizeof hb_start_fractions / sizeof hb_start_fractions[0];
    double *qx = work, *ly = work + d->n, *w = work + 2 * d->n;
    double best = HUGE_VAL, mean = 0.0;
    size_t f, i;
    for (i = 0; i < d->n; i++)
        mean += d->s[i] / (double)d->n;
    /* Fallback: s = sc0 + (mean - sc0) (rate/r_ref), beta = 1. */
    start[2] = d->fix_sc ? d->sc_fixed : smin - 0.1 * (smax - smin);
    start[1] = 1.0;
    start[0] = log(fabs(mean - start[2]) + (smax - smin));
    for (f = 0; f < (d->fix_sc ? 1 : nfrac); f++) {
        const double sc0 = d->fix_sc
                               ? d->sc_fixed
                               : smin - hb_start_fractions[f] * (smax - smin);
        double a, b, c;
        for (i = 0; i < d->n; i++) {
            const double ds = d->s[i] - sc0;
            qx[i] = log(d->rate[i]) - d->lnrref;
            ly[i] = ds > 0.0 ? log(ds) : 0.0;
            w[i] = ds > 0.0 ? (ds / d->s_err[i]) * (ds / d->s_err[i]) : 0.0;
        }
        if (!line_fit(qx, ly, w, d->n, &a, &b) || !(b > 0.0))
            continue;
        c = hb_chi2(d, a, 1.0 / b, sc0);
        if (isfinite(c) && c < best) {
            best = c;
            start[0] = a;
            start[1] = 1.0 / b;
            start[2] = sc0;
        }
    }
}

/* (A, sc, beta) from the free parameters (ln D, beta[, sc]). */
static void hb_physical(const struct hb_data *d, const double *par,
                        double phys[3])
{
    phys[0] = exp(d->lnrref - par[1] * par[0]);
    phys[1] = d->fix_sc ? d->sc_fixed : par[2];
    phys[2] = par[1];
}

/* Bootstrap over points: nboot resamples of n indices with replacement
 * from stream SD_RNG_BOOTSTRAP of `seed`, each refitted from the best fit
 * `par`. The standard error of each of (A, sc, beta) is half the central
 * 68.27 % interval of its refits, (q(0.8413) - q(0.1587)) / 2, which is
 * the standard deviation for a Gaussian spread. The plain standard
 * deviation is not used: with few points some resamples are nearly
 * degenerate (4 or 5 distinct points for 3 parameters) and give a heavy
 * tail, and on 8-point curves it came out 1 to 10 times the covariance
 * error, dominated by a few refits (docs/fit.md). */
static enum sd_status hb_bootstrap(const struct hb_data *full,
                                   const double *par, size_t nboot,
                                   uint64_t seed, struct sd_fit_hb *out,
                                   struct sd_error *err)
{
    const size_t n = full->n, p = full->fix_sc ? 2 : 3;
    gsl_rng *rng = NULL;
    size_t *idx = NULL;
    unsigned char *seen = NULL;
    double *vals = NULL, se[3];
    struct hb_data d = *full;
    gsl_multifit_nlinear_fdf fdf;
    enum sd_status st = SD_OK;
    size_t b, j, k, ok = 0, differ = 0;
    rng = sd_rng_alloc(seed, SD_RNG_BOOTSTRAP, err);
    idx = malloc(n * sizeof *idx);
    seen = malloc(n);
    vals = malloc(3 * nboot * sizeof *vals);
    if (rng == NULL || idx == NULL || seen == NULL || vals == NULL) {
        st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                          "no memory for a bootstrap of %zu resamples of "
                          "%zu points",
                          nboot, n);
        goto out;
    }
    d.idx = idx;
    fdf.f = hb_residual;
    fdf.df = hb_jacobian;
    fdf.fvv = NULL;
    fdf.n = n;
    fdf.p = p;
    fdf.params = &d;
    for (b = 0; b < nboot; b++) {
        double bpar[FIT_PMAX], bcov[FIT_PMAX * FIT_PMAX], chi2, phys[3];
        size_t distinct = 0;
        struct sd_error berr;
        memset(seen, 0, n);
        for (k = 0; k < n; k++) {
            idx[k] = (size_t)gsl_rng_uniform_int(rng, (unsigned long)n);
            SD_ASSERT(idx[k] < n);
            distinct += !seen[idx[k]];
            seen[idx[k]] = 1;
        }
        /* Fewer distinct points than p + 1 cannot constrain the fit. */
        if (distinct < p + 1)
            continue;
        if (solve(&fdf, par, bpar, bcov, &chi2, NULL, "bootstrap refit",
                  &berr) != SD_OK)
            continue;
        hb_physical(&d, bpar, phys);
        if (!(isfinite(phys[0]) && isfinite(phys[1]) && isfinite(phys[2])))
            continue;
        for (j = 0; j < 3; j++)
            vals[j * nboot + ok] = phys[j];
        ok++;
        /* n distinct indices out of n draws: every point once, so the
         * refit is the best fit itself and adds no spread. */
        differ += distinct < n;
    }
    SD_ASSERT(ok <= nboot && differ <= ok);
    out->nboot_ok = ok;
    out->nboot_differ = differ;
    out->boot = n <= p + 1                 ? SD_FIT_BOOT_NO_FREEDOM
                : differ < SD_FIT_BOOT_MIN ? SD_FIT_BOOT_TOO_FEW
                                           : SD_FIT_BOOT_OK;
    for (j = 0; j < 3; j++) {
        double *v = vals + j * nboot;
        se[j] = (double)NAN;
        if (out->boot != SD_FIT_BOOT_OK)
            continue;
        gsl_sort(v, 1, ok);
        se[j] = 0.5 * (gsl_stats_quantile_from_sorted_data(v, 1, ok, 0.8413) -
                       gsl_stats_quantile_from_sorted_data(v, 1, ok, 0.1587));
    }
    out->A_boot = se[0];
    out->sc_boot = full->fix_sc && out->boot == SD_FIT_BOOT_OK ? 0.0 : se[1];
    out->beta_boot = se[2];
out:
    gsl_rng_free(rng);
    free(idx);
    free(seen);
    free(vals);
    return st;
}

enum sd_status sd_fit_hb(const double *rate, const double *s,
                         const double *s_err, size_t n, int fix_sc,
                         double sc_fixed, size_t nboot, uint64_t seed,
                         struct sd_fit_hb *out, struct sd_error *err)
{
    const size_t p = fix_sc ? 2 : 3;
    gsl_multifit_nlinear_fdf fdf;
    struct hb_data d;
    struct sd_fit_hb res;
    double smin, smax, lnsum = 0.0, start[3], par[FIT_PMAX];
    double cov[FIT_PMAX * FIT_PMAX], phys[3], *work = NULL;
    double vA;
    enum sd_status st;
    size_t i;
    SD_ASSERT(rate != NULL && s != NULL && s_err != NULL && out != NULL);
    if (n < p + 1)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "a Herschel-Bulkley fit with %zu free parameters "
                        "needs at least %zu points, got %zu",
                        p, p + 1, n);
    SD_ASSERT(n < (size_t)INT_MAX);
    if (fix_sc && !isfinite(sc_fixed))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "the fixed threshold sc = %g is not "
                        "finite",
                        sc_fixed);
    for (i = 0; i < n; i++) {
        if (!(rate[i] > 0.0 && isfinite(rate[i])))
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "point %zu: rate = %g must be positive and "
                            "finite",
                            i, rate[i]);
        if (!isfinite(s[i]))
            SD_RETURN_ERROR(err, SD_EINVAL, "point %zu: s = %g is not finite",
                            i, s[i]);
        if (!(s_err[i] > 0.0 && isfinite(s_err[i])))
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "point %zu: s_err = %g must be positive and "
                            "finite",
                            i, s_err[i]);
        lnsum += log(rate[i]);
    }
    range(s, n, &smin, &smax);
    if (!(smax > smin))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "all %zu points have the same s = %g: no flow curve "
                        "to fit",
                        n, smin);
    d.rate = rate;
    d.s = s;
    d.s_err = s_err;
    d.idx = NULL;
    d.n = n;
    d.lnrref = lnsum / (double)n;
    d.fix_sc = fix_sc != 0;
    d.sc_fixed = fix_sc ? sc_fixed : 0.0;
    work = malloc(3 * n * sizeof *work);
    if (work == NULL)
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for a fit of %zu points", n);
    hb_start(&d, smin, smax, work, start);
    free(work);
    fdf.f = hb_residual;
    fdf.df = hb_jacobian;
    fdf.fvv = NULL;
    fdf.n = n;
    fdf.p = p;
    fdf.params = &d;
    st = solve(&fdf, start, par, cov, &res.chi2, NULL, "Herschel-Bulkley fit",
               err);
    if (st != SD_OK)
        return st;
    hb_physical(&d, par, phys);
    res.A = phys[0];
    res.sc = phys[1];
    res.beta = phys[2];
    /* ln A = ln r_ref - beta ln D: var ln A = beta^2 V_DD + (ln D)^2 V_bb
     * + 2 beta ln D V_Db (first order). */
    vA = par[1] * par[1] * cov[0] + par[0] * par[0] * cov[p + 1] +
         2.0 * par[1] * par[0] * cov[1];
    res.A_err = res.A * sqrt(fmax(vA, 0.0));
    res.beta_err = sqrt(cov[p + 1]);
    res.sc_err = fix_sc ? 0.0 : sqrt(cov[2 * p + 2]);
    res.dof = (int)(n - p);
    res.fixed_sc = d.fix_sc;
    res.chi2_p = sd_fit_chi2_p(res.chi2, res.dof);
    res.flags = sd_fit_doubts(res.chi2, res.dof) |
                (res.sc < 0.0 ? (unsigned)SD_FIT_DOUBT_SC_NEG : 0u);
    res.nboot = nboot;
    res.nboot_ok = res.nboot_differ = 0;
    res.boot = SD_FIT_BOOT_NONE;
    res.A_boot = res.sc_boot = res.beta_boot = (double)NAN;
    if (nboot > 0) {
        st = hb_bootstrap(&d, par, nboot, seed, &res, err);
        if (st != SD_OK)
            return st;
    }
    *out = res;
    return SD_OK;
}

/* Power-law data; the model is y = exp(a + b ln(x/x_ref)), p = (a, b). */
struct pow_data {
    const double *x, *y, *y_err;
    size_t n;
    double lnxref; /* ln of the geometric mean x */
};

static int pow_residual(const gsl_vector *p, void *vd, gsl_vector *r)
{
    const struct pow_data *d = vd;
    const double a = gsl_vector_get(p, 0), b = gsl_vector_get(p, 1);
    size_t i;
    for (i = 0; i < d->n; i++) {
        /* r_i = (A x_i^b - y_i) / y_err_i */
        const double m = exp(a + b * (log(d->x[i]) - d->lnxref));
        gsl_vector_set(r, i, (m - d->y[i]) / d->y_err[i]);
    }
    return GSL_SUCCESS;
}

static int pow_jacobian(const gsl_vector *p, void *vd, gsl_matrix *J)
{
    const struct pow_data *d = vd;
    const double a = gsl_vector_get(p, 0), b = gsl_vector_get(p, 1);
    size_t i;
    for (i = 0; i < d->n; i++) {
        const double u = log(d->x[i]) - d->lnxref, m = exp(a + b * u);
        gsl_matrix_set(J, i, 0, m / d->y_err[i]);
        gsl_matrix_set(J, i, 1, m * u / d->y_err[i]);
    }
    return GSL_SUCCESS;
}

enum sd_status sd_fit_pow(const double *x, const double *y, const double *y_err,
                          size_t n, struct sd_fit_pow *out,
                          struct sd_error *err)
{
    gsl_multifit_nlinear_fdf fdf;
    struct pow_data d;
    double lnsum = 0.0, xmin, xmax, start[2], par[2], cov[4], chi2, vA, L;
    double *work = NULL;
    enum sd_status st;
    size_t i;
    int line_ok;
    SD_ASSERT(x != NULL && y != NULL && y_err != NULL && out != NULL);
    if (n < 3)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "a power-law fit needs at least 3 points, got %zu", n);
    SD_ASSERT(n < (size_t)INT_MAX);
    for (i = 0; i < n; i++) {
        if (!(x[i] > 0.0 && y[i] > 0.0 && y_err[i] > 0.0 && isfinite(x[i]) &&
              isfinite(y[i]) && isfinite(y_err[i])))
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "point %zu: (x, y, y_err) = (%g, %g, %g) needs "
                            "all three positive and finite",
                            i, x[i], y[i], y_err[i]);
        lnsum += log(x[i]);
    }
    range(x, n, &xmin, &xmax);
    if (!(xmax > xmin))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "all %zu points have the same x = %g: no exponent "
                        "to fit",
                        n, xmin);
    d.x = x;
    d.y = y;
    d.y_err = y_err;
    d.n = n;
    d.lnxref = lnsum / (double)n;
    /* Start: the line ln y = a + b ln(x/x_ref), weights (y/y_err)^2. */
    work = malloc(3 * n * sizeof *work);
    if (work == NULL)
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for a fit of %zu points", n);
    for (i = 0; i < n; i++) {
        work[i] = log(x[i]) - d.lnxref;
        work[n + i] = log(y[i]);
        work[2 * n + i] = (y[i] / y_err[i]) * (y[i] / y_err[i]);
    }
    line_ok = line_fit(work, work + n, work + 2 * n, n, &start[0], &start[1]);
    /* Cannot fail: n >= 2 positive weights and the x are not all equal. */
    SD_ASSERT(line_ok);
    free(work);
    fdf.f = pow_residual;
    fdf.df = pow_jacobian;
    fdf.fvv = NULL;
    fdf.n = n;
    fdf.p = 2;
    fdf.params = &d;
    st = solve(&fdf, start, par, cov, &chi2, NULL, "power-law fit", err);
    if (st != SD_OK)
        return st;
    /* A = A' x_ref^-b: var ln A = V_aa + L^2 V_bb - 2 L V_ab. */
    L = d.lnxref;
    vA = cov[0] + L * L * cov[3] - 2.0 * L * cov[1];
    out->A = exp(par[0] - par[1] * L);
    out->b = par[1];
    out->A_err = out->A * sqrt(fmax(vA, 0.0));
    out->b_err = sqrt(cov[3]);
    out->chi2 = chi2;
    out->dof = (int)(n - 2);
    return SD_OK;
}

double sd_fit_chi2_p(double chi2, int dof)
{
    if (dof < 1 || !isfinite(chi2) || chi2 < 0.0)
        return (double)NAN;
    return gsl_cdf_chisq_Q(chi2, (double)dof);
}

double sd_fit_chi2_scale(double chi2, int dof)
{
    if (dof < 1 || !(chi2 >= 0.0))
        return (double)NAN;
    return sqrt(chi2 / (double)dof);
}

unsigned sd_fit_doubts(double chi2, int dof)
{
    unsigned f = 0;
    const double q = sd_fit_chi2_p(chi2, dof);
    /* A NaN p-value (no dof) is covered by the dof doubt. */
    if (q < SD_FIT_CHI2_P_MIN)
        f |= SD_FIT_DOUBT_CHI2;
    if (dof < SD_FIT_DOF_MIN)
        f |= SD_FIT_DOUBT_DOF;
    return f;
}

void sd_fit_print_errors(FILE *fp, double err, double chi2, int dof)
{
    fprintf(fp, " +- %.2g (cov) +- %.2g (cov*sqrt(chi2/dof))", err,
            err * sd_fit_chi2_scale(chi2, dof));
}

void sd_fit_print_doubts(FILE *fp, const char *prefix, const char *what,
                         unsigned flags, double chi2, int dof)
{
    if (flags & SD_FIT_DOUBT_CHI2)
        fprintf(fp,
                "%swarning %s: chi2/dof = %.3g/%d = %.3g, p = %.2g < %g: "
                "the points scatter more than their errors allow or the "
                "law does not hold; the cov errors are too small\n",
                prefix, what, chi2, dof, chi2 / (double)dof,
                sd_fit_chi2_p(chi2, dof), SD_FIT_CHI2_P_MIN);
    if (flags & SD_FIT_DOUBT_DOF)
        fprintf(fp,
                "%swarning %s: %d degree%s of freedom (fewer than %d): "
                "chi2 cannot test the law and the errors are rough\n",
                prefix, what, dof, dof == 1 ? "" : "s", SD_FIT_DOF_MIN);
}

void sd_fit_hb_boot_note(const struct sd_fit_hb *h, char *buf, size_t len)
{
    const size_t p = h->fixed_sc ? 2 : 3;
    const size_t n = (size_t)h->dof + p;
    switch (h->boot) {
    case SD_FIT_BOOT_OK:
        snprintf(buf, len, "%zu differ from the data", h->nboot_differ);
        break;
    case SD_FIT_BOOT_NO_FREEDOM:
        snprintf(buf, len,
                 "n/a: %zu points, %zu free parameters: a resample cannot "
                 "differ from the data",
                 n, p);
        break;
    case SD_FIT_BOOT_TOO_FEW:
        snprintf(buf, len,
                 "n/a: %zu of them differ from the data, at least %d needed",
                 h->nboot_differ, SD_FIT_BOOT_MIN);
        break;
    default:
        snprintf(buf, len, "n/a: not asked for");
        break;
    }
}

void sd_fit_hb_doubt_note(const struct sd_fit_hb *h, const char *stress,
                          char *buf, size_t len)
{
    size_t used = 0;
    const char *sep = "";
    buf[0] = '\0';
    if (h->flags & SD_FIT_DOUBT_SC_NEG) {
        used +=
            (size_t)snprintf(buf + used, len - used, "%s%s_c < 0", sep, stress);
        sep = ", ";
    }
    if ((h->flags & SD_FIT_DOUBT_CHI2) && used < len) {
        used += (size_t)snprintf(buf + used, len - used,
                                 "%schi2/dof = %.3g (p = %.2g)", sep,
                                 h->chi2 / (double)h->dof, h->chi2_p);
        sep = ", ";
    }
    if ((h->flags & SD_FIT_DOUBT_DOF) && used < len)
        snprintf(buf + used, len - used, "%s%d dof", sep, h->dof);
}
