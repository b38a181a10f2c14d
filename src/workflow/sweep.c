/* softdisk fc-sweep: f_c of SRF-CSF by a quasi-static sweep in f. */
#include "softdisk/sweep.h"

#include "softdisk/integrate.h"
#include "softdisk/io.h"
#include "softdisk/packing.h"
#include "softdisk/rng.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* The factor between successive time limits. */
#define LIMIT_FACTOR 4u

static uint64_t first_limit(const struct sd_params *p)
{
    return (uint64_t)ceil(p->time / p->dt - 1e-9);
}

size_t sd_sweep_levels(const struct sd_params *p, struct sd_error *err)
{
    const double tmax = p->time_max > 0.0 ? p->time_max : 16.0 * p->time;
    const double nmax = ceil(tmax / p->dt - 1e-9);
    uint64_t n;
    size_t k = 1;
    if (p->time_max > 0.0 && p->time_max < p->time) {
        sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                     "time_max = %g is below time = %g (the first time "
                     "limit)",
                     p->time_max, p->time);
        return 0;
    }
    /* At most 2^62 steps, so every limit is an exact whole number. */
    if (!(nmax < 4611686018427387904.0)) {
        sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                     "the longest time limit %g t0 is %g steps of dt = %g, "
                     "more than 2^62",
                     tmax, nmax, p->dt);
        return 0;
    }
    n = first_limit(p);
    /* Limits in whole steps, each LIMIT_FACTOR times the one before, so
     * the k-th limit of a sweep is the first limit of a sweep with time
     * LIMIT_FACTOR^k times longer. */
    while ((double)n * LIMIT_FACTOR <= nmax) {
        n *= LIMIT_FACTOR;
        k++;
        if (k > SD_SWEEP_LEVELS) {
            sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                         "time_max = %g asks for more than %d time limits "
                         "time * %u^k from time = %g",
                         tmax, SD_SWEEP_LEVELS, LIMIT_FACTOR, p->time);
            return 0;
        }
    }
    return k;
}

/* A key that `softdisk run` uses but the sweep would silently ignore. */
struct ignored_key {
    enum sd_param_key key;
    const char *name;
    const char *why;
};

static const struct ignored_key ignored[] = {
    {SD_PARAM_f, "f", "the sweep sets f itself (f_start, df, bracket)"},
    {SD_PARAM_transient, "transient", "the sweep takes no time averages"},
    {SD_PARAM_checkpoint_every, "checkpoint_every",
     "the sweep writes no checkpoints (it keeps the last state of each f "
     "in states/)"},
    {SD_PARAM_snapshot_every, "snapshot_every",
     "the sweep writes no velocity snapshots"},
    {SD_PARAM_snapshot_spacing, "snapshot_spacing",
     "the sweep writes no velocity snapshots"},
    {SD_PARAM_rates, "rates", "it is a key of softdisk flowcurve"},
    {SD_PARAM_sigma_c, "sigma_c", "it is a key of softdisk flowcurve"},
    {SD_PARAM_f_c, "f_c", "it is a key of softdisk flowcurve"},
};

enum sd_status sd_sweep_check(const struct sd_params *p, struct sd_error *err)
{
    size_t k;
    const struct sd_scene *sc = sd_scene_find(p->scene, NULL);
    if (sc == NULL || !sc->stagnates || !(p->stop_speed > 0.0) ||
        !(p->time > 0.0))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "fc-sweep needs scene = srf-csf, stop_speed > 0 (the "
                        "stagnation test) and time > 0 (the limit per f); "
                        "got scene = %s, stop_speed = %g, time = %g",
                        p->scene, p->stop_speed, p->time);
    for (k = 0; k < sizeof ignored / sizeof ignored[0]; k++) {
        const int line = p->set_line[ignored[k].key];
        char where[64];
        if (!p->set[ignored[k].key])
            continue;
        if (line > 0)
            snprintf(where, sizeof where, "line %d of the parameter file",
                     line);
        else
            snprintf(where, sizeof where, "%s",
                     line == 0 ? "the command line" : "the built-in scene");
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "fc-sweep does not use %s (set on %s): %s; remove "
                        "it",
                        ignored[k].name, where, ignored[k].why);
    }
    /* A state that stagnated at f starts at f + df with a mean speed of
     * about df (v_i = F_i + f n_i, F_i + (f - df) n_i ~ 0), and a fresh
     * packing starts at f_first with a mean speed of f_first. */
    if (!(p->df > p->stop_speed))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "df = %g must exceed stop_speed = %g: a state that "
                        "stagnated at f starts at f + df with a mean speed "
                        "of about df, so it would stagnate at once",
                        p->df, p->stop_speed);
    if (p->f_start > 0.0 && !(p->f_start > p->stop_speed))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "f_start = %g must exceed stop_speed = %g: the "
                        "first run starts with a mean speed of about "
                        "f_start, so it would stagnate at once",
                        p->f_start, p->stop_speed);
    return SD_OK;
}

