/* The run loop: scene, series, checkpoints, summary (docs/run.md). */
#include "softdisk/run.h"

#include "softdisk/checkpoint.h"
#include "softdisk/corr.h"
#include "softdisk/force.h"
#include "softdisk/integrate.h"
#include "softdisk/io.h"
#include "softdisk/observe.h"
#include "softdisk/packing.h"
#include "softdisk/quasistatic_run.h"
#include "softdisk/reversal.h"
#include "softdisk/rng.h"
#include "softdisk/stability.h"
#include "softdisk/stats.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* The files of a run folder. */
static const char *const run_files[] = {
    "params.ini",          "initial.xyz",  "series.csv",
    "checkpoint.bin",      "final.xyz",    "summary.txt",
    "checkpoint.prev.bin", "reversal.csv", "avalanches.csv"};

static void path_in(char *buf, size_t len, const char *dir, const char *name)
{
    snprintf(buf, len, "%s/%s", dir, name);
}

/* The run length in steps must fit: a tiny dt or gdot could ask for more
 * steps than any run can make (and than a uint64 holds). */
static enum sd_status check_length(const struct sd_params *p,
                                   struct sd_error *err)
{
    if (sd_params_steps(p) == UINT64_MAX ||
        sd_params_transient_steps(p) == UINT64_MAX ||
        sd_params_snapshot_steps(p) == UINT64_MAX)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "the run length (steps %llu, strain %g, time %g, "
                        "travel %g with dt %g, gdot %g, vpar %g) needs more "
                        "than %g steps",
                        (unsigned long long)p->steps, p->strain, p->time,
                        p->travel, p->dt, p->gdot, p->vpar,
                        SD_PARAMS_MAX_STEPS);
    return SD_OK;
}

double sd_run_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void sd_run_progress(const struct sd_run_control *ctl, const char *dir,
                     uint64_t done, uint64_t total, uint64_t start, double t0,
                     double *last)
{
    const int lines = ctl->progress_every > 0.0;
    double t, rate;
    if (ctl->log == NULL || !(lines || ctl->progress))
        return;
    t = sd_run_seconds();
    if (t - *last < (lines ? ctl->progress_every : 0.5))
        return;
    rate = (double)(done - start) / (t - t0);
    fprintf(ctl->log,
            lines ? "%s: %.1f%% (step %llu/%llu), %.*f steps/s, "
                    "ETA %.0f s\n"
                  : "%s\r%5.1f%%  step %llu/%llu  %.*f steps/s  "
                    "ETA %.0f s ",
            lines ? dir : "", 100.0 * (double)done / (double)total,
            (unsigned long long)done, (unsigned long long)total,
            rate < 100.0 ? 1 : 0, rate, (double)(total - done) / rate);
    if (lines)
        fflush(ctl->log);
    *last = t;
}

/* The row of step n from its forces and k1 (observe.h): the columns of
 * the scene, in label order. */
static void measure(const struct sd_state *s, const struct sd_integrate *in,
                    const struct sd_drive *d, const uint32_t *slot,
                    int show_gdot, struct sd_observe_row *r)
{
    struct sd_observed o;
    sd_observe_step(s, in->f1, d, in->k1x, in->k1y, in->fself1, slot, show_gdot,
                    &o);
    sd_observe_series(&o, r);
}

/* The snapshot of step n (docs/corr.md): positions and delta v_i in label
 * order, delta v as in the series (observe.h: SS D F_i; SRF v_i - v_par
 * n_i, v_par summed in the same label order, so the same bits). Named by
 * the step and written atomically: a resumed run that makes step n again
 * writes the same bytes under the same name, so nothing is lost or
 * doubled. */
static enum sd_status write_snapshot(const char *dir, const struct sd_state *s,
                                     const struct sd_integrate *in,
                                     const struct sd_drive *d,
                                     const uint32_t *slot,
                                     struct sd_corr_snapshot *snap,
                                     struct sd_error *err)
{
    char path[SD_PATH_MAX];
    const double vpar = d->scene->directions
                            ? sd_observe_vpar(s, d, in->k1x, in->k1y, slot)
                            : 0.0;
    size_t k;
    SD_ASSERT(snap->N == s->N);
    for (k = 0; k < s->N; k++) {
        const size_t i = slot != NULL ? slot[k] : k;
        SD_ASSERT(sd_state_label(s, i) == k);
        snap->x[k] = s->x[i];
        snap->y[k] = s->y[i];
        sd_observe_nonaffine(d, in->f1, in->k1x, in->k1y, vpar, i,
                             &snap->dvx[k], &snap->dvy[k]);
    }
    snap->step = s->step;
    snap->t = (double)s->step * s->dt;
    snap->box = s->box;
    sd_corr_snapshot_path(path, sizeof path, dir, s->step);
    return sd_corr_snapshot_write(path, snap, err);
}

/* Write a row; 0 (and nothing written) if a value is not finite. */
static int write_row(FILE *fp, const struct sd_observe_row *r)
{
    int k;
    for (k = 0; k < r->n; k++)
        if (!isfinite(r->v[k]))
            return 0;
    fprintf(fp, "%llu", (unsigned long long)r->v[0]);
    for (k = 1; k < r->n; k++)
        fprintf(fp, ",%.17g", r->v[k]);
    fputc('\n', fp);
    return 1;
}

static void write_header(FILE *fp, const struct sd_observe_row *r)
{
    int k;
    fputs(r->name[0], fp);
    for (k = 1; k < r->n; k++)
        fprintf(fp, ",%s", r->name[k]);
    fputc('\n', fp);
}

/* Time averages of series.csv rows with step >= first into summary.txt;
 * the averaged columns are found by name in the header. */
static const char *const averaged[] = {"f[eps/r0]",
                                       "vpar[r0/t0]",
                                       "gdot_R[1/t0]",
                                       "sigma_R[eps/r0^2]",
                                       "sigma[eps/r0^2]",
                                       "pressure[eps/r0^2]",
                                       "energy_per_disk[eps]",
                                       "z",
                                       "mean_speed[r0/t0]",
                                       "rms_nonaffine_speed[r0/t0]",
                                       "p_over_p0",
                                       "f_over_p0"};
