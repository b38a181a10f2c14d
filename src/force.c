/* Forces, energy, contact virial in fixed point (SPEC §2, §5, §6). */
#include "softdisk/force.h"

#include "softdisk/potential.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct sd_forces *sd_force_alloc(const struct sd_state *s,
                                 struct sd_error *err)
{
    struct sd_forces *f = calloc(1, sizeof *f);
    size_t N = s->N, n = N ? N : 1;
    double amin, amax;
    if (f == NULL)
        goto nomem;
    sd_state_radius_range(s, &amin, &amax);
    if (!(amin > 0.0 && isfinite(amax))) {
        sd_force_free(f);
        sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                     "radii must be finite and positive (smallest %.17g)",
                     amin);
        return NULL;
    }
    f->N = N;
    /* The largest pair force is eps/d_ij at x = 1, i.e. 1/(2 a_min). */
    f->shift = sd_accum_force_shift(1.0 / (2.0 * amin));
    f->scale = ldexp(1.0, f->shift);
    f->inv_scale = ldexp(1.0, -f->shift);
    f->qx = calloc(n, sizeof *f->qx);
    f->qy = calloc(n, sizeof *f->qy);
    f->fx = calloc(n, sizeof *f->fx);
    f->fy = calloc(n, sizeof *f->fy);
    f->nc = calloc(n, sizeof *f->nc);
    if (f->qx == NULL || f->qy == NULL || f->fx == NULL || f->fy == NULL ||
        f->nc == NULL)
        goto nomem;
    return f;
nomem:
    sd_force_free(f);
    sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                 "no memory for the forces of %zu disks", N);
    return NULL;
}

void sd_force_free(struct sd_forces *f)
{
    if (f == NULL)
        return;
    free(f->qx);
    free(f->qy);
    free(f->fx);
    free(f->fy);
    free(f->nc);
    free(f);
}

/* The pair loop, specialised per potential by inlining with a constant
 * argument. The int64 sums are kept in uint64 (wrap-around is defined) and
 * the contact bound checked afterwards guarantees that the true sums fit, so
 * the wrapped values are the true ones. */
static inline enum sd_status pair_loop(const struct sd_state *s,
                                       const struct sd_pairs *pairs,
                                       unsigned flags,
                                       enum sd_potential pot,
                                       struct sd_forces *f,
                                       struct sd_error *err)
{
    const double scale = f->scale;
    const double gscale = ldexp(1.0, SD_ACCUM_GLOBAL_SHIFT);
    uint64_t *qx = (uint64_t *)f->qx;
    uint64_t *qy = (uint64_t *)f->qy;
    struct sd_accum_wide eu, vxx, vyy, vxy, vyx;
    size_t k, contacts = 0, xi = 0, xj = 0;
    double xmax = 0.0;
    const int want_e = (flags & SD_FORCE_ENERGY) != 0;
    const int want_v = (flags & SD_FORCE_VIRIAL) != 0;
    sd_accum_wide_zero(&eu);
    sd_accum_wide_zero(&vxx);
    sd_accum_wide_zero(&vyy);
    sd_accum_wide_zero(&vxy);
    sd_accum_wide_zero(&vyx);
    for (k = 0; k < pairs->n; k++) {
        const size_t i = pairs->i[k], j = pairs->j[k];
        double dx = s->x[i] - s->x[j];
        double dy = s->y[i] - s->y[j];
        const double d = s->a[i] + s->a[j];
        double r2, r, inv_d, x, fmag, u, fxp, fyp;
        int64_t q1, q2;
        sd_box_min_image(&s->box, &dx, &dy);
        r2 = dx * dx + dy * dy;
        if (!(r2 < d * d))
            continue;
        if (r2 == 0.0)
            SD_RETURN_ERROR(err, SD_ECOINCIDENT,
                            "disks %zu and %zu coincide (r_ij = 0 at "
                            "(%.17g, %.17g)): the force has no direction",
                            i, j, s->x[i], s->y[i]);
        r = sqrt(r2);
        inv_d = 1.0 / d;
        /* x = 1 - r/d_ij, the overlap (SPEC §2). */
        x = 1.0 - r * inv_d;
        if (x > xmax) {
            xmax = x;
            xi = i;
            xj = j;
        }
        if (pot == SD_POTENTIAL_HARMONIC)
            fmag = sd_potential_harmonic(x, inv_d, &u);
        else
            fmag = sd_potential_hertzian(x, inv_d, &u);
        /* f_ij = |f| r_ij / r; the same q goes to i (+) and j (-). */
        fxp = fmag * (dx / r);
        fyp = fmag * (dy / r);
        q1 = sd_accum_round(fxp, scale);
        q2 = sd_accum_round(fyp, scale);
        qx[i] += (uint64_t)q1;
        qx[j] -= (uint64_t)q1;
        qy[i] += (uint64_t)q2;
        qy[j] -= (uint64_t)q2;
        f->nc[i]++;
        f->nc[j]++;
        contacts++;
        if (want_e)
            sd_accum_wide_add(&eu, sd_accum_round(u, gscale));
        if (want_v) {
            /* Virial terms r_ij,a f_ij,b, each below 1 in magnitude. */
            sd_accum_wide_add(&vxx, sd_accum_round(dx * fxp, gscale));
            sd_accum_wide_add(&vyy, sd_accum_round(dy * fyp, gscale));
            sd_accum_wide_add(&vxy, sd_accum_round(dx * fyp, gscale));
            sd_accum_wide_add(&vyx, sd_accum_round(dy * fxp, gscale));
        }
    }
    f->contacts = contacts;
    f->xmax = xmax;
    f->xmax_i = xi;
    f->xmax_j = xj;
    if (want_e)
        f->energy = sd_accum_wide_value(&eu, SD_ACCUM_GLOBAL_SHIFT);
    if (want_v) {
        const double inv_area = 1.0 / (s->box.L * s->box.L);
        f->pxx = sd_accum_wide_value(&vxx, SD_ACCUM_GLOBAL_SHIFT) * inv_area;
        f->pyy = sd_accum_wide_value(&vyy, SD_ACCUM_GLOBAL_SHIFT) * inv_area;
        f->pxy = sd_accum_wide_value(&vxy, SD_ACCUM_GLOBAL_SHIFT) * inv_area;
        f->pyx = sd_accum_wide_value(&vyx, SD_ACCUM_GLOBAL_SHIFT) * inv_area;
    }
    return SD_OK;
}