/* The state of `init`: its potential unless the scene file names another,
 * a periodic box, and p0 for f/p0. */
static enum sd_status read_init(const struct sd_params *p,
                                struct sd_state **out, struct sd_error *err)
{
    enum sd_potential pot;
    enum sd_status st = sd_potential_parse(p->potential, &pot, err);
    *out = NULL;
    if (st != SD_OK)
        return st;
    /* A header without potential= takes the scene file's (or default)
     * potential; a header with one keeps it. */
    st = sd_io_read_xyz(p->init, (int)pot, out, err);
    if (st != SD_OK)
        return sd_error_prefix(err, "init");
    if (p->set[SD_PARAM_potential] && (*out)->potential != pot)
        st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                          "init %s has potential=%s, the parameters say "
                          "potential = %s: remove one",
                          p->init, sd_potential_name((*out)->potential),
                          p->potential);
    else if ((*out)->box.offset != 0.0)
        st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                          "init %s: scene srf-csf needs a periodic box, the "
                          "state has a Lees-Edwards offset %.17g",
                          p->init, (*out)->box.offset);
    else if (!isfinite((*out)->p0) || !((*out)->p0 > 0.0))
        st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                          "init %s has no p0 > 0 in its header (the "
                          "pressure of its jammed packing, the unit of "
                          "f/p0); add p0=... to line 2",
                          p->init);
    if (st != SD_OK) {
        sd_state_free(*out);
        *out = NULL;
        return st;
    }
    (*out)->box.lees_edwards = 0;
    (*out)->box.gamma = 0.0;
    return SD_OK;
}

/* The starting state of one (N, seed): a copy of `init` or a fresh
 * packing, with directions from the file or else from the seed. */
static enum sd_status start_state(const struct sd_params *p,
                                  const struct sd_state *init, size_t N,
                                  uint64_t seed, struct sd_state **out,
                                  struct sd_error *err)
{
    enum sd_status st;
    gsl_rng *r;
    *out = NULL;
    if (init != NULL) {
        *out = sd_state_alloc(init->N);
        if (*out == NULL)
            SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for %zu disks", init->N);
        st = sd_state_copy(*out, init, err);
        if (st != SD_OK)
            return st;
    } else {
        struct sd_packing_params pp;
        struct sd_packing_report rep;
        sd_packing_defaults(&pp);
        pp.N = N;
        pp.phi = p->phi;
        pp.seed = seed;
        pp.ftol = p->ftol;
        st = sd_potential_parse(p->potential, &pp.potential, err);
        if (st == SD_OK)
            st = sd_packing_make(&pp, out, &rep, NULL, err);
        if (st != SD_OK)
            return st;
    }
    (*out)->dt = p->dt;
    (*out)->step = 0;
    if ((*out)->nx != NULL)
        return SD_OK;
    N = (*out)->N;
    (*out)->nx = malloc(N * sizeof *(*out)->nx);
    (*out)->ny = malloc(N * sizeof *(*out)->ny);
    r = sd_rng_alloc(seed, SD_RNG_DIRECTIONS, err);
    if (r == NULL || (*out)->nx == NULL || (*out)->ny == NULL) {
        gsl_rng_free(r);
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for directions");
    }
    st = sd_rng_directions(r, N, (*out)->nx, (*out)->ny, err);
    gsl_rng_free(r);
    return st;
}

/* Continue the CSF run at f in s from its step s->step (0: a new run) up
 * to step `limit`: it stagnates at the first sampled step (a multiple of
 * sample_every) whose mean speed is below stop_speed. *vmin keeps the
 * smallest sampled mean speed of the run (how close a flowing run came to
 * stagnating). The state is left
 * at that step, or at the limit, with no step half-done, so continuing it
 * later with a larger limit gives the same bits as one longer run. */
/* The trend of the mean speed over one relaxation: the sampled speeds of
 * the first and the second half of its steps, as sums and mean steps. */
struct trend {
    double sum[2], step[2];
    size_t n[2];
};

/* d ln v / d ln t between the two halves of a relaxation, or NaN when a
 * half has no sample (a run that stagnated, or a very short one). */
static double trend_exponent(const struct trend *tr)
{
    double va, vb, ta, tb;
    if (tr->n[0] == 0 || tr->n[1] == 0)
        return (double)NAN;
    va = tr->sum[0] / (double)tr->n[0];
    vb = tr->sum[1] / (double)tr->n[1];
    ta = tr->step[0] / (double)tr->n[0];
    tb = tr->step[1] / (double)tr->n[1];
    if (!(va > 0.0 && vb > 0.0 && ta > 0.0 && tb > ta))
        return (double)NAN;
    return log(vb / va) / log(tb / ta);
}

