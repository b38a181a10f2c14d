/* lambda_max by power iteration on Hessian-vector products (SPEC §8). */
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

static double norm2(const double *x, const double *y, size_t n)
{
    double q = 0.0;
    size_t i;
    for (i = 0; i < n; i++)
        q += x[i] * x[i] + y[i] * y[i];
    return sqrt(q);
}

enum sd_status sd_stability_estimate(const struct sd_state *s,
                                     const struct sd_pairs *pairs, double dt,
                                     size_t max_iter, struct sd_stability *out,
                                     struct sd_error *err)
{
    const size_t N = s->N, n = N ? N : 1;
    double *vx = malloc(n * sizeof *vx), *vy = malloc(n * sizeof *vy);
    double *wx = malloc(n * sizeof *wx), *wy = malloc(n * sizeof *wy);
    double lambda = 0.0, prev = 0.0, nv;
    size_t i, it = 0;
    enum sd_status st = SD_OK;
    uint64_t z = 0x9E3779B97F4A7C15u;
    if (vx == NULL || vy == NULL || wx == NULL || wy == NULL) {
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
    nv = norm2(vx, vy, N);
    for (it = 1; it <= max_iter && nv > 0.0; it++) {
        for (i = 0; i < N; i++) {
            vx[i] /= nv;
            vy[i] /= nv;
        }
        sd_stability_hessian_apply(s, pairs, vx, vy, wx, wy);
        /* Rayleigh quotient of the unit vector v. */
        lambda = 0.0;
        for (i = 0; i < N; i++)
            lambda += vx[i] * wx[i] + vy[i] * wy[i];
        nv = norm2(wx, wy, N);
        memcpy(vx, wx, N * sizeof *vx);
        memcpy(vy, wy, N * sizeof *vy);
        if (it > 10 && fabs(lambda - prev) <= 1e-6 * fabs(lambda))
            break;
        prev = lambda;
    }
    out->lambda_max = lambda;
    out->iterations = it > max_iter ? max_iter : it;
    out->margin = 0.5 * dt * lambda;
out:
    free(vx);
    free(vy);
    free(wx);
    free(wy);
    return st;
}
