/* The run of a quasi-static scene: steps, series, avalanches
 * (docs/quasistatic.md). */
#include "softdisk/quasistatic_run.h"

#include "softdisk/avalanche.h"
#include "softdisk/box.h"
#include "softdisk/io.h"
#include "softdisk/quasistatic.h"
#include "softdisk/scene.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* One row of series.csv: the state after nominal step k. */
struct qs_row {
    double length; /* strain (aqs) or travel (aqrd) */
    struct sd_quasistatic_point pt;
};

/* One step made, nominal or a part of one after refinement: the fine
 * record the avalanches are found in. */
struct qs_sub {
    uint64_t step;   /* the nominal step it belongs to (0: the start) */
    double length;   /* strain or travel after it */
    double h;        /* its size, dgamma or deps (0 for the start) */
    double response; /* sigma or f after it */
    double energy;   /* U after it, eps */
    size_t moved;    /* disks moved more than `move` in it */
};

/* The state of a quasi-static run. */
struct qs_run {
    const struct sd_params *p;
    const char *dir;
    int aqrd;
    struct sd_state *s;
    struct sd_quasistatic *q;
    struct sd_state **save;          /* one copy per refinement level */
    struct sd_quasistatic_point cur; /* the minimum the run is in */
    double travel;                   /* aqrd: travel so far, r0 */
    uint64_t step;                   /* the nominal step being made */
    uint64_t iterations;             /* FIRE iterations of it, redone
                                        attempts included */
    size_t moved;                    /* the most disks moved in one of its
                                        sub-steps */
    double max_move;                 /* the largest move in one of them */
    struct qs_sub *sub;
    size_t nsub, capsub;
};

static void write_header(FILE *fp, int aqrd)
{
    fprintf(fp,
            "step,%s,%s,pressure[eps/r0^2],energy_per_disk[eps],z,"
            "max_force[eps/r0],moved,max_move[r0],fire_iterations%s\n",
            aqrd ? "travel[r0]" : "strain",
            aqrd ? "f[eps/r0],sigma_R[eps/r0^2]" : "sigma[eps/r0^2]",
            aqrd ? ",constraint[r0]" : "");
}

static void write_row(FILE *fp, uint64_t k, const struct qs_row *r, int aqrd)
{
    const struct sd_quasistatic_point *q = &r->pt;
    fprintf(fp, "%llu,%.17g,", (unsigned long long)k, r->length);
    if (aqrd)
        fprintf(fp, "%.17g,%.17g,", q->f, q->sigma_R);
    else
        fprintf(fp, "%.17g,", q->sigma);
    fprintf(fp, "%.17g,%.17g,%.17g,%.6g,%zu,%.6g,%llu", q->p,
            q->energy_per_disk, q->z, q->fmax, q->moved, q->max_move,
            (unsigned long long)q->iterations);
    if (aqrd)
        fprintf(fp, ",%.6g", q->constraint);
    fputc('\n', fp);
}

static double response(const struct sd_quasistatic_point *pt, int aqrd)
{
    return aqrd ? pt->f : pt->sigma;
}

static double run_length(const struct qs_run *R)
{
    return R->aqrd ? R->travel : R->s->box.gamma;
}

static enum sd_status add_sub(struct qs_run *R, double h,
                              const struct sd_quasistatic_point *pt,
                              struct sd_error *err)
{
    struct qs_sub *u;
    if (R->nsub == R->capsub) {
        const size_t cap = R->capsub ? 2 * R->capsub : 1024;
        struct qs_sub *t = realloc(R->sub, cap * sizeof *t);
        if (t == NULL)
            SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for %zu steps", cap);
        R->sub = t;
        R->capsub = cap;
    }
    u = &R->sub[R->nsub++];
    u->step = R->step;
    u->length = run_length(R);
    u->h = h;
    u->response = response(pt, R->aqrd);
    u->energy = pt->energy_per_disk * (double)R->s->N;
    u->moved = pt->moved;
    return SD_OK;
}

/* fields/sub-J.txt: every disk's non-affine displacement in (sub)step J,
 * in label order. */
