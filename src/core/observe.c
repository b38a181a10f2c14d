/* Measured quantities (physics.md §5). */
#include "softdisk/observe.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

double sd_observe_pressure(const struct sd_forces *f)
{
    return 0.5 * (f->pxx + f->pyy);
}

double sd_observe_shear_stress(const struct sd_forces *f)
{
    return -f->pxy;
}

/* The same contact test as the force loop: r^2 < d_ij^2. */
static int in_contact(const struct sd_state *s, size_t i, size_t j)
{
    double dx = s->x[i] - s->x[j];
    double dy = s->y[i] - s->y[j];
    double d = s->a[i] + s->a[j];
    sd_box_min_image(&s->box, &dx, &dy);
    return dx * dx + dy * dy < d * d;
}

enum sd_status sd_observe_contacts(const struct sd_state *s,
                                   const struct sd_pairs *pairs,
                                   unsigned char *rattler,
                                   struct sd_contacts *out,
                                   struct sd_error *err)
{
    const size_t N = s->N, n = N ? N : 1;
    size_t *deg = calloc(n, sizeof *deg);
    size_t *start = calloc(n + 1, sizeof *start);
    size_t *adj = NULL, *fill = NULL, *queue = NULL;
    unsigned char *gone = calloc(n, 1);
    size_t k, i, c = 0, head = 0, tail = 0, removed = 0, left_contacts;
    enum sd_status st = SD_OK;
    if (deg == NULL || start == NULL || gone == NULL)
        goto nomem;
    /* Contact graph in compressed rows. */
    for (k = 0; k < pairs->n; k++)
        if (in_contact(s, pairs->i[k], pairs->j[k])) {
            deg[pairs->i[k]]++;
            deg[pairs->j[k]]++;
            c++;
        }
    for (i = 0; i < N; i++)
        start[i + 1] = start[i] + deg[i];
    /* The second pass below writes every entry of adj; zeroed anyway, as
     * clang's analyzer cannot tell that in_contact answers it as the first
     * pass did. */
    adj = calloc(c > 0 ? 2 * c : 1, sizeof *adj);
    fill = malloc(n * sizeof *fill);
    queue = malloc(n * sizeof *queue);
    if (adj == NULL || fill == NULL || queue == NULL)
        goto nomem;
    for (i = 0; i < N; i++)
        fill[i] = start[i];
    for (k = 0; k < pairs->n; k++) {
        size_t a = pairs->i[k], b = pairs->j[k];
        if (in_contact(s, a, b)) {
            adj[fill[a]++] = b;
            adj[fill[b]++] = a;
        }
    }
    /* Remove disks with fewer than 3 contacts until none is left. */
    left_contacts = c;
    for (i = 0; i < N; i++)
        if (deg[i] < 3) {
            gone[i] = 1;
            queue[tail++] = i;
        }
    while (head < tail) {
        size_t a = queue[head++];
        removed++;
        for (k = start[a]; k < start[a + 1]; k++) {
            size_t b = adj[k];
            if (gone[b] == 2)
                continue;
            /* Each contact is dropped once, when its first end goes. */
            left_contacts--;
            deg[b]--;
            if (!gone[b] && deg[b] < 3) {
                gone[b] = 1;
                queue[tail++] = b;
            }
        }
        gone[a] = 2;
    }
    out->contacts = c;
    out->z = N ? 2.0 * (double)c / (double)N : 0.0;
    out->rattlers = removed;
    out->z_no_rattlers =
        (N > removed) ? 2.0 * (double)left_contacts / (double)(N - removed)
                      : 0.0;
    if (rattler != NULL)
        for (i = 0; i < N; i++)
            rattler[i] = gone[i] ? 1 : 0;
    goto out;
nomem:
    st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                      "no memory for the contact graph of %zu disks", N);
out:
    free(deg);
    free(start);
    free(adj);
    free(fill);
    free(queue);
    free(gone);
    return st;
}

void sd_observe_row_add(struct sd_observe_row *r, const char *name, double v)
{
    SD_ASSERT(r->n < SD_OBSERVE_MAX_COLUMNS);
    if (r->n >= SD_OBSERVE_MAX_COLUMNS)
        return;
    r->name[r->n] = name;
    r->v[r->n] = v;
    r->n++;
}

double sd_observe_vpar(const struct sd_state *s, const struct sd_drive *d,
                       const double *kx, const double *ky, const uint32_t *slot)
{
    double vpar = 0.0;
    size_t k;
    SD_ASSERT(d->scene->directions && d->nx != NULL && d->ny != NULL);
    for (k = 0; k < s->N; k++) {
        const size_t i = slot != NULL ? slot[k] : k;
        vpar += kx[i] * d->nx[i] + ky[i] * d->ny[i];
    }
    return vpar / (double)s->N;
}

void sd_observe_nonaffine(const struct sd_drive *d, const struct sd_forces *f,
                          const double *kx, const double *ky, double vpar,
                          size_t i, double *dvx, double *dvy)
{
    if (d->scene->directions) {
        *dvx = kx[i] - vpar * d->nx[i];
        *dvy = ky[i] - vpar * d->ny[i];
    } else {
        *dvx = f->fx[i];
        *dvy = f->fy[i];
    }
}