#define NAVG (sizeof averaged / sizeof averaged[0])

/* The averaged columns a scene holds fixed: their spread is rounding. */
static int held_fixed(const char *name, const struct sd_params *p)
{
    const struct sd_scene *sc = sd_scene_find(p->scene, NULL);
    const char *const *q;
    for (q = sc != NULL ? sc->fixed : NULL; q != NULL && *q != NULL; q++)
        if (strcmp(name, *q) == 0)
            return 1;
    return 0;
}

/* The two halves of a series against each other: |m1 - m2| over the
 * standard error of that difference, 2 e. Each half of n/2 samples has
 * the error sqrt(2) e of the whole window's mean; e is the blocking
 * error of the series less its least-squares straight line, so that a
 * drift is not taken for slow fluctuations (a trend left in inflates the
 * blocking error and hides itself: a pure linear trend would never score
 * above about 3.5 with 16 blocks). NaN with fewer than 4 samples. */
static enum sd_status drift_of(const double *x, size_t n, double *z,
                               struct sd_error *err)
{
    const size_t h = n / 2;
    const double c = 0.5 * (double)(n - 1);
    double m1 = 0.0, m2 = 0.0, mean, sxy = 0.0, sxx = 0.0, slope, d;
    double *r;
    struct sd_stats_block b;
    enum sd_status st;
    size_t i;
    *z = (double)NAN;
    if (h < 2)
        return SD_OK;
    for (i = 0; i < h; i++)
        m1 += x[i];
    for (i = h; i < n; i++)
        m2 += x[i];
    mean = (m1 + m2) / (double)n;
    for (i = 0; i < n; i++) {
        sxy += ((double)i - c) * (x[i] - mean);
        sxx += ((double)i - c) * ((double)i - c);
    }
    slope = sxy / sxx;
    r = malloc(n * sizeof *r);
    if (r == NULL)
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for %zu samples", n);
    for (i = 0; i < n; i++)
        r[i] = x[i] - mean - slope * ((double)i - c);
    st = sd_stats_block(r, n, &b, err);
    free(r);
    if (st != SD_OK)
        return st;
    d = fabs(m1 / (double)h - m2 / (double)(n - h));
    *z = b.err > 0.0 ? d / (2.0 * b.err) : (d > 0.0 ? (double)INFINITY : 0.0);
    return SD_OK;
}

/* The reversals of the run (steps n_k <= its last step) and their
 * lifetimes from series.csv; reversal.csv, and the mean t* on the summary
 * stream. Everything comes from params and rows, so a resumed run writes
 * the same. */
static enum sd_status reversals(const char *dir, const struct sd_params *p,
                                struct sd_run_result *res, FILE *summ,
                                struct sd_error *err)
{
    static const char *const names[] = {"t[t0]", "sigma[eps/r0^2]"};
    double *colv[2] = {NULL, NULL}, mean, se;
    struct sd_reversal *rev = NULL;
    struct sd_io_atomic a;
    char path[SD_PATH_MAX];
    size_t n = 0, m = 0, cap = 0, reached, q;
    uint64_t k, nk;
    enum sd_status st;
    SD_ASSERT(p->reverse_every > 0.0);
    st = sd_io_read_columns(dir, names, 2, 0, colv, &n, err);
    if (st != SD_OK)
        return st;
    if (colv[0] == NULL || colv[1] == NULL) {
        st = sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                          "%s/series.csv has no t[t0] or sigma column", dir);
        goto out;
    }
    for (k = 1;; k++) {
        nk = sd_reversal_step(p->reverse_every, p->gdot, p->dt, k);
        /* A reversal at the last step flips the rate of no step after
         * it: nothing of it can be measured, so it is not counted. */
        if (nk >= res->step)
            break;
        if (m == cap) {
            struct sd_reversal *g;
            cap = cap ? 2 * cap : 16;
            g = realloc(rev, cap * sizeof *g);
            if (g == NULL) {
                st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                                  "no memory for %zu reversals", cap);
                goto out;
            }
            rev = g;
        }
        memset(&rev[m], 0, sizeof rev[m]);
        rev[m].step = nk;
        rev[m].strain = (double)nk * fabs(p->gdot) * p->dt;
        rev[m].t_i = (double)nk * p->dt;
        m++;
    }
    st = sd_reversal_measure(colv[0], colv[1], n, 0.0, rev, m, err);
    if (st != SD_OK)
        goto out;
    path_in(path, sizeof path, dir, "reversal.csv");
    st = sd_io_atomic_open(&a, path, err);
    if (st != SD_OK)
        goto out;
    sd_reversal_write_csv(a.fp, rev, m);
    st = sd_io_atomic_commit(&a, err);
    if (st != SD_OK)
        goto out;
    sd_reversal_mean(rev, m, &mean, &se, &reached);
    res->reversals = m;
    res->reversals_reached = reached;
    res->t_star = mean;
    res->t_star_err = se;
    fprintf(summ,
            "reversals %zu (reverse_every %.17g; -sigma_bar reached "
            "in %zu; reversal.csv)\n",
            m, p->reverse_every, reached);
    if (reached > 0)
        fprintf(summ,
                "t_star[t0] %.10g %.3g %zu (mean over reversals, "
                "stderr sd/sqrt(R)%s)\n",
                mean, se, reached, reached < 2 ? ", 0: needs R >= 2" : "");
out:
    for (q = 0; q < 2; q++)
        free(colv[q]);
    free(rev);
    return st;
}

/* 1 if the scene of p is a quasi-static protocol (aqs, aqrd). */
static int quasistatic(const struct sd_params *p)
{
    const struct sd_scene *sc = sd_scene_find(p->scene, NULL);
    return sc != NULL && sc->protocol != SD_PROTOCOL_DYNAMICS;
}