static enum sd_status write_field(const struct qs_run *R, size_t J,
                                  struct sd_error *err)
{
    char path[SD_PATH_MAX];
    struct sd_io_atomic a;
    const struct sd_state *s = R->s;
    const struct qs_sub *u = &R->sub[J];
    size_t *slot, i;
    enum sd_status st;
    snprintf(path, sizeof path, "%s/fields", R->dir);
    if (mkdir(path, 0777) != 0 && errno != EEXIST)
        SD_RETURN_ERROR(err, SD_EIO, "cannot create %s: %s", path,
                        strerror(errno));
    slot = malloc(s->N * sizeof *slot);
    if (slot == NULL)
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for %zu labels", s->N);
    for (i = 0; i < s->N; i++)
        slot[sd_state_label(s, i)] = i;
    snprintf(path, sizeof path, "%s/fields/sub-%zu.txt", R->dir, J);
    st = sd_io_atomic_open(&a, path, err);
    if (st == SD_OK) {
        fprintf(a.fp,
                "# the non-affine displacement of (sub)step %zu of nominal "
                "step %llu, %s %.17g after it, step size %.17g, response "
                "drop %.17g; positions after the minimisation, r0\n"
                "# label x[r0] y[r0] dx[r0] dy[r0]\n",
                J, (unsigned long long)u->step,
                R->aqrd ? "travel [r0]" : "strain", u->length, u->h,
                R->sub[J - 1].response - u->response);
        for (i = 0; i < s->N; i++) {
            const size_t k = slot[i];
            double dx = s->x[k] - R->q->x0[k], dy = s->y[k] - R->q->y0[k];
            sd_box_min_image(&s->box, &dx, &dy);
            fprintf(a.fp, "%zu %.17g %.17g %.17g %.17g\n", i, s->x[k], s->y[k],
                    dx, dy);
        }
        st = sd_io_atomic_commit(&a, err);
    }
    free(slot);
    return st;
}

/* Advance by h from the current minimum; a step that drops by more than
 * `drop` is made again as two halves while level < refine. */
static enum sd_status advance(struct qs_run *R, double h, int level,
                              struct sd_error *err)
{
    const struct sd_params *p = R->p;
    struct sd_quasistatic_point pt;
    const double travel0 = R->travel;
    enum sd_status st;
    int dropped;
    if (level < (int)p->refine) {
        st = sd_state_copy(R->save[level], R->s, err);
        if (st != SD_OK)
            return st;
    }
    st = R->aqrd ? sd_quasistatic_aqrd_step(R->q, R->s, h, &pt, err)
                 : sd_quasistatic_aqs_step(R->q, R->s, h, &pt, err);
    R->iterations += pt.iterations;
    if (st != SD_OK)
        return st;
    R->travel = travel0 + h;
    dropped = response(&R->cur, R->aqrd) - response(&pt, R->aqrd) > p->drop;
    if (dropped && level < (int)p->refine) {
        st = sd_state_copy(R->s, R->save[level], err);
        if (st != SD_OK)
            return st;
        R->travel = travel0;
        st = advance(R, 0.5 * h, level + 1, err);
        if (st == SD_OK)
            st = advance(R, 0.5 * h, level + 1, err);
        return st;
    }
    R->cur = pt;
    if (pt.moved > R->moved)
        R->moved = pt.moved;
    R->max_move = fmax(R->max_move, pt.max_move);
    st = add_sub(R, h, &pt, err);
    if (st == SD_OK && dropped && p->fields)
        st = write_field(R, R->nsub - 1, err);
    return st;
}

/* avalanches.csv from the (sub)steps after the transient. */
static enum sd_status write_avalanches(const struct qs_run *R, uint64_t first,
                                       struct sd_error *err)
{
    const struct sd_params *p = R->p;
    const int aqrd = R->aqrd;
    char path[SD_PATH_MAX];
    struct sd_io_atomic a;
    struct sd_drop *d = NULL;
    double *y = NULL;
    size_t i0 = 0, m, k, count;
    enum sd_status st;
    /* From the minimum at the end of nominal step `first`. */
    for (k = 0; k < R->nsub; k++)
        if (R->sub[k].step <= first)
            i0 = k;
    SD_ASSERT(R->nsub > i0);
    m = R->nsub - i0;
    snprintf(path, sizeof path, "%s/avalanches.csv", R->dir);
    y = malloc((m ? m : 1) * sizeof *y);
    if (y == NULL)
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for %zu steps", m);
    for (k = 0; k < m; k++)
        y[k] = R->sub[i0 + k].response;
    count = sd_avalanche_find(y, m, p->drop, NULL, 0);
    d = malloc((count ? count : 1) * sizeof *d);
    if (d == NULL) {
        free(y);
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for %zu avalanches", count);
    }
    if (count)
        (void)sd_avalanche_find(y, m, p->drop, d, count);
    st = sd_io_atomic_open(&a, path, err);
    if (st == SD_OK) {
        const char *u = aqrd ? "eps/r0" : "eps/r0^2";
        fprintf(a.fp,
                "# avalanches: runs of (sub)steps whose %s falls by more "
                "than drop = %.6g %s each, after the transient (step > "
                "%llu); refine = %llu halvings of a dropping step; moved: "
                "the most disks moved more than move = %.6g r0 in one of its "
                "(sub)steps; resolved_to: its smallest (sub)step\n",
                aqrd ? "f" : "sigma", p->drop, u, (unsigned long long)first,
                (unsigned long long)p->refine, p->move);
        fprintf(a.fp,
                "first_step,last_step,%s_before,%s_drop[%s],energy_drop[eps],"
                "substeps,moved,resolved_to[%s]\n",
                aqrd ? "travel[r0]" : "strain", aqrd ? "f" : "sigma", u,
                aqrd ? "r0" : "-");
        for (k = 0; k < count; k++) {
            const size_t j0 = i0 + d[k].first, j1 = i0 + d[k].last + 1;
            size_t j, moved = 0;
            double hmin = R->sub[j1].h;
            for (j = j0 + 1; j <= j1; j++) {
                if (R->sub[j].moved > moved)
                    moved = R->sub[j].moved;
                hmin = fmin(hmin, R->sub[j].h);
            }
            fprintf(a.fp, "%llu,%llu,%.17g,%.17g,%.17g,%zu,%zu,%.6g\n",
                    (unsigned long long)R->sub[j0 + 1].step,
                    (unsigned long long)R->sub[j1].step, R->sub[j0].length,
                    d[k].size, R->sub[j0].energy - R->sub[j1].energy, j1 - j0,
                    moved, hmin);
        }
        st = sd_io_atomic_commit(&a, err);
    }
    free(d);
    free(y);
    return st;
}

