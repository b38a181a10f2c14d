/* Euler and Heun steps (SPEC §3). */
#include "softdisk/integrate.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *sd_integrate_name(enum sd_integrator m)
{
    return m == SD_INTEGRATOR_EULER ? "euler" : "heun";
}

enum sd_status sd_integrate_parse(const char *s, enum sd_integrator *m,
                                  struct sd_error *err)
{
    if (strcmp(s, "euler") == 0) {
        *m = SD_INTEGRATOR_EULER;
        return SD_OK;
    }
    if (strcmp(s, "heun") == 0) {
        *m = SD_INTEGRATOR_HEUN;
        return SD_OK;
    }
    SD_RETURN_ERROR(err, SD_EINVAL,
                    "integrator '%s' is not one of: euler, heun", s);
}

enum sd_status sd_integrate_scene_parse(const char *s, enum sd_scene *scene,
                                        struct sd_error *err)
{
    if (strcmp(s, "ss") == 0)
        *scene = SD_SCENE_SS;
    else if (strcmp(s, "srf-csf") == 0)
        *scene = SD_SCENE_SRF_CSF;
    else if (strcmp(s, "srf-cpv") == 0)
        *scene = SD_SCENE_SRF_CPV;
    else
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "scene '%s' is not one of: ss, srf-csf, srf-cpv", s);
    return SD_OK;
}

void sd_integrate_velocities(const struct sd_drive *drive,
                             const struct sd_state *s,
                             const struct sd_forces *f, double *kx,
                             double *ky, double *f_used)
{
    const size_t N = s->N;
    size_t i;
    double fs = 0.0;
    if (drive->scene == SD_SCENE_SS) {
        for (i = 0; i < N; i++) {
            kx[i] = f->fx[i] + drive->gdot * s->y[i];
            ky[i] = f->fy[i];
        }
        *f_used = 0.0;
        return;
    }
    SD_ASSERT(drive->nx != NULL && drive->ny != NULL);
    if (drive->scene == SD_SCENE_SRF_CSF) {
        fs = drive->f;
    } else {
        /* f = (vpar - (D/N) sum F.n) / (D (1/N) sum |n|^2), D = 1. The
         * denominator is 1 to rounding; keeping it makes the identity
         * v_par = vpar hold to the rounding of these sums. */
        double fn = 0.0, nn = 0.0;
        for (i = 0; i < N; i++) {
            fn += f->fx[i] * drive->nx[i] + f->fy[i] * drive->ny[i];
            nn += drive->nx[i] * drive->nx[i] + drive->ny[i] * drive->ny[i];
        }
        fs = (drive->vpar - fn / (double)N) / (nn / (double)N);
    }
    for (i = 0; i < N; i++) {
        kx[i] = f->fx[i] + fs * drive->nx[i];
        ky[i] = f->fy[i] + fs * drive->ny[i];
    }
    *f_used = fs;
}

struct sd_integrate *sd_integrate_alloc(const struct sd_state *s,
                                        enum sd_integrator method, double dt,
                                        double skin, struct sd_error *err)
{
    struct sd_integrate *in = NULL;
    size_t n = s->N ? s->N : 1;
    if (!(dt > 0.0 && isfinite(dt))) {
        sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                     "dt = %.17g must be positive and finite", dt);
        return NULL;
    }
    in = calloc(1, sizeof *in);
    if (in == NULL)
        goto nomem;
    in->method = method;
    in->dt = dt;
    in->max_overlap = 0.5;
    in->N = s->N;
    in->cells = sd_cells_alloc(s, skin, err);
    if (in->cells == NULL)
        goto fail;
    in->f1 = sd_force_alloc(s, err);
    in->f2 = sd_force_alloc(s, err);
    if (in->f1 == NULL || in->f2 == NULL)
        goto fail;
    in->k1x = malloc(n * sizeof *in->k1x);
    in->k1y = malloc(n * sizeof *in->k1y);
    in->x0 = malloc(n * sizeof *in->x0);
    in->y0 = malloc(n * sizeof *in->y0);
    in->k2x = malloc(n * sizeof *in->k2x);
    in->k2y = malloc(n * sizeof *in->k2y);
    if (in->k1x == NULL || in->k1y == NULL || in->x0 == NULL ||
        in->y0 == NULL || in->k2x == NULL || in->k2y == NULL)
        goto nomem;
    if (sd_cells_rebuild(in->cells, s, err) != SD_OK)
        goto fail;
    return in;
nomem:
    sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                 "no memory for the integrator of %zu disks", s->N);
fail:
    sd_integrate_free(in);
    return NULL;
}