static enum sd_status summarize(const char *dir, const struct sd_params *p,
                                struct sd_run_result *res, struct sd_error *err)
{
    const uint64_t first = sd_params_transient_steps(p);
    char path[SD_PATH_MAX];
    size_t n = 0, q;
    double *colv[NAVG];
    struct sd_io_atomic a;
    enum sd_status st;
    st = sd_io_read_columns(dir, averaged, NAVG, first, colv, &n, err);
    if (st != SD_OK)
        return st;
    res->samples = n;
    res->navg = 0;
    path_in(path, sizeof path, dir, "summary.txt");
    st = sd_io_atomic_open(&a, path, err);
    if (st != SD_OK)
        goto out;
    fprintf(a.fp,
            "# softdisk run summary: time averages of series.csv rows with "
            "step >= %llu (after the transient), %zu samples;\n"
            "# errors: block-averaging standard errors of the mean "
            "(Flyvbjerg-Petersen), taken at blocks of block_len samples, "
            "the level the optimal-block criterion picks (plateau 1) or, "
            "if no level meets it, the last with 16 blocks (plateau 0: "
            "the series is short for its correlation time and stderr is "
            "a lower bound); tau_int in samples\n"
            "# drift: |mean of the first half - mean of the second half| "
            "/ (2 e), e the blocking error of the series less its straight "
            "line fit; above %g the transient may "
            "end inside the stress overshoot or the series still drifts "
            "(warning lines below); fixed: 1 for a quantity the scene "
            "holds (its spread is rounding)\n"
            "# quantity[unit] mean stderr samples tau_int block_len "
            "plateau drift fixed\n",
            (unsigned long long)first, n, SD_RUN_DRIFT_Z);
    res->avg_drifts = 0;
    for (q = 0; q < NAVG && n >= 2; q++) {
        struct sd_stats_block b;
        const int k = res->navg, fixed = held_fixed(averaged[q], p);
        double z = (double)NAN;
        if (colv[q] == NULL)
            continue;
        /* A mean over legs of opposite shear is no stress of the flow:
         * reversal.csv has each leg's. */
        if (p->reverse_every > 0.0 &&
            strcmp(averaged[q], "sigma[eps/r0^2]") == 0)
            continue;
        st = sd_stats_block(colv[q], n, &b, err);
        if (st == SD_OK && !fixed)
            st = drift_of(colv[q], n, &z, err);
        if (st != SD_OK) {
            sd_io_atomic_abort(&a);
            goto out;
        }
        fprintf(a.fp, "%s %.10g %.3g %zu %.3g %llu %d %.3g %d\n", averaged[q],
                b.mean, b.err, b.n, b.tau_int, (unsigned long long)1 << b.level,
                b.plateau, z, fixed);
        res->avg_name[k] = averaged[q];
        res->avg_mean[k] = b.mean;
        res->avg_err[k] = b.err;
        res->avg_plateau[k] = b.plateau || fixed;
        res->avg_fixed[k] = fixed;
        res->avg_drift[k] = z;
        if (z > SD_RUN_DRIFT_Z) {
            res->avg_drifts = 1;
            fprintf(a.fp,
                    "# warning: %s drifts: the halves of the window differ "
                    "by %.2g standard errors (the transient may end inside "
                    "the stress overshoot, or the series has no steady "
                    "state yet)\n",
                    averaged[q], z);
        }
        res->navg++;
    }
    if (p->reverse_every > 0.0)
        fprintf(a.fp, "# sigma is not averaged: the shear reversals flip "
                      "its sign (the mean stress of each leg is in "
                      "reversal.csv)\n");
    if (n < 2)
        fprintf(a.fp, "# fewer than 2 samples after the transient: no "
                      "averages\n");
    fprintf(a.fp, "steps %llu\n", (unsigned long long)res->steps);
    if (quasistatic(p))
        st = sd_quasistatic_run_summary(p, dir, a.fp, err);
    else
        fprintf(a.fp,
                "lambda_max %.6g eps/r0^2\n"
                "stability_margin %.4f (dt lambda_max / 2; stable below 1)\n",
                res->lambda_max, res->margin);
    if (st != SD_OK) {
        sd_io_atomic_abort(&a);
        goto out;
    }
    fprintf(a.fp,
            "N %zu disks\nL %.17g r0\nphi %.10g\nforce_kernel %s (the "
            "pair loop that ran: each gives the same bits)\n",
            res->N, res->L, res->phi, sd_force_kernel_name(res->force_kernel));
    if (isfinite(res->p0))
        fprintf(a.fp, "p0 %.10g eps/r0^2 (pressure of the jammed packing)\n",
                res->p0);
    else
        fprintf(a.fp, "p0 unknown (the initial state carries none)\n");
    if (res->stagnated)
        fprintf(a.fp,
                "stagnated_at_step %llu (mean speed below stop_speed)"
                "\nstagnated_at_time %.17g t0\n",
                (unsigned long long)res->step, res->stagnation_time);
    if (p->reverse_every > 0.0) {
        st = reversals(dir, p, res, a.fp, err);
        if (st != SD_OK) {
            sd_io_atomic_abort(&a);
            goto out;
        }
    }
    st = sd_io_atomic_commit(&a, err);
out:
    for (q = 0; q < NAVG; q++)
        free(colv[q]);
    return st;
}

/* Write the checkpoint, keeping the one before it as checkpoint.prev.bin:
 * if the new one is ever damaged, a resume can fall back to the previous
 * good one (both are complete files, each renamed into place). */
static enum sd_status write_checkpoint(const char *dir, const char *ckpt,
                                       const struct sd_state *s,
                                       const struct sd_checkpoint_meta *meta,
                                       struct sd_error *err)
{
    char prev[SD_PATH_MAX];
    struct stat sb;
    path_in(prev, sizeof prev, dir, "checkpoint.prev.bin");
    if (stat(ckpt, &sb) == 0 && rename(ckpt, prev) != 0)
        SD_RETURN_ERROR(err, SD_EIO, "cannot keep %s as %s: %s", ckpt, prev,
                        strerror(errno));
    return sd_checkpoint_write(ckpt, s, meta, err);
}

/* lambda_max on a fresh cell-list pair list: the same bits for the same
 * positions, whatever the history of the Verlet list. */
