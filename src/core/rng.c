/* The RNG and its seed derivation (physics.md §6, docs/rng.md). */
#include "softdisk/rng.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

uint64_t sd_rng_splitmix64(uint64_t z)
{
    z = (z ^ (z >> 30)) * UINT64_C(0xBF58476D1CE4E5B9);
    z = (z ^ (z >> 27)) * UINT64_C(0x94D049BB133111EB);
    return z ^ (z >> 31);
}

unsigned long sd_rng_derive(uint64_t seed, enum sd_rng_stream stream)
{
    uint64_t z = seed + ((uint64_t)stream + 1u) * UINT64_C(0x9E3779B97F4A7C15);
    return (unsigned long)(sd_rng_splitmix64(z) >> 32);
}

gsl_rng *sd_rng_alloc(uint64_t seed, enum sd_rng_stream stream,
                      struct sd_error *err)
{
    gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
    if (r == NULL) {
        sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                     "no memory for the random number generator");
        return NULL;
    }
    gsl_rng_set(r, sd_rng_derive(seed, stream));
    return r;
}

void sd_rng_positions(gsl_rng *r, struct sd_state *s)
{
    size_t i;
    for (i = 0; i < s->N; i++) {
        s->x[i] = s->box.L * gsl_rng_uniform(r);
        s->y[i] = s->box.L * gsl_rng_uniform(r);
        sd_box_wrap(&s->box, &s->x[i], &s->y[i]);
    }
}

/* Take the integer sum of q off the disks one unit at a time, in index
 * order, so sum q = 0 exactly. The sum is formed in uint64, where
 * wrap-around is defined; the true sum is small (a few units). */
static int zero_integer_sum(int64_t *q, size_t N)
{
    uint64_t u = 0;
    int64_t S;
    size_t i;
    for (i = 0; i < N; i++)
        u += (uint64_t)q[i];
    S = (u > (uint64_t)INT64_MAX) ? -(int64_t)(~u) - 1 : (int64_t)u;
    /* After Newton the residual is a few units per disk at most; more
     * would move |n_i| by more than a few ulps. */
    if (S > (int64_t)(4 * N + 64) || S < -(int64_t)(4 * N + 64))
        return 0;
    for (i = 0; S != 0; i = (i + 1) % N) {
        q[i] -= S > 0 ? 1 : -1;
        S -= S > 0 ? 1 : -1;
    }
    return 1;
}

enum sd_status sd_rng_directions(gsl_rng *r, size_t N, double *nx, double *ny,
                                 struct sd_error *err)
{
    const double scale = 0x1p52, inv = 0x1p-52;
    int64_t *qx, *qy;
    double *tx, *ty;
    size_t i;
    int it;
    if (N < 2)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "directions with sum zero need N >= 2, got %zu", N);
    for (i = 0; i < N; i++) {
        double u, v, s;
        do {
            u = 2.0 * gsl_rng_uniform(r) - 1.0;
            v = 2.0 * gsl_rng_uniform(r) - 1.0;
            s = u * u + v * v;
        } while (s >= 1.0 || s == 0.0);
        s = sqrt(s);
        nx[i] = u / s;
        ny[i] = v / s;
    }
    if (N == 2) {
        /* Two disks: the only zero sum is n_1 = -n_0 (and Newton's matrix
         * is singular there). Rounded below like any other N. */
        nx[1] = -nx[0];
        ny[1] = -ny[0];
        it = 200;
    } else {
        it = 0;
    }
    tx = malloc(N * sizeof *tx);
    ty = malloc(N * sizeof *ty);
    if (tx == NULL || ty == NULL) {
        free(tx);
        free(ty);
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for %zu directions", N);
    }
    /* Damped Newton on the sum S: shifting every n by a and renormalising
     * changes S by -(N I - M) a to first order, M = sum n n^T. The step is
     * halved until |S| decreases (far from the solution, for small N, the
     * full step can overshoot); it stops at the rounding floor. */
    for (; it < 200; it++) {
        double sx = 0.0, sy = 0.0, mxx = 0.0, mxy = 0.0, myy = 0.0;
        double a11, a12, a22, det, ax, ay, size, t;
        int halvings;
        for (i = 0; i < N; i++) {
            sx += nx[i];
            sy += ny[i];
            mxx += nx[i] * nx[i];
            mxy += nx[i] * ny[i];
            myy += ny[i] * ny[i];
        }
        size = fabs(sx) + fabs(sy);
        if (size < 0x1p-52 * (double)N)
            break;
        a11 = (double)N - mxx;
        a12 = -mxy;
        a22 = (double)N - myy;
        det = a11 * a22 - a12 * a12;
        if (!(fabs(det) > 1e-12 * (double)N * (double)N))
            break;
        ax = (a22 * sx - a12 * sy) / det;
        ay = (a11 * sy - a12 * sx) / det;
        /* t = 2^-halvings, exact: the steps 1, 1/2, ..., 2^-29. */
        for (halvings = 0, t = 1.0; halvings < 30; halvings++, t *= 0.5) {
            double ux = 0.0, uy = 0.0;
            for (i = 0; i < N; i++) {
                double a = nx[i] - t * ax, b = ny[i] - t * ay;
                double len = sqrt(a * a + b * b);
                tx[i] = a / len;
                ty[i] = b / len;
                ux += tx[i];
                uy += ty[i];
            }
            if (fabs(ux) + fabs(uy) < size)
                break;
        }
        if (halvings == 30)
            break; /* no decrease: the rounding floor */
        memcpy(nx, tx, N * sizeof *nx);
        memcpy(ny, ty, N * sizeof *ny);
    }
    free(tx);
    free(ty);
    qx = malloc(N * sizeof *qx);
    qy = malloc(N * sizeof *qy);
    if (qx == NULL || qy == NULL) {
        free(qx);
        free(qy);
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for %zu directions", N);
    }
    for (i = 0; i < N; i++) {
        qx[i] = (int64_t)llrint(nx[i] * scale);
        qy[i] = (int64_t)llrint(ny[i] * scale);
    }
    if (!zero_integer_sum(qx, N) || !zero_integer_sum(qy, N)) {
        free(qx);
        free(qy);
        SD_RETURN_ERROR(err, SD_EMAXITER,
                        "directions: the sum of %zu unit vectors did not "
                        "reach rounding level",
                        N);
    }
    for (i = 0; i < N; i++) {
        /* |q| <= 2^52 + a few: the conversion is exact. */
        nx[i] = (double)qx[i] * inv;
        ny[i] = (double)qy[i] * inv;
    }
    /* sum q = 0 in integers now (an invariant; tests check it too). */
    {
        uint64_t ux = 0, uy = 0;
        for (i = 0; i < N; i++) {
            ux += (uint64_t)qx[i];
            uy += (uint64_t)qy[i];
        }
        SD_ASSERT(ux == 0 && uy == 0);
    }
    free(qx);
    free(qy);
    return SD_OK;
}