enum sd_status sd_force_compute(const struct sd_state *s,
                                const struct sd_pairs *pairs, unsigned flags,
                                struct sd_forces *f, struct sd_error *err)
{
    enum sd_status st;
    size_t i;
    uint64_t sx = 0, sy = 0;
    SD_ASSERT(f->N == s->N);
    memset(f->qx, 0, s->N * sizeof *f->qx);
    memset(f->qy, 0, s->N * sizeof *f->qy);
    memset(f->nc, 0, s->N * sizeof *f->nc);
    if (s->potential == SD_POTENTIAL_HARMONIC)
        st = pair_loop(s, pairs, flags, SD_POTENTIAL_HARMONIC, f, err);
    else
        st = pair_loop(s, pairs, flags, SD_POTENTIAL_HERTZIAN, f, err);
    if (st != SD_OK)
        return st;
    for (i = 0; i < s->N; i++) {
        /* Each pair term is at most 2^52 in magnitude, so with at most
         * 2^10 contacts the true int64 sum cannot have overflowed. */
        if (f->nc[i] > SD_ACCUM_MAX_CONTACTS)
            SD_RETURN_ERROR(err, SD_EBOUND,
                            "disk %zu has %u contacts, more than the %u that "
                            "keep its fixed-point force sum exact",
                            i, (unsigned)f->nc[i], SD_ACCUM_MAX_CONTACTS);
        sx += (uint64_t)f->qx[i];
        sy += (uint64_t)f->qy[i];
        /* Scaling by a power of two is exact (no subnormals here). */
        f->fx[i] = (double)f->qx[i] * f->inv_scale;
        f->fy[i] = (double)f->qy[i] * f->inv_scale;
    }
    /* Newton's third law, exactly, in the accumulator (an invariant). */
    SD_ASSERT(sx == 0 && sy == 0);
    return SD_OK;
}

double sd_force_max(const struct sd_forces *f)
{
    double m2 = 0.0;
    size_t i;
    for (i = 0; i < f->N; i++) {
        double v = f->fx[i] * f->fx[i] + f->fy[i] * f->fy[i];
        if (v > m2)
            m2 = v;
    }
    return sqrt(m2);
}
