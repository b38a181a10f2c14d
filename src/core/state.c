/* The system and its state (physics.md §1). */
#include "softdisk/state.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct sd_state *sd_state_alloc(size_t N)
{
    struct sd_state *s = calloc(1, sizeof *s);
    if (s == NULL)
        return NULL;
    s->N = N;
    s->a = calloc(N ? N : 1, sizeof *s->a);
    s->x = calloc(N ? N : 1, sizeof *s->x);
    s->y = calloc(N ? N : 1, sizeof *s->y);
    if (s->a == NULL || s->x == NULL || s->y == NULL) {
        sd_state_free(s);
        return NULL;
    }
    s->p0 = (double)NAN;
    s->box.L = 1.0;
    return s;
}

void sd_state_free(struct sd_state *s)
{
    if (s == NULL)
        return;
    free(s->a);
    free(s->x);
    free(s->y);
    free(s->nx);
    free(s->ny);
    free(s->id);
    free(s);
}

/* v[q] = v_old[order[q]] through the scratch buffer t. */
static void permute_doubles(double *v, const uint32_t *order, double *t,
                            size_t N)
{
    size_t q;
    for (q = 0; q < N; q++)
        t[q] = v[order[q]];
    memcpy(v, t, N * sizeof *v);
}

enum sd_status sd_state_permute(struct sd_state *s, const uint32_t *order,
                                struct sd_error *err)
{
    const size_t N = s->N;
    double *t = malloc((N ? N : 1) * sizeof *t);
    uint32_t *id = malloc((N ? N : 1) * sizeof *id);
    size_t q;
    if (t == NULL || id == NULL) {
        free(t);
        free(id);
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory to reorder %zu disks", N);
    }
    for (q = 0; q < N; q++) {
        SD_ASSERT(order[q] < N);
        id[q] = (uint32_t)sd_state_label(s, order[q]);
    }
    permute_doubles(s->a, order, t, N);
    permute_doubles(s->x, order, t, N);
    permute_doubles(s->y, order, t, N);
    if (s->nx != NULL) {
        permute_doubles(s->nx, order, t, N);
        permute_doubles(s->ny, order, t, N);
    }
    free(t);
    free(s->id);
    s->id = id;
    return SD_OK;
}

const struct sd_state *sd_state_in_label_order(const struct sd_state *s,
                                               struct sd_state **copy,
                                               struct sd_error *err)
{
    struct sd_state *c;
    size_t p;
    *copy = NULL;
    if (s->id == NULL)
        return s;
    c = sd_state_alloc(s->N);
    if (c == NULL || sd_state_copy(c, s, err) != SD_OK) {
        sd_state_free(c);
        sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                     "no memory for a copy of %zu disks", s->N);
        return NULL;
    }
    free(c->id);
    c->id = NULL;
    for (p = 0; p < s->N; p++) {
        const size_t k = s->id[p];
        SD_ASSERT(k < s->N);
        c->a[k] = s->a[p];
        c->x[k] = s->x[p];
        c->y[k] = s->y[p];
        if (s->nx != NULL) {
            c->nx[k] = s->nx[p];
            c->ny[k] = s->ny[p];
        }
    }
    *copy = c;
    return c;
}

enum sd_status sd_state_init_mixture(struct sd_state *s, double phi,
                                     enum sd_potential potential,
                                     int lees_edwards, struct sd_error *err)
{
    enum sd_status st;
    size_t i;
    if (s->N == 0 || s->N % 2 != 0)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "N = %zu must be even and positive (N/2 small and "
                        "N/2 large disks)",
                        s->N);
    if (!(phi > 0.0 && phi < 1.0))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "packing fraction phi = %.17g must lie in (0, 1)", phi);
    st =
        sd_box_init(&s->box, sd_box_side_mixture(s->N, phi), lees_edwards, err);
    if (st != SD_OK)
        return st;
    for (i = 0; i < s->N; i++) {
        s->a[i] = (i < s->N / 2) ? SD_RADIUS_SMALL : SD_RADIUS_LARGE;
        s->x[i] = 0.0;
        s->y[i] = 0.0;
    }
    s->potential = potential;
    s->step = 0;
    s->dt = 0.0;
    s->p0 = (double)NAN;
    return SD_OK;
}

void sd_state_radius_range(const struct sd_state *s, double *amin, double *amax)
{
    size_t i;
    double lo = (double)INFINITY, hi = 0.0;
    for (i = 0; i < s->N; i++) {
        if (s->a[i] < lo)
            lo = s->a[i];
        if (s->a[i] > hi)
            hi = s->a[i];
    }
    *amin = lo;
    *amax = hi;
}

double sd_state_phi(const struct sd_state *s)
{
    const double pi = 3.141592653589793238462643383279502884;
    double area = 0.0;
    size_t i;
    for (i = 0; i < s->N; i++)
        area += pi * s->a[i] * s->a[i];
    return area / (s->box.L * s->box.L);
}

enum sd_status sd_state_validate(const struct sd_state *s, struct sd_error *err)
{
    size_t i;
    const double L = s->box.L;
    for (i = 0; i < s->N; i++) {
        if (!(isfinite(s->a[i]) && s->a[i] > 0.0))
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "disk %zu: radius %.17g must be finite and "
                            "positive",
                            sd_state_label(s, i), s->a[i]);
        if (!(isfinite(s->x[i]) && isfinite(s->y[i])))
            SD_RETURN_ERROR(err, SD_ENONFINITE,
                            "disk %zu: position (%.17g, %.17g) is not finite",
                            sd_state_label(s, i), s->x[i], s->y[i]);
        if (!(s->x[i] >= 0.0 && s->x[i] < L && s->y[i] >= 0.0 && s->y[i] < L))
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "disk %zu: position (%.17g, %.17g) outside the "
                            "box [0, %.17g)",
                            sd_state_label(s, i), s->x[i], s->y[i], L);
    }
    return SD_OK;
}

enum sd_status sd_state_copy(struct sd_state *dst, const struct sd_state *src,
                             struct sd_error *err)
{
    if (dst->N != src->N)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "cannot copy a state of %zu disks "
                        "into one of %zu",
                        src->N, dst->N);
    memcpy(dst->a, src->a, src->N * sizeof *src->a);
    memcpy(dst->x, src->x, src->N * sizeof *src->x);
    memcpy(dst->y, src->y, src->N * sizeof *src->y);
    free(dst->nx);
    free(dst->ny);
    dst->nx = NULL;
    dst->ny = NULL;
    if (src->nx != NULL) {
        dst->nx = malloc(src->N * sizeof *dst->nx);
        dst->ny = malloc(src->N * sizeof *dst->ny);
        if (dst->nx == NULL || dst->ny == NULL)
            SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for %zu directions",
                            src->N);
        memcpy(dst->nx, src->nx, src->N * sizeof *src->nx);
        memcpy(dst->ny, src->ny, src->N * sizeof *src->ny);
    }
    free(dst->id);
    dst->id = NULL;
    if (src->id != NULL) {
        dst->id = malloc(src->N * sizeof *dst->id);
        if (dst->id == NULL)
            SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for %zu labels", src->N);
        memcpy(dst->id, src->id, src->N * sizeof *src->id);
    }
    dst->box = src->box;
    dst->potential = src->potential;
    dst->step = src->step;
    dst->dt = src->dt;
    dst->p0 = src->p0;
    return SD_OK;
}