static enum sd_status stability_now(const struct sd_state *s, double dt,
                                    size_t iters, struct sd_stability *out,
                                    struct sd_error *err)
{
    struct sd_pairs pairs;
    struct sd_state *copy;
    /* In label order: the Lanczos sums are plain doubles. */
    const struct sd_state *ls = sd_state_in_label_order(s, &copy, err);
    enum sd_status st;
    if (ls == NULL)
        return SD_ENOMEM;
    sd_cells_pairs_init(&pairs);
    st = sd_cells_pairs_cell(ls, 0.0, &pairs, err);
    if (st == SD_OK)
        st = sd_stability_estimate(ls, &pairs, dt, iters, out, err);
    sd_cells_pairs_free(&pairs);
    sd_state_free(copy);
    return st;
}

/* Flush series.csv to disk and report its length in bytes. */
static enum sd_status series_sync(FILE *series, const char *dir,
                                  uint64_t *bytes, struct sd_error *err)
{
    long pos;
    if (fflush(series) != 0 || fsync(fileno(series)) != 0 ||
        (pos = ftell(series)) < 0)
        SD_RETURN_ERROR(err, SD_EIO, "cannot write %s/series.csv: %s", dir,
                        strerror(errno));
    *bytes = (uint64_t)pos;
    return SD_OK;
}

/* N, L, phi and p0 of the state for the summary; phi summed in label
 * order, so the memory order of the disks changes no byte. */
static enum sd_status describe_state(const struct sd_state *s,
                                     struct sd_run_result *res,
                                     struct sd_error *err)
{
    struct sd_state *copy;
    const struct sd_state *ls = sd_state_in_label_order(s, &copy, err);
    if (ls == NULL)
        return SD_ENOMEM;
    res->N = s->N;
    res->L = s->box.L;
    res->phi = sd_state_phi(ls);
    res->p0 = s->p0;
    sd_state_free(copy);
    return sd_force_kernel_choose(&res->force_kernel, err);
}

/* The loop from the state's step to the end; s is the state at that step.
 * `fresh` is 1 when nothing was written yet at this step. */
/* The drive at step @p start: the scene's rates, and for shear reversal
 * the sign at the start step recomputed from the step and the parameters
 * (reversals n_k <= start have happened), so a resumed run needs nothing
 * from the checkpoint; *krev and *next_rev are the next reversal. */
static enum sd_status make_drive(const struct sd_params *p,
                                 const struct sd_state *s, uint64_t start,
                                 struct sd_drive *drive, uint64_t *krev,
                                 uint64_t *next_rev, struct sd_error *err)
{
    const struct sd_scene *sc = sd_scene_find(p->scene, err);
    if (sc == NULL)
        return SD_EINVAL;
    *drive = sd_scene_drive(sc, p, s);
    *krev = 0;
    *next_rev = UINT64_MAX;
    if (p->reverse_every > 0.0) {
        *krev = 1;
        *next_rev = sd_reversal_step(p->reverse_every, p->gdot, p->dt, *krev);
        while (*next_rev <= start) {
            drive->gdot = -drive->gdot;
            (*krev)++;
            *next_rev =
                sd_reversal_step(p->reverse_every, p->gdot, p->dt, *krev);
        }
        SD_ASSERT(drive->gdot == (double)sd_reversal_sign(
                                     p->reverse_every, p->gdot, p->dt, start) *
                                     p->gdot);
    }
    if (drive->scene->directions && s->nx == NULL)
        SD_RETURN_ERROR(err, SD_EINVAL, "scene %s needs directions n_i",
                        p->scene);
    return SD_OK;
}

/* The stability estimate of the run's starting state (a resumed run
 * carries it in the checkpoint and reports the same numbers), logged;
 * beyond the limit the run is refused before a single row is written,
 * since there it produces garbage that need not blow up (contacts opening
 * bound the growing mode; physics.md §8). */
static enum sd_status start_stability(const struct sd_params *p,
                                      const struct sd_state *s, double lambda0,
                                      const struct sd_run_control *ctl,
                                      struct sd_stability *stab,
                                      struct sd_run_result *res,
                                      struct sd_error *err)
{
    if (isnan(lambda0)) {
        enum sd_status st = stability_now(s, p->dt, 1000, stab, err);
        if (st != SD_OK)
            return st;
    } else {
        stab->lambda_max = lambda0;
        stab->margin = 0.5 * p->dt * lambda0;
    }
    res->lambda_max = stab->lambda_max;
    res->margin = stab->margin;
    if (ctl->log != NULL && ctl->verbose)
        fprintf(ctl->log,
                "softdisk run: %s, N = %zu, %s, dt = %g: lambda_max = %.4g, "
                "stability margin dt*lambda_max/2 = %.3f\n",
                p->scene, s->N, p->integrator, p->dt, stab->lambda_max,
                stab->margin);
    if (stab->margin >= 1.0)
        SD_RETURN_ERROR(err, SD_EBOUND,
                        "step %llu: dt = %g is above the stability limit "
                        "2/lambda_max = %.4g (margin dt*lambda_max/2 = %.3f "
                        ">= 1): the integration would be unstable; use a "
                        "smaller dt",
                        (unsigned long long)s->step, p->dt,
                        2.0 / stab->lambda_max, stab->margin);
    if (ctl->log != NULL && stab->margin > 0.9)
        fprintf(ctl->log,
                "softdisk run: warning: stability margin %.3f > 0.9: dt = %g "
                "is close to or above the limit 2/lambda_max = %.3g\n",
                stab->margin, p->dt, 2.0 / stab->lambda_max);
    return SD_OK;
}

/* The Hessian changes under flow: the margin at every scheduled
 * checkpoint, before writing it, on a fresh pair list (a function of the
 * positions alone), so a resumed run makes the same decisions at the
 * same steps. */
static enum sd_status check_margin(const struct sd_params *p,
                                   const struct sd_state *s, uint64_t n,
                                   struct sd_error *err)
{
    struct sd_stability now;
    enum sd_status st = stability_now(s, p->dt, 300, &now, err);
    if (st != SD_OK)
        return st;
    if (now.margin >= 1.0)
        SD_RETURN_ERROR(err, SD_EBOUND,
                        "step %llu: the stability margin "
                        "dt*lambda_max/2 rose to %.3f >= 1 "
                        "(lambda_max = %.4g): use a smaller dt "
                        "(below %.4g)",
                        (unsigned long long)n, now.margin, now.lambda_max,
                        2.0 / now.lambda_max);
    return SD_OK;
}

