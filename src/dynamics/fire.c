/* FIRE 2.0 minimisation (physics.md §7). */
#include "softdisk/fire.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void sd_fire_defaults(struct sd_fire_params *par)
{
    par->dt_start = 0.1;
    par->dt_max = 1.0;
    par->dt_min = 0.002;
    par->n_delay = 20;
    par->f_inc = 1.1;
    par->f_dec = 0.5;
    par->alpha_start = 0.25;
    par->f_alpha = 0.99;
    par->skin = 0.4;
}

struct sd_fire *sd_fire_alloc(const struct sd_state *s,
                              const struct sd_fire_params *par,
                              struct sd_error *err)
{
    struct sd_fire *fire = calloc(1, sizeof *fire);
    size_t n = s->N ? s->N : 1;
    if (fire == NULL) {
        sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__, "no memory for FIRE");
        return NULL;
    }
    fire->par = *par;
    fire->N = s->N;
    fire->cells = sd_cells_alloc(s, par->skin, err);
    if (fire->cells == NULL)
        goto fail;
    fire->forces = sd_force_alloc(s, err);
    if (fire->forces == NULL)
        goto fail;
    fire->cells->vector = fire->forces->kernel == SD_FORCE_KERNEL_AVX2;
    fire->vx = calloc(n, sizeof *fire->vx);
    fire->vy = calloc(n, sizeof *fire->vy);
    if (fire->vx == NULL || fire->vy == NULL) {
        sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                     "no memory for FIRE velocities of %zu disks", s->N);
        goto fail;
    }
    return fire;
fail:
    sd_fire_free(fire);
    return NULL;
}

void sd_fire_free(struct sd_fire *fire)
{
    if (fire == NULL)
        return;
    sd_cells_free(fire->cells);
    sd_force_free(fire->forces);
    free(fire->vx);
    free(fire->vy);
    free(fire);
}

void sd_fire_constrain(struct sd_fire *fire, const double *nx, const double *ny)
{
    SD_ASSERT((nx == NULL) == (ny == NULL));
    fire->cnx = nx;
    fire->cny = ny;
    fire->lambda = 0.0;
}

/* a <- a - (Σ a·n / Σ n·n) n over the N disks; returns the coefficient. */
static double project_off(size_t N, double *ax, double *ay, const double *nx,
                          const double *ny)
{
    double an = 0.0, nn = 0.0, c;
    size_t i;
    for (i = 0; i < N; i++) {
        an += ax[i] * nx[i] + ay[i] * ny[i];
        nn += nx[i] * nx[i] + ny[i] * ny[i];
    }
    SD_ASSERT(nn > 0.0);
    c = an / nn;
    for (i = 0; i < N; i++) {
        ax[i] -= c * nx[i];
        ay[i] -= c * ny[i];
    }
    return c;
}

/* The forces at s; with a constraint, projected off it. */
static enum sd_status constrained_forces(struct sd_fire *fire,
                                         const struct sd_state *s,
                                         struct sd_error *err)
{
    enum sd_status st =
        sd_force_compute(s, &fire->cells->pairs, 0u, fire->forces, err);
    if (st != SD_OK || fire->cnx == NULL)
        return st;
    fire->lambda = project_off(fire->N, fire->forces->fx, fire->forces->fy,
                               fire->cnx, fire->cny);
    return SD_OK;
}

static enum sd_status update_forces(struct sd_fire *fire,
                                    const struct sd_state *s,
                                    struct sd_error *err)
{
    enum sd_status st;
    if (sd_cells_stale(fire->cells, s)) {
        st = sd_cells_rebuild(fire->cells, s, err);
        if (st != SD_OK)
            return st;
    }
    return constrained_forces(fire, s, err);
}

enum sd_status sd_fire_set(struct sd_fire *fire, const struct sd_state *s,
                           struct sd_error *err)
{
    enum sd_status st;
    SD_ASSERT(fire->N == s->N);
    memset(fire->vx, 0, s->N * sizeof *fire->vx);
    memset(fire->vy, 0, s->N * sizeof *fire->vy);
    fire->dt = fire->par.dt_start;
    fire->alpha = fire->par.alpha_start;
    fire->n_pos = 0;
    fire->iter = 0;
    st = sd_cells_rebuild(fire->cells, s, err);
    if (st != SD_OK)
        return st;
    return constrained_forces(fire, s, err);
}