static enum sd_status relax(const struct sd_params *p, struct sd_state *s,
                            double f, uint64_t limit, int *stagnated,
                            double *speed, double *vmin, struct trend *tr,
                            const volatile sig_atomic_t *stop,
                            struct sd_error *err)
{
    struct sd_drive d;
    struct sd_integrate *in;
    enum sd_integrator method;
    enum sd_status st = sd_integrate_parse(p->integrator, &method, err);
    const uint64_t mid = s->step + (limit - s->step) / 2;
    if (st != SD_OK)
        return st;
    memset(tr, 0, sizeof *tr);
    {
        const struct sd_scene *sc = sd_scene_find(p->scene, NULL);
        SD_ASSERT(sc != NULL && sc->stagnates);
        d = sd_scene_drive(sc, p, s);
        d.f = f;
    }
    in = sd_integrate_alloc(s, method, p->dt, p->skin, err);
    if (in == NULL)
        return err ? err->code : SD_ENOMEM;
    in->max_overlap = p->max_overlap;
    *stagnated = 0;
    for (;;) {
        st = sd_integrate_forces(in, s, &d, 0u, err);
        if (st != SD_OK)
            break;
        if (s->step % p->sample_every == 0) {
            double v = 0.0;
            size_t i;
            for (i = 0; i < s->N; i++)
                v += sqrt(in->k1x[i] * in->k1x[i] + in->k1y[i] * in->k1y[i]);
            *speed = v / (double)s->N;
            if (*speed < *vmin)
                *vmin = *speed;
            {
                const int h = s->step >= mid;
                tr->sum[h] += *speed;
                tr->step[h] += (double)s->step;
                tr->n[h]++;
            }
            if (*speed < p->stop_speed) {
                *stagnated = 1;
                break;
            }
            /* A signal: the sweep stops and leaves no summary (a rerun
             * starts it again). */
            if (stop != NULL && *stop) {
                st = sd_error_set(err, SD_CONTINUE, __FILE__, __LINE__,
                                  "stopped by a signal at f = %g, step %llu", f,
                                  (unsigned long long)s->step);
                break;
            }
        }
        if (s->step >= limit)
            break;
        st = sd_integrate_advance(in, s, &d, err);
        if (st != SD_OK)
            break;
    }
    sd_integrate_free(in);
    return st;
}

/* Where one sweep writes, and what it counts. */
struct sink {
    const struct sd_params *p;
    const struct sd_run_control *ctl;
    FILE *csv;                        /* sweep.csv being written */
    char states[SD_PATH_MAX];         /* the states folder */
    size_t runs;                      /* rows written */
    char last_name[SD_PATH_JOIN_MAX]; /* the previous df-stage state file */
};

/* Write the state of a finished (or paused) run at f and its row. */
static enum sd_status record(struct sink *k, const struct sd_state *s,
                             uint64_t seed, int bracket, int continued,
                             double f, uint64_t limit, int stag, double speed,
                             double vmin, struct sd_error *err)
{
    const struct sd_params *p = k->p;
    char name[256], path[SD_PATH_JOIN_MAX];
    enum sd_status st;
    snprintf(name, sizeof name, "N%zu-seed%llu-%sf%.10g.xyz", s->N,
             (unsigned long long)seed, bracket ? "bracket-" : "", f);
    if (!bracket && !continued) {
        /* Each f of the df stage has its own file; a df too fine for
         * ten digits would make two runs share one. */
        if (strcmp(name, k->last_name) == 0)
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "df = %g is too fine for the state file names "
                            "(f with 10 digits): %s twice",
                            p->df, name);
        snprintf(k->last_name, sizeof k->last_name, "%s", name);
    }
    snprintf(path, sizeof path, "%s/%s", k->states, name);
    st = sd_io_write_xyz(path, s, err);
    if (st != SD_OK)
        return st;
    k->runs++;
    fprintf(k->csv,
            "%zu,%llu,%s,%.17g,%.17g,%.17g,%d,%.17g,%.17g,%.17g,%s/%s\n", s->N,
            (unsigned long long)seed, bracket ? "bracket" : "df", f, f / s->p0,
            (double)limit * p->dt, stag, (double)s->step * p->dt, speed, vmin,
            SD_SWEEP_STATES_DIR, name);
    if (k->ctl->log != NULL && k->ctl->verbose)
        fprintf(k->ctl->log,
                "fc-sweep: N %zu seed %llu f %.6g (f/p0 %.4g): %s at t = %g "
                "(limit %g)\n",
                s->N, (unsigned long long)seed, f, f / s->p0,
                stag ? "stagnated" : "flows", (double)s->step * p->dt,
                (double)limit * p->dt);
    return SD_OK;
}

/* The verdict of a sweep whose last level is @p lev: f_c at each limit
 * is in c; f is the first flowing f, vmin and tr its speeds over the last
 * relaxation. */