/* What the steps of a run share. */
struct loop {
    const struct sd_params *p;
    struct sd_state *s;
    const char *dir;
    FILE *series;
    const struct sd_run_control *ctl;
    struct sd_integrate *in;
    struct sd_drive drive;
    uint32_t *slot;               /* slot[k]: the slot of disk k */
    struct sd_corr_snapshot snap; /* snapshot buffers */
    uint64_t start, nsteps, first_avg, snap_every;
    long stagnation_row; /* series.csv offset of that row */
    double t0, last;     /* wall clock: start, last progress */
};

/* Sampled step n: its row (with the header before the first), its
 * snapshot, and the stagnation test (CSF: the system found mechanical
 * equilibrium; the final checkpoint then records series.csv without this
 * row, so a resume makes it and stops here again). *stop = 1 on
 * stagnation. */
static enum sd_status sample_step(struct loop *lp, uint64_t n,
                                  struct sd_run_result *res, int *stop,
                                  struct sd_error *err)
{
    const struct sd_params *p = lp->p;
    struct sd_state *s = lp->s;
    const uint32_t *slot = s->id != NULL ? lp->slot : NULL;
    struct sd_observe_row r;
    long row_start = ftell(lp->series);
    *stop = 0;
    if (s->id != NULL) {
        size_t q;
        for (q = 0; q < s->N; q++)
            lp->slot[s->id[q]] = (uint32_t)q;
    }
    measure(s, lp->in, &lp->drive, slot, p->reverse_every > 0.0, &r);
    if (n == lp->start && ftell(lp->series) == 0)
        write_header(lp->series, &r), row_start = ftell(lp->series);
    if (!write_row(lp->series, &r))
        SD_RETURN_ERROR(err, SD_ENONFINITE,
                        "step %llu: a measured value is not "
                        "finite; nothing written (use a smaller "
                        "dt)",
                        (unsigned long long)n);
    if (lp->snap_every > 0 && n % lp->snap_every == 0 && n >= lp->first_avg) {
        enum sd_status st = write_snapshot(lp->dir, s, lp->in, &lp->drive, slot,
                                           &lp->snap, err);
        if (st != SD_OK)
            return st;
    }
    if (lp->drive.scene->stagnates && p->stop_speed > 0.0 &&
        r.mean_speed < p->stop_speed) {
        res->stagnated = 1;
        res->stagnation_time = (double)n * p->dt;
        lp->stagnation_row = row_start;
        *stop = 1;
    }
    return SD_OK;
}

/* Whole lines every progress_every s (logs, runs side by side), or one
 * terminal line rewritten every 0.5 s; step n has just been made. */
static void show_progress(struct loop *lp, uint64_t n)
{
    sd_run_progress(lp->ctl, lp->dir, n + 1, lp->nsteps, lp->start, lp->t0,
                    &lp->last);
}

/* The buffers of the loop: the integrator, the label slots, the snapshot
 * folder and buffers. */
static enum sd_status loop_alloc(struct loop *lp, struct sd_error *err)
{
    const struct sd_params *p = lp->p;
    struct sd_state *s = lp->s;
    enum sd_integrator method;
    enum sd_status st = sd_integrate_parse(p->integrator, &method, err);
    if (st != SD_OK)
        return st;
    lp->in = sd_integrate_alloc(s, method, p->dt, p->skin, err);
    if (lp->in == NULL)
        return err ? err->code : SD_ENOMEM;
    lp->in->max_overlap = p->max_overlap;
    lp->in->reorder_every = (unsigned)p->reorder_every;
    lp->slot = malloc((s->N ? s->N : 1) * sizeof *lp->slot);
    if (lp->slot == NULL)
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for the labels of %zu disks",
                        s->N);
    if (lp->snap_every > 0) {
        char folder[SD_PATH_MAX];
        struct stat sb;
        path_in(folder, sizeof folder, lp->dir, SD_CORR_SNAPSHOT_DIR);
        if (stat(folder, &sb) != 0 && mkdir(folder, 0777) != 0)
            SD_RETURN_ERROR(err, SD_EIO, "cannot create %s: %s", folder,
                            strerror(errno));
        return sd_corr_snapshot_init(&lp->snap, s->N, err);
    }
    return SD_OK;
}

/* Steps start to the end (or a stop, a checkpoint request, stagnation);
 * then the final state and checkpoint. */
static enum sd_status steps(struct loop *lp, struct sd_checkpoint_meta *meta,
                            uint64_t krev, uint64_t next_rev,
                            struct sd_run_result *res, struct sd_error *err)
{
    const struct sd_params *p = lp->p;
    const struct sd_run_control *ctl = lp->ctl;
    struct sd_state *s = lp->s;
    char ckpt[SD_PATH_MAX], final[SD_PATH_MAX];
    enum sd_status st;
    uint64_t n;
    int stop = 0;
    path_in(ckpt, sizeof ckpt, lp->dir, "checkpoint.bin");
    path_in(final, sizeof final, lp->dir, "final.xyz");
    for (n = lp->start;; n++) {
        const int sample = n % p->sample_every == 0;
        const int scheduled = n != lp->start && p->checkpoint_every > 0 &&
                              n % p->checkpoint_every == 0;
        const int asked =
            (ctl->stop != NULL && *ctl->stop) || n == ctl->stop_at;
        SD_ASSERT(s->step == n);
        if (scheduled && (st = check_margin(p, s, n, err)) != SD_OK)
            return st;
        if (n != lp->start && (scheduled || asked)) {
            /* The checkpoint records how much of series.csv belongs to the
             * steps before n, so a resume can cut what came after. */
            meta->finished = 0;
            st = series_sync(lp->series, lp->dir, &meta->series_bytes, err);
            if (st == SD_OK)
                st = write_checkpoint(lp->dir, ckpt, s, meta, err);
            if (st != SD_OK)
                return st;
            if (asked) {
                res->step = n;
                return SD_CONTINUE;
            }
        }
        /* Reversal k: step n_k and every step after it run at the flipped
         * rate (its row shows the new sign; the strain turns back from
         * step n_k + 1 on). */
        if (n == next_rev) {
            uint64_t after;
            lp->drive.gdot = -lp->drive.gdot;
            krev++;
            after = sd_reversal_step(p->reverse_every, p->gdot, p->dt, krev);
            SD_ASSERT(after > next_rev);
            next_rev = after;
        }
        st = sd_integrate_forces(lp->in, s, &lp->drive,
                                 sample ? (unsigned)SD_FORCE_ALL : 0u, err);
        if (st == SD_OK && sample)
            st = sample_step(lp, n, res, &stop, err);
        if (st != SD_OK)
            return st;
        if ((sample && stop) || n == lp->nsteps)
            break;
        st = sd_integrate_advance(lp->in, s, &lp->drive, err);
        if (st != SD_OK)
            return st;
        show_progress(lp, n);
    }
    if (ctl->progress && ctl->log != NULL)
        fprintf(ctl->log, "\r%5.1f%%  step %llu/%llu  done in %.1f s%20s\n",
                100.0, (unsigned long long)lp->nsteps,
                (unsigned long long)lp->nsteps, sd_run_seconds() - lp->t0, "");
    st = series_sync(lp->series, lp->dir, &meta->series_bytes, err);
    /* A stagnated run's checkpoint leaves its last row out (a resume makes
     * it again and stops there); a finished one is final. */
    meta->finished = !res->stagnated;
    if (res->stagnated)
        meta->series_bytes = (uint64_t)lp->stagnation_row;
    if (st == SD_OK)
        st = sd_io_write_xyz(final, s, err);
    if (st == SD_OK)
        st = write_checkpoint(lp->dir, ckpt, s, meta, err);
    res->step = s->step;
    return st;
}

