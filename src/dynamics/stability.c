/* lambda_max by Lanczos iteration on Hessian-vector products (physics.md §8).
 */
#include "softdisk/stability.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void sd_stability_hessian_apply(const struct sd_state *s,
                                const struct sd_pairs *pairs, const double *vx,
                                const double *vy, double *wx, double *wy)
{
    size_t k;
    memset(wx, 0, s->N * sizeof *wx);
    memset(wy, 0, s->N * sizeof *wy);
    for (k = 0; k < pairs->n; k++) {
        const size_t i = pairs->i[k], j = pairs->j[k];
        double dx = s->x[i] - s->x[j], dy = s->y[i] - s->y[j];
        const double d = s->a[i] + s->a[j];
        double r, nx, ny, x, kn, kt, ux, uy, un, hx, hy;
        sd_box_min_image(&s->box, &dx, &dy);
        if (!(dx * dx + dy * dy < d * d) || dx * dx + dy * dy == 0.0)
            continue;
        r = sqrt(dx * dx + dy * dy);
        nx = dx / r;
        ny = dy / r;
        x = 1.0 - r / d;
        if (s->potential == SD_POTENTIAL_HARMONIC) {
            kn = 1.0 / (d * d);
            kt = -(x / d) / r;
        } else {
            kn = 1.5 * sqrt(x) / (d * d);
            kt = -(x * sqrt(x) / d) / r;
        }
        ux = vx[i] - vx[j];
        uy = vy[i] - vy[j];
        un = nx * ux + ny * uy;
        hx = kn * un * nx + kt * (ux - un * nx);
        hy = kn * un * ny + kt * (uy - un * ny);
        wx[i] += hx;
        wy[i] += hy;
        wx[j] -= hx;
        wy[j] -= hy;
    }
}

static double dot(const double *ax, const double *ay, const double *bx,
                  const double *by, size_t n)
{
    double q = 0.0;
    size_t i;
    for (i = 0; i < n; i++)
        q += ax[i] * bx[i] + ay[i] * by[i];
    return q;
}

/* The number of eigenvalues below x of the symmetric tridiagonal matrix
 * with diagonal a[0..m-1] and off-diagonal b[0..m-2] (Sturm sequence of
 * the LDL^T factorisation of T - x I). */
static size_t count_below(const double *a, const double *b, size_t m, double x)
{
    size_t i, c = 0;
    double q = a[0] - x;
    for (i = 0;; i++) {
        if (q < 0.0)
            c++;
        if (i + 1 == m)
            break;
        /* A zero pivot is moved off zero by the smallest amount that
         * keeps the count right (the standard guard). */
        if (q == 0.0)
            q = 1e-300;
        q = a[i + 1] - x - b[i] * b[i] / q;
    }
    return c;
}

/* The largest eigenvalue of that matrix, by bisection between its
 * Gershgorin bounds to the last bit. */
static double tridiag_max(const double *a, const double *b, size_t m)
{
    double lo = a[0], hi = a[0];
    size_t i;
    int it;
    for (i = 0; i < m; i++) {
        const double r =
            (i > 0 ? fabs(b[i - 1]) : 0.0) + (i + 1 < m ? fabs(b[i]) : 0.0);
        lo = fmin(lo, a[i] - r);
        hi = fmax(hi, a[i] + r);
    }
    for (it = 0; it < 200; it++) {
        const double mid = 0.5 * (lo + hi);
        if (!(mid > lo && mid < hi))
            break;
        if (count_below(a, b, m, mid) == m)
            hi = mid;
        else
            lo = mid;
    }
    return hi;
}

enum sd_status sd_stability_estimate(const struct sd_state *s,
                                     const struct sd_pairs *pairs, double dt,
                                     size_t max_iter, struct sd_stability *out,
                                     struct sd_error *err)
{
    const size_t N = s->N, n = N ? N : 1, kmax = max_iter ? max_iter : 1;
    double *vx = malloc(n * sizeof *vx), *vy = malloc(n * sizeof *vy);
    double *wx = malloc(n * sizeof *wx), *wy = malloc(n * sizeof *wy);
    double *px = calloc(n, sizeof *px), *py = calloc(n, sizeof *py);
    double *alpha = malloc(kmax * sizeof *alpha);
    double *beta = malloc(kmax * sizeof *beta);
    double theta = 0.0, prev = 0.0, nv;
    size_t i, k = 0;
    enum sd_status st = SD_OK;
    uint64_t z = 0x9E3779B97F4A7C15u;
    if (vx == NULL || vy == NULL || wx == NULL || wy == NULL || px == NULL ||
        py == NULL || alpha == NULL || beta == NULL) {
        st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                          "no memory for the stability estimate");
        goto out;
    }
    /* A fixed, deterministic start vector (a 64-bit LCG, not the RNG:
     * this is a diagnostic and must not consume random numbers). */
    for (i = 0; i < N; i++) {
        z = z * 6364136223846793005u + 1442695040888963407u;
        vx[i] = (double)(z >> 11) * 0x1p-53 - 0.5;
        z = z * 6364136223846793005u + 1442695040888963407u;
        vy[i] = (double)(z >> 11) * 0x1p-53 - 0.5;
    }
    nv = sqrt(dot(vx, vy, vx, vy, N));
    for (i = 0; i < N && nv > 0.0; i++) {
        vx[i] /= nv;
        vy[i] /= nv;
    }
    /* Lanczos: T_k = V^T H V on the Krylov space of the start vector.
     * Its largest eigenvalue (Ritz value) rises to lambda_max and never
     * exceeds it, whatever the negative eigenvalues of H (power iteration
     * would find the eigenvalue of largest magnitude, which can be
     * negative away from a minimum). No reorthogonalisation: its loss
     * only repeats converged Ritz values. */
    for (k = 0; k < kmax && nv > 0.0; k++) {
        sd_stability_hessian_apply(s, pairs, vx, vy, wx, wy);
        if (k > 0)
            for (i = 0; i < N; i++) {
                wx[i] -= beta[k - 1] * px[i];
                wy[i] -= beta[k - 1] * py[i];
            }
        alpha[k] = dot(vx, vy, wx, wy, N);
        for (i = 0; i < N; i++) {
            wx[i] -= alpha[k] * vx[i];
            wy[i] -= alpha[k] * vy[i];
        }
        beta[k] = sqrt(dot(wx, wy, wx, wy, N));
        theta = tridiag_max(alpha, beta, k + 1);
        /* An invariant subspace (beta = 0) gives the exact eigenvalue. */
        if (beta[k] <= 1e-14 * fabs(theta) ||
            (k >= 10 && fabs(theta - prev) <= 1e-10 * fabs(theta))) {
            k++;
            break;
        }
        prev = theta;
        for (i = 0; i < N; i++) {
            px[i] = vx[i];
            py[i] = vy[i];
            vx[i] = wx[i] / beta[k];
            vy[i] = wy[i] / beta[k];
        }
    }
    out->lambda_max = theta;
    out->iterations = k;
    out->margin = 0.5 * dt * theta;
out:
    free(vx);
    free(vy);
    free(wx);
    free(wy);
    free(px);
    free(py);
    free(alpha);
    free(beta);
    return st;
}