static void verdict(const struct sd_params *p, const struct trend *tr,
                    size_t lev, double f, double vmin, struct sd_sweep_case *c)
{
    const size_t nlev = sizeof c->found_at / sizeof c->found_at[0];
    SD_ASSERT(lev < nlev);
    /* The assert holds; the bound is repeated for static analysis. */
    if (lev >= nlev)
        return;
    c->levels = lev + 1;
    c->found = c->found_at[lev];
    c->fc = c->fc_at[lev];
    c->f_flow = f;
    c->flow_min_speed = vmin;
    /* How the flowing run's speed went over its last relaxation: a run
     * still slowing down (a relaxing solid) may yet stagnate. */
    c->flow_trend = trend_exponent(tr);
    /* Still slowing down: the power law of the two halves, carried on,
     * reaches stop_speed within the next, 4 times longer, limit. */
    c->flow_stagnation_time = (double)INFINITY;
    if (c->flow_trend < 0.0) {
        const double vb = tr->sum[1] / (double)tr->n[1];
        const double tb = tr->step[1] / (double)tr->n[1];
        c->flow_stagnation_time =
            tb * pow(p->stop_speed / vb, 1.0 / c->flow_trend) * p->dt;
    }
    c->flow_slowing =
        isnan(c->flow_trend) ||
        c->flow_stagnation_time < (double)LIMIT_FACTOR * c->limit[lev];
    c->flow_mean_speed =
        tr->n[0] + tr->n[1] > 0
            ? (tr->sum[0] + tr->sum[1]) / (double)(tr->n[0] + tr->n[1])
            : (double)NAN;
    c->flow_creeping =
        !(c->flow_mean_speed >= SD_SWEEP_FLOW_MARGIN * p->stop_speed);
    /* The same first flowing f over the last limit and the one before,
     * flowing clearly: no longer slowing down, and fast enough that it is
     * no creep on the edge of stagnating. */
    c->converged = lev > 0 && c->found_at[lev] == c->found_at[lev - 1] &&
                   c->fc_at[lev] == c->fc_at[lev - 1] && !c->flow_slowing &&
                   !c->flow_creeping;
    /* The stated error, one-sided: the resolution df, plus, when not
     * converged, what the last 4-fold longer limit added (at least one df
     * more when it added nothing but the run may yet stagnate). */
    c->rise = 0.0;
    if (!c->converged && lev > 0) {
        if (c->found_at[lev] && c->found_at[lev - 1])
            c->rise = c->fc_at[lev] - c->fc_at[lev - 1];
        else if (c->found_at[lev])
            c->rise = c->fc_at[lev] - c->f_first;
        if (c->rise < p->df)
            c->rise = p->df;
    }
    c->fc_upper = (c->found ? c->fc : 0.0) + p->df + c->rise;
}

/* The sweep of one (N, seed) from state s (changed). */
static enum sd_status sweep_case(struct sink *k, struct sd_state *s,
                                 uint64_t seed, size_t levels,
                                 struct sd_sweep_case *c, struct sd_error *err)
{
    const struct sd_params *p = k->p;
    const double f_first = p->f_start > 0.0 ? p->f_start : p->df;
    struct sd_state *keep = sd_state_alloc(s->N);
    uint64_t limit = first_limit(p);
    double f = f_first, last = 0.0, speed = 0.0, vmin = HUGE_VAL;
    struct trend tr;
    int found = 0, stag = 0, reuse = 0;
    size_t lev = 0;
    enum sd_status st = SD_OK;
    if (keep == NULL)
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for %zu disks", s->N);
    memset(c, 0, sizeof *c);
    c->N = s->N;
    c->seed = seed;
    c->p0 = s->p0;
    c->f_first = f_first;
    k->last_name[0] = '\0';
    /* The bracket: double f while the runs stagnate within the first
     * limit. It only chooses the state the df stage starts from (the
     * last that stagnated, kept in `keep`), which stays below f_c at any
     * longer limit. */
    while (p->bracket && st == SD_OK) {
        double start;
        st = sd_state_copy(keep, s, err);
        s->step = 0;
        vmin = HUGE_VAL;
        if (st == SD_OK)
            st = relax(p, s, f, limit, &stag, &speed, &vmin, &tr, k->ctl->stop,
                       err);
        if (st != SD_OK)
            break;
        if (stag) {
            st = record(k, s, seed, 1, 0, f, limit, stag, speed, vmin, err);
            last = f;
            found = 1;
            f = 2.0 * f;
            continue;
        }
        /* The df stage starts at last + df from the state at `last`; if
         * that is this very run (same f, same start), it is not redone. */
        start = found ? last + p->df : f_first;
        reuse = start == f;
        st = record(k, s, seed, !reuse, 0, f, limit, stag, speed, vmin, err);
        if (!reuse && st == SD_OK)
            st = sd_state_copy(s, keep, err);
        f = start;
        break;
    }
    /* The df stage: f += df while the runs stagnate. The first f that
     * flows over the limit is continued on the same trajectory to each
     * longer limit in turn; where it stagnates, the df stage goes on with
     * that limit. So the f_c recorded at each limit is the f_c of a sweep
     * with that limit from the start. */
    while (st == SD_OK) {
        if (!reuse) {
            s->step = 0;
            vmin = HUGE_VAL;
            st = relax(p, s, f, limit, &stag, &speed, &vmin, &tr, k->ctl->stop,
                       err);
            if (st == SD_OK)
                st = record(k, s, seed, 0, 0, f, limit, stag, speed, vmin, err);
            if (st != SD_OK)
                break;
        }
        reuse = 0;
        if (stag) {
            last = f;
            found = 1;
            f += p->df;
            continue;
        }
        c->limit[lev] = (double)limit * p->dt;
        c->found_at[lev] = found;
        c->fc_at[lev] = found ? last : 0.0;
        if (lev + 1 == levels)
            break;
        lev++;
        limit *= LIMIT_FACTOR;
        st =
            relax(p, s, f, limit, &stag, &speed, &vmin, &tr, k->ctl->stop, err);
        if (st == SD_OK)
            st = record(k, s, seed, 0, 1, f, limit, stag, speed, vmin, err);
        reuse = 1;
    }
    sd_state_free(keep);
    if (st != SD_OK)
        return st;
    verdict(p, &tr, lev, f, vmin, c);
    return SD_OK;
}