static enum sd_status loop(const struct sd_params *p, struct sd_state *s,
                           const char *dir, FILE *series, double lambda0,
                           const struct sd_run_control *ctl,
                           struct sd_run_result *res, struct sd_error *err)
{
    struct loop lp;
    struct sd_stability stab;
    struct sd_checkpoint_meta meta;
    uint64_t krev, next_rev;
    enum sd_status st;
    memset(&lp, 0, sizeof lp);
    lp.p = p;
    lp.s = s;
    lp.dir = dir;
    lp.series = series;
    lp.ctl = ctl;
    lp.start = s->step;
    lp.nsteps = sd_params_steps(p);
    lp.first_avg = sd_params_transient_steps(p);
    lp.snap_every = sd_params_snapshot_steps(p);
    lp.t0 = lp.last = sd_run_seconds();
    meta.params_hash = sd_params_hash(p);
    meta.version = SD_CHECKPOINT_VERSION;
    st = describe_state(s, res, err);
    if (st != SD_OK)
        return st;
    res->steps = lp.nsteps;
    st = make_drive(p, s, lp.start, &lp.drive, &krev, &next_rev, err);
    if (st == SD_OK)
        st = loop_alloc(&lp, err);
    if (st == SD_OK)
        st = start_stability(p, s, lambda0, ctl, &stab, res, err);
    if (st == SD_OK) {
        meta.lambda_max = stab.lambda_max;
        st = steps(&lp, &meta, krev, next_rev, res, err);
    }
    free(lp.slot);
    sd_corr_snapshot_free(&lp.snap);
    sd_integrate_free(lp.in);
    return st;
}

/* Refuse an existing folder without force (before anything is read). */
static enum sd_status check_dir(const char *dir, int force,
                                struct sd_error *err)
{
    struct stat sb;
    if (stat(dir, &sb) != 0)
        return SD_OK;
    if (!S_ISDIR(sb.st_mode))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "out = %s exists and is not a "
                        "folder",
                        dir);
    if (!force)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "run folder %s exists: use --force to replace it or "
                        "--resume to continue it",
                        dir);
    return SD_OK;
}

/* Remove the files PREFIX* of an old run in folder (snapshots step-*,
 * displacement fields sub-*) and the folder, so a replaced run keeps none
 * of them. */
static void remove_files(const char *folder, const char *prefix)
{
    DIR *d = opendir(folder);
    struct dirent *e;
    char path[SD_PATH_JOIN_MAX];
    if (d == NULL)
        return;
    while ((e = readdir(d)) != NULL)
        if (strncmp(e->d_name, prefix, strlen(prefix)) == 0) {
            snprintf(path, sizeof path, "%s/%s", folder, e->d_name);
            remove(path);
        }
    closedir(d);
    rmdir(folder);
}

/* Make the folder, or remove the run files of an old run in it (after the
 * starting state was read, which may come from that folder). */
static enum sd_status prepare_dir(const char *dir, struct sd_error *err)
{
    struct stat sb;
    size_t k;
    char path[SD_PATH_MAX];
    if (stat(dir, &sb) == 0) {
        for (k = 0; k < sizeof run_files / sizeof run_files[0]; k++) {
            path_in(path, sizeof path, dir, run_files[k]);
            remove(path);
        }
        path_in(path, sizeof path, dir, SD_CORR_SNAPSHOT_DIR);
        remove_files(path, "step-");
        /* The displacement fields of a quasi-static run. */
        path_in(path, sizeof path, dir, "fields");
        remove_files(path, "sub-");
        return SD_OK;
    }
    if (mkdir(dir, 0777) != 0)
        SD_RETURN_ERROR(err, SD_EIO, "cannot create run folder %s: %s", dir,
                        strerror(errno));
    return SD_OK;
}

/* Remove temporary files a killed run left behind (NAME.tmp.XXXXXX): they
 * were never renamed into place, so they hold nothing a resume needs. */
static void clean_folder(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    char path[SD_PATH_JOIN_MAX];
    if (d == NULL)
        return;
    while ((e = readdir(d)) != NULL)
        if (strstr(e->d_name, ".tmp.") != NULL) {
            snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
            remove(path);
        }
    closedir(d);
}

/* The run folder and its snapshots folder. */
static void clean_temporaries(const char *dir)
{
    char folder[SD_PATH_MAX];
    clean_folder(dir);
    path_in(folder, sizeof folder, dir, SD_CORR_SNAPSHOT_DIR);
    clean_folder(folder);
}

