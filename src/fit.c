/* Power law with a threshold by weighted nonlinear least squares. */
#include "softdisk/fit.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>
#include <math.h>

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
                                      const double *sigma, size_t n,
                                      double xc0, double beta0,
                                      struct sd_fit_power *out,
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