/* Make the states folder, or empty it of an earlier sweep's files. */
static enum sd_status prepare_states(const char *dir, struct sd_error *err)
{
    struct stat sb;
    DIR *d;
    struct dirent *e;
    char path[SD_PATH_JOIN_MAX];
    if (stat(dir, &sb) != 0) {
        if (mkdir(dir, 0777) != 0)
            SD_RETURN_ERROR(err, SD_EIO, "cannot create %s: %s", dir,
                            strerror(errno));
        return SD_OK;
    }
    d = opendir(dir);
    if (d == NULL)
        SD_RETURN_ERROR(err, SD_EIO, "cannot read %s: %s", dir,
                        strerror(errno));
    while ((e = readdir(d)) != NULL) {
        const size_t len = strlen(e->d_name);
        if (e->d_name[0] == 'N' &&
            (strstr(e->d_name, ".tmp.") != NULL ||
             (len > 4 && strcmp(e->d_name + len - 4, ".xyz") == 0))) {
            snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
            remove(path);
        }
    }
    closedir(d);
    return SD_OK;
}

/* The lines of one (N, seed) in summary.txt: f_c with its verdict, and
 * f_c at each time limit. */
static void put_case(FILE *fp, const struct sd_sweep_case *c)
{
    const size_t L = c->levels;
    char fc[64], fcp[64], shift[64];
    size_t j;
    if (c->found) {
        snprintf(fc, sizeof fc, "%.10g", c->fc);
        snprintf(fcp, sizeof fcp, "%.6g", c->fc / c->p0);
    } else {
        snprintf(fc, sizeof fc, "<%.10g", c->f_first);
        snprintf(fcp, sizeof fcp, "<%.6g", c->f_first / c->p0);
    }
    if (L < 2)
        snprintf(shift, sizeof shift, "untested");
    else if (c->found_at[L - 2])
        snprintf(shift, sizeof shift, "%.10g",
                 c->fc_at[L - 1] - c->fc_at[L - 2]);
    else if (c->found)
        snprintf(shift, sizeof shift, ">%.10g", c->fc - c->f_first);
    else
        snprintf(shift, sizeof shift, "0");
    fprintf(fp, "fc %zu %llu %s %s %.10g %.10g %.10g %s %s %s %.10g\n", c->N,
            (unsigned long long)c->seed, fc, fcp, c->p0, c->f_flow,
            c->limit[L - 1], shift, c->converged ? "yes" : "no",
            !c->found      ? "upper-bound(nothing-stagnated)"
            : c->converged ? "resolution"
                           : "time-limit(lower-bound)",
            c->fc_upper);
    fprintf(fp, "limits %zu %llu (limit[t0]:f_c[eps/r0])", c->N,
            (unsigned long long)c->seed);
    for (j = 0; j < L; j++)
        if (c->found_at[j])
            fprintf(fp, " %.10g:%.10g", c->limit[j], c->fc_at[j]);
        else
            fprintf(fp, " %.10g:<%.10g", c->limit[j], c->f_first);
    fprintf(fp, "\n");
}

/* f_c per size (mean and standard error over seeds), the f_c(N) fit, and
 * summary.txt. */
int sd_sweep_fc_mean(const struct sd_sweep_case *c, const size_t *idx, size_t m,
                     double df, double *mean, double *se)
{
    double sum = 0.0, q = 0.0;
    size_t j;
    SD_ASSERT(m >= 1);
    for (j = 0; j < m; j++) {
        SD_ASSERT(c[idx[j]].found);
        sum += c[idx[j]].fc;
    }
    *mean = sum / (double)m;
    for (j = 0; j < m; j++)
        q += (c[idx[j]].fc - *mean) * (c[idx[j]].fc - *mean);
    /* One seed (or equal f_c): the resolution df/2 stands for the
     * error. */
    *se = m > 1 ? sqrt(q / (double)(m - 1) / (double)m) : 0.5 * df;
    if (!(*se > 0.0)) {
        *se = 0.5 * df;
        return 0;
    }
    return m > 1;
}