static enum sd_status write_params(const char *dir, const struct sd_params *p,
                                   struct sd_error *err)
{
    struct sd_io_atomic a;
    char path[SD_PATH_MAX];
    enum sd_status st;
    path_in(path, sizeof path, dir, "params.ini");
    st = sd_io_atomic_open(&a, path, err);
    if (st != SD_OK)
        return st;
    sd_params_print(p, SD_PARAMS_RUN, a.fp);
    return sd_io_atomic_commit(&a, err);
}

static enum sd_status initial_state_(const struct sd_params *p,
                                     struct sd_state **out, FILE *log,
                                     struct sd_error *err);

enum sd_status sd_run_initial_state(const struct sd_params *p,
                                    struct sd_state **out, FILE *log,
                                    struct sd_error *err)
{
    enum sd_status st;
    *out = NULL;
    st = initial_state_(p, out, log, err);
    if (st != SD_OK) {
        sd_state_free(*out);
        *out = NULL;
    }
    return st;
}

/* The potential of the parameters against the init file's header:
 * equal, or the header names none. */
static enum sd_status check_init_potential(const struct sd_params *p,
                                           enum sd_potential pot,
                                           const char *source,
                                           struct sd_error *err)
{
    int file_pot;
    enum sd_status st = sd_io_xyz_potential(p->init, &file_pot, err);
    if (st != SD_OK)
        return sd_error_prefix(err, "init");
    if (file_pot < 0 || file_pot == (int)pot)
        return SD_OK;
    {
        char where[SD_PATH_MAX];
        sd_params_origin(p, SD_PARAM_potential, source, where, sizeof where);
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "init = %s: its header says potential=%s, but the "
                        "scene's potential is %s (%s); remove the potential "
                        "key to run the state with its own potential, or "
                        "give a state file made with %s",
                        p->init, sd_potential_name((enum sd_potential)file_pot),
                        p->potential, where, p->potential);
    }
}

enum sd_status sd_run_resolve_init(struct sd_params *p, const char *source,
                                   struct sd_error *err)
{
    char word[64];
    int file_pot;
    enum sd_potential pot;
    enum sd_status st;
    if (p->init[0] == '\0' || p->set[SD_PARAM_potential]) {
        if (p->init[0] == '\0')
            return SD_OK;
        st = sd_potential_parse(p->potential, &pot, err);
        return st == SD_OK ? check_init_potential(p, pot, source, err) : st;
    }
    st = sd_io_xyz_potential(p->init, &file_pot, err);
    if (st != SD_OK)
        return sd_error_prefix(err, "init");
    if (file_pot < 0)
        return SD_OK;
    snprintf(word, sizeof word, "potential=%s",
             sd_potential_name((enum sd_potential)file_pot));
    return sd_params_set_derived(p, word, err);
}

static enum sd_status initial_state_(const struct sd_params *p,
                                     struct sd_state **out, FILE *log,
                                     struct sd_error *err)
{
    enum sd_potential pot;
    const struct sd_scene *sc = sd_scene_find(p->scene, err);
    enum sd_status st =
        sc != NULL ? sd_potential_parse(p->potential, &pot, err) : SD_EINVAL;
    if (st != SD_OK)
        return st;
    if (p->init[0] != '\0') {
        /* A state keeps the potential it was made with: a different one
         * would give other forces and pressures without a word. */
        st = check_init_potential(p, pot, "the parameters", err);
        if (st != SD_OK)
            return st;
        st = sd_io_read_xyz(p->init, (int)pot, out, err);
        if (st != SD_OK)
            return sd_error_prefix(err, "init");
        SD_ASSERT((*out)->potential == pot);
    } else {
        struct sd_packing_params pp;
        struct sd_packing_report rep;
        sd_packing_defaults(&pp);
        pp.N = (size_t)p->n;
        pp.phi = p->phi;
        pp.potential = pot;
        pp.seed = p->seed;
        pp.ftol = p->ftol;
        st = sd_packing_make(&pp, out, &rep, NULL, err);
        if (st != SD_OK)
            return sd_error_prefix(err, "fresh packing");
        if (log != NULL)
            fprintf(log,
                    "softdisk run: fresh packing: N = %zu, phi = %g, p0 = "
                    "%.6g, z = %.4f, %llu FIRE iterations\n",
                    pp.N, pp.phi, rep.p0, rep.z_no_rattlers,
                    (unsigned long long)rep.iterations);
    }
    (*out)->step = 0;
    (*out)->dt = p->dt;
    if (sc->box_rate != NULL || sc->protocol == SD_PROTOCOL_AQS) {
        /* Simple shear in a Lees–Edwards box; the strain and offset of an
         * init file are kept (a fresh packing has zero). */
        (*out)->box.lees_edwards = 1;
        return SD_OK;
    }
    /* SRF: a periodic box, and quenched directions: those of the state
     * file, else drawn from the seed (stream SD_RNG_DIRECTIONS). */
    if ((*out)->box.offset != 0.0)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "init: scene %s needs a periodic box, the state has "
                        "a Lees-Edwards offset %.17g",
                        p->scene, (*out)->box.offset);
    (*out)->box.lees_edwards = 0;
    (*out)->box.gamma = 0.0;
    if (sc->directions && (*out)->nx == NULL) {
        gsl_rng *r = sd_rng_alloc(p->seed, SD_RNG_DIRECTIONS, err);
        (*out)->nx = malloc((*out)->N * sizeof *(*out)->nx);
        (*out)->ny = malloc((*out)->N * sizeof *(*out)->ny);
        if (r == NULL || (*out)->nx == NULL || (*out)->ny == NULL) {
            gsl_rng_free(r);
            SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for directions");
        }
        st = sd_rng_directions(r, (*out)->N, (*out)->nx, (*out)->ny, err);
        gsl_rng_free(r);
        if (st != SD_OK)
            return st;
    }
    return SD_OK;
}