void sd_integrate_free(struct sd_integrate *in)
{
    if (in == NULL)
        return;
    sd_cells_free(in->cells);
    sd_force_free(in->f1);
    sd_force_free(in->f2);
    free(in->k1x);
    free(in->k1y);
    free(in->x0);
    free(in->y0);
    free(in->k2x);
    free(in->k2y);
    free(in);
}

/* Forces at the positions in s, with the blow-up checks. */
static enum sd_status eval(struct sd_integrate *in, const struct sd_state *s,
                           unsigned flags, struct sd_forces *f,
                           struct sd_error *err)
{
    enum sd_status st;
    size_t i;
    for (i = 0; i < s->N; i++)
        if (!(isfinite(s->x[i]) && isfinite(s->y[i])))
            SD_RETURN_ERROR(err, SD_ENONFINITE,
                            "step %llu: disk %zu has a non-finite position: "
                            "the integration blew up; use a smaller dt "
                            "(now %.3g)",
                            (unsigned long long)s->step, i, in->dt);
    if (sd_cells_stale(in->cells, s)) {
        st = sd_cells_rebuild(in->cells, s, err);
        if (st != SD_OK)
            return st;
    }
    st = sd_force_compute(s, &in->cells->pairs, flags, f, err);
    if (st != SD_OK) {
        sd_error_prefix(err, "step %llu", (unsigned long long)s->step);
        return st;
    }
    in->evaluations++;
    if (f->xmax > in->max_overlap)
        SD_RETURN_ERROR(err, SD_EBOUND,
                        "step %llu: disks %zu and %zu overlap by x = %.3g of "
                        "their contact distance, beyond max_overlap = %.3g: "
                        "either the integration is unstable (use a smaller "
                        "dt, now %.3g) or the driving compresses the disks "
                        "this much (raise max_overlap)",
                        (unsigned long long)s->step, f->xmax_i, f->xmax_j,
                        f->xmax, in->max_overlap, in->dt);
    return SD_OK;
}

enum sd_status sd_integrate_forces(struct sd_integrate *in,
                                   const struct sd_state *s,
                                   const struct sd_drive *drive,
                                   unsigned flags, struct sd_error *err)
{
    enum sd_status st;
    SD_ASSERT(in->N == s->N);
    st = eval(in, s, flags, in->f1, err);
    if (st != SD_OK)
        return st;
    /* k1 = v(r^n, t^n) = D F_i + c_i with D = 1 (SPEC §3). */
    sd_integrate_velocities(drive, s, in->f1, in->k1x, in->k1y, &in->fself1);
    in->have_k1 = 1;
    return SD_OK;
}

enum sd_status sd_integrate_advance(struct sd_integrate *in,
                                    struct sd_state *s,
                                    const struct sd_drive *drive,
                                    struct sd_error *err)
{
    const double dt = in->dt;
    const size_t N = s->N;
    size_t i;
    const struct sd_box box_n = s->box;
    SD_ASSERT(in->have_k1);
    in->have_k1 = 0;
    /* The offset at t^{n+1}, used by stage 2 and by the final wrap. */
    if (drive->scene == SD_SCENE_SS && s->box.lees_edwards)
        sd_box_shear(&s->box, drive->gdot * dt);
    if (in->method == SD_INTEGRATOR_EULER) {
        for (i = 0; i < N; i++) {
            s->x[i] += dt * in->k1x[i];
            s->y[i] += dt * in->k1y[i];
        }
    } else {
        enum sd_status st;
        memcpy(in->x0, s->x, N * sizeof *s->x);
        memcpy(in->y0, s->y, N * sizeof *s->y);
        /* r* = r^n + dt k1, not wrapped. */
        for (i = 0; i < N; i++) {
            s->x[i] = in->x0[i] + dt * in->k1x[i];
            s->y[i] = in->y0[i] + dt * in->k1y[i];
        }
        st = eval(in, s, 0u, in->f2, err);
        if (st != SD_OK) {
            /* The run stops here; the state goes back to step n exactly
             * (positions and box), so nothing of the failed stage is ever
             * written. */
            memcpy(s->x, in->x0, N * sizeof *s->x);
            memcpy(s->y, in->y0, N * sizeof *s->y);
            s->box = box_n;
            return st;
        }
        /* r^{n+1} = r^n + dt (k1 + k2)/2, k2 = v(r*, t^{n+1}). */
        sd_integrate_velocities(drive, s, in->f2, in->k2x, in->k2y,
                                &in->fself2);
        for (i = 0; i < N; i++) {
            s->x[i] = in->x0[i] + 0.5 * dt * (in->k1x[i] + in->k2x[i]);
            s->y[i] = in->y0[i] + 0.5 * dt * (in->k1y[i] + in->k2y[i]);
        }
    }
    for (i = 0; i < N; i++)
        sd_box_wrap(&s->box, &s->x[i], &s->y[i]);
    s->step++;
    return SD_OK;
}