enum sd_status sd_sweep_summarize(const struct sd_params *p, const uint64_t *ns,
                                  size_t nn, double phi, const char *potential,
                                  struct sd_sweep_result *res,
                                  struct sd_error *err)
{
    double x[SD_SWEEP_MAX], y[SD_SWEEP_MAX], e[SD_SWEEP_MAX];
    char path[SD_PATH_JOIN_MAX];
    struct sd_io_atomic sum;
    size_t a, b, m = 0;
    const size_t levels = sd_sweep_levels(p, err);
    enum sd_status st;
    SD_ASSERT(nn <= SD_SWEEP_MAX);
    if (levels == 0)
        return err != NULL ? err->code : SD_EINVAL;
    snprintf(path, sizeof path, "%s/summary.txt", p->out);
    st = sd_io_atomic_open(&sum, path, err);
    if (st != SD_OK)
        return st;
    fprintf(sum.fp,
            "# softdisk fc-sweep: f_c = the largest f that stagnates (mean "
            "speed < %g r0/t0 within the time limit), phi = %.6g, %s\n"
            "# resolution: the threshold lies in [f_c, f_c + df), df = %g "
            "eps/r0\n"
            "# time limits: %g t0 x %u^k, k = 0..%d; the first flowing f is "
            "continued on its trajectory to each;\n"
            "#   converged = f_c the same at the last limit and the one "
            "before, and the first flowing f neither still slowing down "
            "(its speed's power law reaching stop_speed within 4 times the "
            "last limit) nor creeping (mean speed below %g stop_speed); "
            "shift = f_c(last) - f_c(the one before)\n"
            "# N seed f_c[eps/r0] f_c_over_p0 p0[eps/r0^2] f_flow[eps/r0] "
            "limit[t0] shift[eps/r0] converged bound upper[eps/r0]\n"
            "#   upper = f_c + df + the rise of the last longer limit when "
            "not converged: the stated one-sided error\n",
            p->stop_speed, phi, potential, p->df, p->time, LIMIT_FACTOR,
            (int)levels - 1, SD_SWEEP_FLOW_MARGIN);
    for (a = 0; a < res->n; a++)
        put_case(sum.fp, &res->c[a]);
    fprintf(sum.fp, "# fc_mean N mean[eps/r0] +- error (seeds)\n");
    res->fit_unconverged = 0;
    for (a = 0; a < nn; a++) {
        size_t idx[SD_SWEEP_MAX];
        double mean;
        size_t c = 0, bounds = 0, unconv = 0;
        int spread;
        for (b = 0; b < res->n; b++)
            if (res->c[b].N == ns[a]) {
                idx[c++] = b;
                bounds += !res->c[b].found;
                unconv += !res->c[b].converged;
            }
        if (c == 0) {
            /* Only in an ensemble, whose members may fail. */
            fprintf(sum.fp, "fc_mean %llu none: no seed finished\n",
                    (unsigned long long)ns[a]);
            continue;
        }
        if (bounds > 0) {
            /* An upper bound is not a measurement: no mean, no fit. */
            fprintf(sum.fp,
                    "fc_mean %llu none: %zu of %zu seed(s) stagnated at no f "
                    "(f_c < f_first); left out of the fit\n",
                    (unsigned long long)ns[a], bounds, c);
            continue;
        }
        spread = sd_sweep_fc_mean(res->c, idx, c, p->df, &mean, &e[m]);
        x[m] = (double)ns[a];
        y[m] = mean;
        fprintf(sum.fp,
                "fc_mean %llu %.10g +- %.3g eps/r0 (seeds %zu; %s; %zu "
                "not converged in the time limit%s)\n",
                (unsigned long long)ns[a], mean, e[m], c,
                spread ? "standard error over seeds"
                       : "df/2 stands for the error",
                unconv, unconv > 0 ? ": a lower bound" : "");
        res->fit_unconverged += unconv;
        m++;
    }
    res->fit_sizes = m;
    if (m >= 4) {
        struct sd_error ferr;
        res->fit_ok =
            sd_fit_offset_power(x, y, e, m, 1.0, &res->fit, &ferr) == SD_OK;
        if (res->fit_ok)
            fprintf(sum.fp,
                    "fit f_c(N) = f_inf + a N^-b: f_inf %.6g +- %.2g, a "
                    "%.4g +- %.2g, b %.4g +- %.2g, chi2/dof %.3g%s\n",
                    res->fit.xc, res->fit.xc_err, res->fit.A, res->fit.A_err,
                    res->fit.beta, res->fit.beta_err,
                    res->fit.chi2 / (double)res->fit.dof,
                    res->fit_unconverged > 0
                        ? " (from f_c not converged in the time limit: "
                          "lower bounds)"
                        : "");
        else
            fprintf(sum.fp, "fit failed: %s\n", ferr.msg);
    } else {
        fprintf(sum.fp,
                "# no f_c(N) fit: %zu size(s) with f_c, the fit needs 4\n", m);
    }
    return sd_io_atomic_commit(&sum, err);
}