enum sd_status sd_quasistatic_run_steps(const struct sd_params *p,
                                        struct sd_state *s, const char *dir,
                                        const struct sd_run_control *ctl,
                                        struct sd_run_result *res,
                                        struct sd_error *err)
{
    const struct sd_scene *sc = sd_scene_find(p->scene, err);
    const uint64_t nsteps = sd_params_steps(p);
    const uint64_t first = sd_params_transient_steps(p);
    struct sd_quasistatic_params qp;
    struct qs_row *rows = NULL;
    struct qs_run R;
    struct sd_io_atomic a;
    char path[SD_PATH_MAX];
    double t0 = sd_run_seconds(), last = t0;
    uint64_t k;
    size_t level;
    enum sd_status st = SD_OK;
    if (sc == NULL)
        return err->code;
    SD_ASSERT(sc->protocol != SD_PROTOCOL_DYNAMICS);
    memset(&R, 0, sizeof R);
    R.p = p;
    R.dir = dir;
    R.s = s;
    R.aqrd = sc->protocol == SD_PROTOCOL_AQRD;
    sd_quasistatic_defaults(&qp);
    qp.ftol = p->qs_ftol;
    qp.move = p->move;
    qp.fire.skin = p->skin;
    rows = malloc((size_t)(nsteps + 1) * sizeof *rows);
    R.save = calloc((size_t)p->refine + 1, sizeof(struct sd_state *));
    if (rows == NULL || R.save == NULL) {
        st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                          "no memory for %llu rows",
                          (unsigned long long)(nsteps + 1));
        goto out;
    }
    for (level = 0; level < (size_t)p->refine; level++) {
        R.save[level] = sd_state_alloc(s->N);
        if (R.save[level] == NULL) {
            st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                              "no memory for %llu copies of the state",
                              (unsigned long long)p->refine);
            goto out;
        }
    }
    R.q = sd_quasistatic_alloc(s, &qp, err);
    if (R.q == NULL) {
        st = err->code;
        goto out;
    }
    res->steps = nsteps;
    res->lambda_max = (double)NAN;
    res->margin = (double)NAN;
    /* Row 0: the initial state at its own deformation. */
    st = sd_quasistatic_relax(R.q, s, R.aqrd, &R.cur, err);
    if (st != SD_OK) {
        sd_error_prefix(err, "minimising the initial state");
        goto out;
    }
    rows[0].length = run_length(&R);
    rows[0].pt = R.cur;
    st = add_sub(&R, 0.0, &R.cur, err);
    for (k = 1; k <= nsteps && st == SD_OK; k++) {
        if (ctl->stop != NULL && *ctl->stop) {
            res->step = k - 1;
            st = sd_error_set(err, SD_CONTINUE, __FILE__, __LINE__,
                              "stopped at step %llu of %llu; a quasi-static "
                              "run has no checkpoint: run it again with "
                              "--force",
                              (unsigned long long)(k - 1),
                              (unsigned long long)nsteps);
            goto out;
        }
        R.step = k;
        /* The travel of a nominal step is k deps exactly; sub-steps add
         * their halves to it. */
        R.travel = (double)(k - 1) * p->deps;
        R.iterations = 0;
        R.moved = 0;
        R.max_move = 0.0;
        st = advance(&R, R.aqrd ? p->deps : p->dgamma, 0, err);
        if (st != SD_OK) {
            sd_error_prefix(err, "step %llu", (unsigned long long)k);
            goto out;
        }
        R.travel = (double)k * p->deps;
        rows[k].length = run_length(&R);
        rows[k].pt = R.cur;
        /* A refined step: its sub-steps' most moved disks, largest move
         * and all their iterations (physics.md §7.3). */
        rows[k].pt.iterations = R.iterations;
        rows[k].pt.moved = R.moved;
        rows[k].pt.max_move = R.max_move;
        s->step = k;
        sd_run_progress(ctl, dir, k, nsteps, 0, t0, &last);
    }
    if (st != SD_OK)
        goto out;
    res->step = nsteps;
    snprintf(path, sizeof path, "%s/series.csv", dir);
    st = sd_io_atomic_open(&a, path, err);
    if (st != SD_OK)
        goto out;
    write_header(a.fp, R.aqrd);
    for (k = 0; k <= nsteps; k++)
        write_row(a.fp, k, &rows[k], R.aqrd);
    st = sd_io_atomic_commit(&a, err);
    if (st == SD_OK)
        st = write_avalanches(&R, first, err);
    if (st == SD_OK && ctl->log != NULL && ctl->progress)
        fputc('\n', ctl->log);