void sd_observe_step(const struct sd_state *s, const struct sd_forces *f,
                     const struct sd_drive *d, const double *kx,
                     const double *ky, double fself, const uint32_t *slot,
                     int show_rate, struct sd_observed *o)
{
    const size_t N = s->N;
    const double dN = (double)N, inv_area = 1.0 / (s->box.L * s->box.L);
    double vxx = 0.0, vyy = 0.0, vxy = 0.0, speed = 0.0, dv2 = 0.0;
    double mvx = 0.0, my = 0.0, fn = 0.0;
    size_t k;
    memset(o, 0, sizeof *o);
    o->s = s;
    o->f = f;
    o->d = d;
    o->fself = fself;
    o->show_rate = show_rate;
    if (d->scene->directions) {
        o->vpar = sd_observe_vpar(s, d, kx, ky, slot);
        for (k = 0; k < N; k++) {
            const size_t i = slot != NULL ? slot[k] : k;
            fn += f->fx[i] * d->nx[i] + f->fy[i] * d->ny[i];
        }
    }
    for (k = 0; k < N; k++) {
        const size_t i = slot != NULL ? slot[k] : k;
        const double vx = kx[i], vy = ky[i];
        double dvx, dvy;
        sd_observe_nonaffine(d, f, kx, ky, o->vpar, i, &dvx, &dvy);
        vxx += dvx * dvx;
        vyy += dvy * dvy;
        vxy += dvx * dvy;
        dv2 += dvx * dvx + dvy * dvy;
        speed += sqrt(vx * vx + vy * vy);
        mvx += vx;
        my += s->y[i];
    }
    o->fn = fn;
    o->pxx_v = vxx * inv_area;
    o->pyy_v = vyy * inv_area;
    o->pxy_v = vxy * inv_area;
    o->mean_speed = speed / dN;
    o->rms_dv = sqrt(dv2 / dN);
    o->mean_vx = mvx / dN;
    o->mean_y = my / dN;
}

double sd_observe_total_pressure(const struct sd_observed *o)
{
    return 0.5 * ((o->f->pxx + o->pxx_v) + (o->f->pyy + o->pyy_v));
}

void sd_observe_series(const struct sd_observed *o, struct sd_observe_row *r)
{
    const struct sd_state *s = o->s;
    const struct sd_forces *f = o->f;
    const double dN = (double)s->N;
    r->n = 0;
    r->mean_speed = o->mean_speed;
    sd_observe_row_add(r, "step", (double)s->step);
    sd_observe_row_add(r, "t[t0]", (double)s->step * s->dt);
    o->d->scene->head_columns(o, r);
    sd_observe_row_add(r, "sigma[eps/r0^2]", -(f->pxy + o->pxy_v));
    sd_observe_row_add(r, "pressure[eps/r0^2]", sd_observe_total_pressure(o));
    sd_observe_row_add(r, "pxx_c[eps/r0^2]", f->pxx);
    sd_observe_row_add(r, "pyy_c[eps/r0^2]", f->pyy);
    sd_observe_row_add(r, "pxy_c[eps/r0^2]", f->pxy);
    sd_observe_row_add(r, "pxx_v[eps/r0^2]", o->pxx_v);
    sd_observe_row_add(r, "pyy_v[eps/r0^2]", o->pyy_v);
    sd_observe_row_add(r, "pxy_v[eps/r0^2]", o->pxy_v);
    sd_observe_row_add(r, "energy_per_disk[eps]", f->energy / dN);
    sd_observe_row_add(r, "z", 2.0 * (double)f->contacts / dN);
    sd_observe_row_add(r, "mean_speed[r0/t0]", o->mean_speed);
    sd_observe_row_add(r, "rms_nonaffine_speed[r0/t0]", o->rms_dv);
    o->d->scene->tail_columns(o, r);
}

void sd_observe_srf_head(const struct sd_observed *o, struct sd_observe_row *r)
{
    /* gdot_R = 2 sqrt(N) v_par / L; sigma_R = -(1/(2 L sqrt(N)))
     * sum F_i.n_i (physics.md §5). */
    const double sq = sqrt((double)o->s->N), L = o->s->box.L;
    sd_observe_row_add(r, "f[eps/r0]", o->fself);
    sd_observe_row_add(r, "vpar[r0/t0]", o->vpar);
    sd_observe_row_add(r, "gdot_R[1/t0]", 2.0 * sq * o->vpar / L);
    sd_observe_row_add(r, "sigma_R[eps/r0^2]", -o->fn / (2.0 * L * sq));
}

void sd_observe_srf_tail(const struct sd_observed *o, struct sd_observe_row *r)
{
    const double p0 = o->s->p0;
    if (!(isfinite(p0) && p0 > 0.0))
        return;
    sd_observe_row_add(r, "p_over_p0", sd_observe_total_pressure(o) / p0);
    sd_observe_row_add(r, "f_over_p0", o->fself / p0);
}