enum sd_status sd_sweep_run(const struct sd_params *p,
                            const struct sd_run_control *ctl,
                            struct sd_sweep_result *res, struct sd_error *err)
{
    uint64_t ns[SD_SWEEP_MAX], seeds[SD_SWEEP_MAX];
    size_t nn, nseed, a, b, levels;
    char path[SD_PATH_MAX];
    struct sd_io_atomic csv;
    struct sd_state *init = NULL;
    struct stat sb;
    struct sink k;
    enum sd_status st;
    memset(res, 0, sizeof *res);
    st = sd_sweep_check(p, err);
    if (st != SD_OK)
        return st;
    levels = sd_sweep_levels(p, err);
    if (levels == 0)
        return err != NULL ? err->code : SD_EINVAL;
    st = sd_params_parse_list(p->ns, p->n, "ns", ns, SD_SWEEP_MAX, &nn, err);
    if (st == SD_OK)
        st = sd_params_parse_list(p->seeds, p->seed, "seeds", seeds,
                                  SD_SWEEP_MAX, &nseed, err);
    if (st != SD_OK)
        return st;
    if (nn * nseed > SD_SWEEP_MAX)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "fc-sweep: %zu sizes x %zu seeds exceed %d runs", nn,
                        nseed, SD_SWEEP_MAX);
    if (p->init[0] != '\0' && p->ns[0] != '\0')
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "ns = %s cannot be used with init = %s: the sweep "
                        "starts from the one state in that file",
                        p->ns, p->init);
    if (stat(p->out, &sb) == 0 && !ctl->force)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "folder %s exists: use --force to replace its sweep",
                        p->out);
    /* The init file is read before the folder is touched: it may be a
     * state of an earlier sweep into the same folder. */
    if (p->init[0] != '\0') {
        st = read_init(p, &init, err);
        if (st != SD_OK)
            return st;
        ns[0] = init->N;
        if (init->nx != NULL && nseed > 1) {
            sd_state_free(init);
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "seeds = %s: init %s has directions, so every "
                            "seed would give the same sweep",
                            p->seeds, p->init);
        }
    }
    if (stat(p->out, &sb) != 0 && mkdir(p->out, 0777) != 0) {
        sd_state_free(init);
        SD_RETURN_ERROR(err, SD_EIO, "cannot create %s: %s", p->out,
                        strerror(errno));
    }
    /* The results of an earlier sweep go first, so a failed sweep leaves
     * none of them beside its own states. */
    snprintf(path, sizeof path, "%s/summary.txt", p->out);
    remove(path);
    snprintf(path, sizeof path, "%s/sweep.csv", p->out);
    remove(path);
    memset(&k, 0, sizeof k);
    k.p = p;
    k.ctl = ctl;
    snprintf(k.states, sizeof k.states, "%s/%s", p->out, SD_SWEEP_STATES_DIR);
    st = prepare_states(k.states, err);
    if (st == SD_OK)
        st = sd_io_atomic_open(&csv, path, err);
    if (st != SD_OK) {
        sd_state_free(init);
        return st;
    }
    k.csv = csv.fp;
    fprintf(csv.fp, "N,seed,stage,f[eps/r0],f_over_p0,limit[t0],stagnated,"
                    "t[t0],mean_speed[r0/t0],min_mean_speed[r0/t0],state\n");
    for (a = 0; a < nn && st == SD_OK; a++)
        for (b = 0; b < nseed && st == SD_OK; b++) {
            struct sd_state *s = NULL;
            st = start_state(p, init, (size_t)ns[a], seeds[b], &s, err);
            if (st == SD_OK)
                st = sweep_case(&k, s, seeds[b], levels, &res->c[res->n], err);
            if (st == SD_OK)
                res->n++;
            sd_state_free(s);
        }
    res->runs = k.runs;
    if (st != SD_OK) {
        sd_state_free(init);
        sd_io_atomic_abort(&csv);
        return st;
    }
    st = sd_io_atomic_commit(&csv, err);
    if (st == SD_OK) {
        enum sd_potential pot;
        double phi = p->phi;
        const char *pname = p->potential;
        if (init != NULL) {
            pot = init->potential;
            phi = sd_state_phi(init);
            pname = sd_potential_name(pot);
        }
        st = sd_sweep_summarize(p, ns, nn, phi, pname, res, err);
    }
    sd_state_free(init);
    return st;
}

/* The fields of a case file: name, then where the value goes. Arrays
 * (limit, found_at, fc_at) are written as one line per level. */
enum field_kind { F_SIZE, F_U64, F_INT, F_REAL };
struct field {
    const char *name;
    enum field_kind kind;
    size_t offset;
};
#define FIELD(name, kind)                                                      \
    {                                                                          \
#name, kind, offsetof(struct sd_sweep_case, name)                      \
    }