enum sd_status sd_run_start(const struct sd_params *p,
                            const struct sd_run_control *ctl,
                            struct sd_run_result *res, struct sd_error *err)
{
    struct sd_state *s = NULL;
    FILE *series = NULL;
    char path[SD_PATH_MAX];
    enum sd_status st;
    memset(res, 0, sizeof *res);
    snprintf(res->dir, sizeof res->dir, "%s", p->out);
    st = check_length(p, err);
    if (st == SD_OK)
        st = check_dir(p->out, ctl->force, err);
    if (st != SD_OK)
        return st;
    st = sd_run_initial_state(p, &s, ctl->verbose ? ctl->log : NULL, err);
    if (st == SD_OK)
        st = prepare_dir(p->out, err);
    if (st == SD_OK)
        st = write_params(p->out, p, err);
    if (st != SD_OK)
        goto out;
    path_in(path, sizeof path, p->out, "initial.xyz");
    st = sd_io_write_xyz(path, s, err);
    if (st != SD_OK)
        goto out;
    if (quasistatic(p)) {
        /* Minimisations, not an integration (quasistatic_run.h). */
        st = sd_quasistatic_run_steps(p, s, p->out, ctl, res, err);
        if (st == SD_OK)
            st = describe_state(s, res, err);
        if (st == SD_OK) {
            path_in(path, sizeof path, p->out, "final.xyz");
            st = sd_io_write_xyz(path, s, err);
        }
        if (st == SD_OK)
            st = summarize(p->out, p, res, err);
        goto out;
    }
    path_in(path, sizeof path, p->out, "series.csv");
    series = fopen(path, "w");
    if (series == NULL) {
        st = sd_error_set(err, SD_EIO, __FILE__, __LINE__,
                          "cannot create %s: %s", path, strerror(errno));
        goto out;
    }
    st = loop(p, s, p->out, series, (double)NAN, ctl, res, err);
    if (fclose(series) != 0 && st == SD_OK)
        st = sd_error_set(err, SD_EIO, __FILE__, __LINE__, "cannot write %s",
                          path);
    series = NULL;
    if (st == SD_OK)
        st = summarize(p->out, p, res, err);
out:
    if (series != NULL)
        fclose(series);
    sd_state_free(s);
    return st;
}

enum sd_status sd_run_resume(const char *dir, const struct sd_run_control *ctl,
                             struct sd_run_result *res, struct sd_error *err)
{
    struct sd_params p;
    struct sd_state *s = NULL;
    struct sd_checkpoint_meta meta;
    FILE *series = NULL;
    char path[SD_PATH_MAX];
    enum sd_status st;
    memset(res, 0, sizeof *res);
    snprintf(res->dir, sizeof res->dir, "%s", dir);
    st = sd_params_init(&p, err);
    if (st != SD_OK)
        return st;
    path_in(path, sizeof path, dir, "params.ini");
    st = sd_params_read_file(&p, path, err);
    if (st == SD_OK)
        st = sd_params_validate(&p, SD_PARAMS_RESUME, path, err);
    if (st == SD_OK)
        st = check_length(&p, err);
    if (st == SD_OK && quasistatic(&p))
        st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                          "%s: scene %s is quasi-static and writes no "
                          "checkpoint; run it again with --force",
                          dir, p.scene);
    if (st != SD_OK)
        goto out;
    /* The folder given now is the run folder, wherever it was made. */
    free(p.out);
    p.out = malloc(strlen(dir) + 1);
    if (p.out == NULL) {
        st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__, "no memory");
        goto out;
    }
    strcpy(p.out, dir);
    clean_temporaries(dir);
    path_in(path, sizeof path, dir, "checkpoint.bin");
    st = sd_checkpoint_read(path, &s, &meta, err);
    if (st != SD_OK) {
        /* A damaged checkpoint is refused, and the previous good one used;
         * so is a missing one (a kill between the two renames). */
        char prev[SD_PATH_MAX];
        struct sd_error e2;
        path_in(prev, sizeof prev, dir, "checkpoint.prev.bin");
        if (sd_checkpoint_read(prev, &s, &meta, &e2) == SD_OK) {
            if (ctl->log != NULL)
                fprintf(ctl->log,
                        "softdisk run: %s; resuming from the previous "
                        "checkpoint %s (step %llu)\n",
                        err->msg, prev, (unsigned long long)s->step);
            sd_error_clear(err);
            st = SD_OK;
        } else if (st == SD_EIO) {
            sd_error_prefix(err, "no checkpoint to resume from (the run "
                                 "stopped before its first one; start it "
                                 "again with --force)");
        }
    }
    if (st != SD_OK)
        goto out;
    if (meta.params_hash != sd_checkpoint_params_hash(&meta, &p)) {
        st = sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                          "%s does not belong to %s/params.ini (parameters "
                          "changed since it was written)",
                          path, dir);
        goto out;
    }
    path_in(path, sizeof path, dir, "series.csv");
    /* Cut the rows written after the checkpoint; they are made again. */
    if (truncate(path, (off_t)meta.series_bytes) != 0) {
        st = sd_error_set(
            err, SD_EIO, __FILE__, __LINE__, "cannot cut %s to %llu bytes: %s",
            path, (unsigned long long)meta.series_bytes, strerror(errno));
        goto out;
    }
    series = fopen(path, "a");
    if (series == NULL) {
        st = sd_error_set(err, SD_EIO, __FILE__, __LINE__, "cannot open %s: %s",
                          path, strerror(errno));
        goto out;
    }
    if (ctl->log != NULL && ctl->verbose)
        fprintf(ctl->log, "softdisk run: resuming %s at step %llu of %llu\n",
                dir, (unsigned long long)s->step,
                (unsigned long long)sd_params_steps(&p));
    if (meta.finished) {
        /* Finished already: nothing to integrate; redo the summary. */
        res->lambda_max = meta.lambda_max;
        res->margin = 0.5 * p.dt * meta.lambda_max;
        res->steps = sd_params_steps(&p);
        res->step = s->step;
        st = describe_state(s, res, err);
    } else {
        st = loop(&p, s, dir, series, meta.lambda_max, ctl, res, err);
    }
    if (fclose(series) != 0 && st == SD_OK)
        st = sd_error_set(err, SD_EIO, __FILE__, __LINE__, "cannot write %s",
                          path);
    series = NULL;
    if (st == SD_OK)
        st = summarize(dir, &p, res, err);
out:
    if (series != NULL)
        fclose(series);
    sd_state_free(s);
    sd_params_free(&p);
    return st;
}