enum sd_status sd_fire_iterate(struct sd_fire *fire, struct sd_state *s,
                               struct sd_error *err)
{
    const struct sd_fire_params *par = &fire->par;
    const double *fx = fire->forces->fx, *fy = fire->forces->fy;
    double *vx = fire->vx, *vy = fire->vy;
    double P = 0.0, vv = 0.0, ff = 0.0, dt;
    size_t i;
    const size_t N = s->N;
    /* Power P = F.v decides whether to accelerate or to stop. */
    for (i = 0; i < N; i++)
        P += fx[i] * vx[i] + fy[i] * vy[i];
    if (P > 0.0) {
        fire->n_pos++;
        if (fire->n_pos > par->n_delay) {
            fire->dt = fmin(fire->dt * par->f_inc, par->dt_max);
            fire->alpha *= par->f_alpha;
        }
    } else {
        fire->n_pos = 0;
        /* The initial delay of FIRE 2.0: no shrinking in the first
         * n_delay steps. */
        if (fire->iter >= par->n_delay) {
            fire->dt = fmax(fire->dt * par->f_dec, par->dt_min);
            fire->alpha = par->alpha_start;
        }
        /* Step back half a step and stop. */
        for (i = 0; i < N; i++) {
            s->x[i] -= 0.5 * fire->dt * vx[i];
            s->y[i] -= 0.5 * fire->dt * vy[i];
            vx[i] = 0.0;
            vy[i] = 0.0;
        }
    }
    dt = fire->dt;
    /* Semi-implicit Euler with unit masses: v += dt F, then mixing. */
    for (i = 0; i < N; i++) {
        vx[i] += dt * fx[i];
        vy[i] += dt * fy[i];
        vv += vx[i] * vx[i] + vy[i] * vy[i];
        ff += fx[i] * fx[i] + fy[i] * fy[i];
    }
    if (ff > 0.0) {
        const double a = fire->alpha;
        const double c = a * sqrt(vv) / sqrt(ff);
        for (i = 0; i < N; i++) {
            vx[i] = (1.0 - a) * vx[i] + c * fx[i];
            vy[i] = (1.0 - a) * vy[i] + c * fy[i];
        }
    }
    /* The velocities stay in the constraint's subspace: their rounding
     * does not accumulate along n. */
    if (fire->cnx != NULL)
        (void)project_off(N, vx, vy, fire->cnx, fire->cny);
    for (i = 0; i < N; i++) {
        s->x[i] += dt * vx[i];
        s->y[i] += dt * vy[i];
        if (!(isfinite(s->x[i]) && isfinite(s->y[i])))
            SD_RETURN_ERROR(err, SD_ENONFINITE,
                            "FIRE iteration %llu: disk %zu position is not "
                            "finite",
                            (unsigned long long)fire->iter, i);
        sd_box_wrap(&s->box, &s->x[i], &s->y[i]);
    }
    fire->iter++;
    return update_forces(fire, s, err);
}

enum sd_status sd_fire_test(const struct sd_fire *fire, double ftol)
{
    return sd_force_max(fire->forces) < ftol ? SD_OK : SD_CONTINUE;
}

enum sd_status sd_fire_minimize(struct sd_fire *fire, struct sd_state *s,
                                double ftol, uint64_t max_iter, FILE *log,
                                struct sd_error *err)
{
    enum sd_status st = sd_fire_set(fire, s, err);
    if (st != SD_OK)
        return st;
    while (sd_fire_test(fire, ftol) == SD_CONTINUE) {
        if (fire->iter >= max_iter)
            SD_RETURN_ERROR(err, SD_EMAXITER,
                            "FIRE did not reach max |F| < %.3g in %llu "
                            "iterations (max |F| = %.3g)",
                            ftol, (unsigned long long)max_iter,
                            sd_force_max(fire->forces));
        st = sd_fire_iterate(fire, s, err);
        if (st != SD_OK)
            return st;
        if (log != NULL && fire->iter % 10000u == 0)
            fprintf(log, "FIRE iteration %llu: max |F| = %.3e\n",
                    (unsigned long long)fire->iter, sd_force_max(fire->forces));
    }
    return SD_OK;
}