static const struct field case_fields[] = {
    FIELD(N, F_SIZE),
    FIELD(seed, F_U64),
    FIELD(p0, F_REAL),
    FIELD(f_first, F_REAL),
    FIELD(found, F_INT),
    FIELD(fc, F_REAL),
    FIELD(f_flow, F_REAL),
    FIELD(flow_min_speed, F_REAL),
    FIELD(levels, F_SIZE),
    FIELD(flow_trend, F_REAL),
    FIELD(flow_stagnation_time, F_REAL),
    FIELD(flow_slowing, F_INT),
    FIELD(flow_mean_speed, F_REAL),
    FIELD(flow_creeping, F_INT),
    FIELD(rise, F_REAL),
    FIELD(fc_upper, F_REAL),
    FIELD(converged, F_INT),
};
#define NFIELDS (sizeof case_fields / sizeof case_fields[0])

void sd_sweep_case_write(FILE *fp, const struct sd_sweep_case *c)
{
    size_t i, j;
    SD_ASSERT(c->levels >= 1 && c->levels <= SD_SWEEP_LEVELS);
    fprintf(fp, "# softdisk fc-sweep case: the exact values of one (N, seed) "
                "(%%.17g, units of summary.txt); level lines: k limit[t0] "
                "found f_c[eps/r0]\n");
    for (i = 0; i < NFIELDS; i++) {
        const char *slot = (const char *)c + case_fields[i].offset;
        fprintf(fp, "%s ", case_fields[i].name);
        switch (case_fields[i].kind) {
        case F_SIZE:
            fprintf(fp, "%zu\n", *(const size_t *)(const void *)slot);
            break;
        case F_U64:
            fprintf(fp, "%llu\n",
                    (unsigned long long)*(const uint64_t *)(const void *)slot);
            break;
        case F_INT:
            fprintf(fp, "%d\n", *(const int *)(const void *)slot);
            break;
        case F_REAL:
            fprintf(fp, "%.17g\n", *(const double *)(const void *)slot);
            break;
        }
    }
    for (j = 0; j < c->levels; j++)
        fprintf(fp, "level %zu %.17g %d %.17g\n", j, c->limit[j],
                c->found_at[j], c->fc_at[j]);
}

/* One "name value" line of a case file into its field; 0 if malformed. */
static int read_field(const struct field *f, const char *v,
                      struct sd_sweep_case *c)
{
    char *slot = (char *)c + f->offset, *end = NULL;
    errno = 0;
    switch (f->kind) {
    case F_SIZE:
    case F_U64: {
        const unsigned long long u = strtoull(v, &end, 10);
        if (f->kind == F_SIZE)
            *(size_t *)(void *)slot = (size_t)u;
        else
            *(uint64_t *)(void *)slot = (uint64_t)u;
        break;
    }
    case F_INT:
        *(int *)(void *)slot = (int)strtol(v, &end, 10);
        break;
    case F_REAL:
        *(double *)(void *)slot = strtod(v, &end);
        break;
    }
    return end != v && *end == '\0' && errno == 0;
}

enum sd_status sd_sweep_case_read(const char *path, struct sd_sweep_case *c,
                                  struct sd_error *err)
{
    FILE *fp = fopen(path, "r");
    char line[256];
    int seen[NFIELDS] = {0}, levels_seen = 0, lineno = 0;
    size_t i;
    memset(c, 0, sizeof *c);
    if (fp == NULL)
        SD_RETURN_ERROR(err, SD_EIO, "cannot open %s: %s", path,
                        strerror(errno));
    while (fgets(line, sizeof line, fp) != NULL) {
        char *v = strchr(line, ' ');
        lineno++;
        line[strcspn(line, "\n")] = '\0';
        if (line[0] == '#' || line[0] == '\0')
            continue;
        if (v == NULL)
            break;
        *v++ = '\0';
        if (strcmp(line, "level") == 0) {
            unsigned k;
            int found, used = 0;
            double lim, fc;
            if (sscanf(v, "%u %lf %d %lf%n", &k, &lim, &found, &fc, &used) !=
                    4 ||
                v[used] != '\0' || k != (unsigned)levels_seen ||
                k >= SD_SWEEP_LEVELS)
                break;
            c->limit[k] = lim;
            c->found_at[k] = found;
            c->fc_at[k] = fc;
            levels_seen++;
            continue;
        }
        for (i = 0; i < NFIELDS && strcmp(case_fields[i].name, line) != 0; i++)
            ;
        if (i == NFIELDS || seen[i] || !read_field(&case_fields[i], v, c))
            break;
        seen[i] = 1;
    }
    {
        const int eof = feof(fp);
        fclose(fp);
        for (i = 0; i < NFIELDS && seen[i]; i++)
            ;
        if (!eof || i < NFIELDS || c->levels < 1 ||
            c->levels != (size_t)levels_seen)
            SD_RETURN_ERROR(err, SD_EFORMAT,
                            "%s: not a complete fc-sweep case file "
                            "(line %d%s%s)",
                            path, lineno, i < NFIELDS ? ": no " : "",
                            i < NFIELDS ? case_fields[i].name : "");
    }
    return SD_OK;
}