out:
    if (R.save != NULL)
        for (level = 0; level < (size_t)p->refine; level++)
            sd_state_free(R.save[level]);
    free(R.save);
    free(R.sub);
    sd_quasistatic_free(R.q);
    free(rows);
    return st;
}

enum sd_status sd_quasistatic_run_summary(const struct sd_params *p,
                                          const char *dir, FILE *fp,
                                          struct sd_error *err)
{
    const struct sd_scene *sc = sd_scene_find(p->scene, err);
    static const char *const names[] = {"sigma_drop[eps/r0^2]",
                                        "f_drop[eps/r0]"};
    double *sizes = NULL;
    size_t n = 0;
    struct sd_powerlaw pl;
    struct sd_error e2;
    enum sd_status st;
    int aqrd;
    if (sc == NULL)
        return err->code;
    aqrd = sc->protocol == SD_PROTOCOL_AQRD;
    if (aqrd)
        fprintf(fp, "deps %.10g r0 (a step along the directions)\n", p->deps);
    else
        fprintf(fp, "dgamma %.10g (a strain step)\n", p->dgamma);
    fprintf(fp, "qs_ftol %.6g eps/r0 (every minimum: max |F_i%s| below it)\n",
            p->qs_ftol, aqrd ? " + f n_i" : "");
    /* avalanches.csv: one header comment line, then the column line. */
    {
        char path[SD_PATH_MAX];
        char line[512];
        FILE *in;
        size_t cap = 64;
        snprintf(path, sizeof path, "%s/avalanches.csv", dir);
        in = fopen(path, "r");
        if (in == NULL)
            SD_RETURN_ERROR(err, SD_EIO, "cannot read %s", path);
        sizes = malloc(cap * sizeof *sizes);
        while (sizes != NULL && fgets(line, sizeof line, in) != NULL) {
            double v;
            if (line[0] == '#' || strncmp(line, "first_step", 10) == 0)
                continue;
            if (sscanf(line, "%*[^,],%*[^,],%*[^,],%lf", &v) != 1)
                continue;
            if (n == cap) {
                double *t = realloc(sizes, 2 * cap * sizeof *sizes);
                if (t == NULL) {
                    free(sizes);
                    sizes = NULL;
                    break;
                }
                sizes = t;
                cap *= 2;
            }
            sizes[n++] = v;
        }
        fclose(in);
        if (sizes == NULL)
            SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for avalanche sizes");
    }
    fprintf(fp,
            "avalanches %zu (%s > drop = %.6g in a step, after the "
            "transient; avalanches.csv)\n",
            n, names[aqrd], p->drop);
    st = n >= 10 ? sd_avalanche_powerlaw(sizes, n, p->drop, &pl, &e2)
                 : SD_EINVAL;
    if (st == SD_OK)
        fprintf(fp,
                "tau %.4g +- %.2g (P(S) ~ S^-tau for S >= drop, maximum "
                "likelihood, 1 sigma; %zu avalanches, one run: no cut-off "
                "scaling)\ns_max %.6g (<S^2>/<S>) largest %.6g\n",
                pl.tau, pl.tau_err, pl.n, pl.s_max, pl.largest);
    else
        fprintf(fp, "tau n/a (%s)\n",
                n < 10 ? "fewer than 10 avalanches: no exponent to fit"
                       : e2.msg);
    free(sizes);
    return SD_OK;
}
