/* The run loop: scene, series, checkpoints, summary (docs/run.md). */
#include "softdisk/run.h"

#include "softdisk/checkpoint.h"
#include "softdisk/integrate.h"
#include "softdisk/io.h"
#include "softdisk/packing.h"
#include "softdisk/stability.h"
#include "softdisk/stats.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

/* The files of a run folder. */
static const char *const run_files[] = {"params.ini",     "initial.xyz",
                                        "series.csv",     "checkpoint.bin",
                                        "final.xyz",      "summary.txt"};

#define NCOL 17
static const char *const columns[NCOL] = {
    "step", "t[t0]", "strain", "sigma[eps/r0^2]", "pressure[eps/r0^2]",
    "pxx_c[eps/r0^2]", "pyy_c[eps/r0^2]", "pxy_c[eps/r0^2]",
    "pxx_v[eps/r0^2]", "pyy_v[eps/r0^2]", "pxy_v[eps/r0^2]",
    "energy_per_disk[eps]", "z", "mean_speed[r0/t0]",
    "rms_nonaffine_speed[r0/t0]", "mean_vx[r0/t0]", "mean_y[r0]"};

static void path_in(char *buf, size_t len, const char *dir, const char *name)
{
    snprintf(buf, len, "%s/%s", dir, name);
}

static uint64_t count_steps(double length, double per_step)
{
    double q = length / per_step;
    double r = floor(q + 0.5);
    /* A length that is a whole number of steps up to rounding is that
     * number; otherwise the run covers at least the length. */
    if (fabs(q - r) <= 1e-9 * (q > 1.0 ? q : 1.0))
        return (uint64_t)r;
    return (uint64_t)ceil(q);
}

uint64_t sd_run_steps(const struct sd_params *p)
{
    if (p->steps > 0)
        return p->steps;
    if (p->strain > 0.0)
        return count_steps(p->strain, fabs(p->gdot) * p->dt);
    return count_steps(p->time, p->dt);
}

uint64_t sd_run_transient_steps(const struct sd_params *p)
{
    if (p->transient <= 0.0)
        return 0;
    if (p->steps > 0)
        return (uint64_t)ceil(p->transient);
    if (p->strain > 0.0)
        return count_steps(p->transient, fabs(p->gdot) * p->dt);
    return count_steps(p->transient, p->dt);
}

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* One row of series.csv from the forces and k1 of step n (SPEC §5):
 * delta v_i = v_i - gdot y_i x = D F_i exactly. Returns 0 if a value is not
 * finite (nothing is written then). */
static int write_row(FILE *fp, const struct sd_state *s,
                     const struct sd_integrate *in, double gdot)
{
    const struct sd_forces *f = in->f1;
    const size_t N = s->N;
    const double inv_area = 1.0 / (s->box.L * s->box.L);
    double vxx = 0.0, vyy = 0.0, vxy = 0.0, speed = 0.0, dv2 = 0.0;
    double mvx = 0.0, my = 0.0, v[NCOL];
    size_t i, k;
    (void)gdot;
    for (i = 0; i < N; i++) {
        const double dvx = f->fx[i], dvy = f->fy[i];
        const double vx = in->k1x[i], vy = in->k1y[i];
        vxx += dvx * dvx;
        vyy += dvy * dvy;
        vxy += dvx * dvy;
        dv2 += dvx * dvx + dvy * dvy;
        speed += sqrt(vx * vx + vy * vy);
        mvx += vx;
        my += s->y[i];
    }
    v[0] = (double)s->step;
    v[1] = (double)s->step * s->dt;
    v[2] = s->box.gamma;
    v[5] = f->pxx;
    v[6] = f->pyy;
    v[7] = f->pxy;
    v[8] = vxx * inv_area;
    v[9] = vyy * inv_area;
    v[10] = vxy * inv_area;
    v[3] = -(v[7] + v[10]);
    v[4] = 0.5 * ((v[5] + v[8]) + (v[6] + v[9]));
    v[11] = f->energy / (double)N;
    v[12] = 2.0 * (double)f->contacts / (double)N;
    v[13] = speed / (double)N;
    v[14] = sqrt(dv2 / (double)N);
    v[15] = mvx / (double)N;
    v[16] = my / (double)N;
    for (k = 0; k < NCOL; k++)
        if (!isfinite(v[k]))
            return 0;
    fprintf(fp, "%llu", (unsigned long long)s->step);
    for (k = 1; k < NCOL; k++)
        fprintf(fp, ",%.17g", v[k]);
    fputc('\n', fp);
    return 1;
}

/* Time averages of series.csv rows with step >= t0 into summary.txt. */
static enum sd_status summarize(const char *dir, uint64_t first,
                                const struct sd_run_result *res0,
                                struct sd_run_result *res,
                                struct sd_error *err)
{
    static const int want[] = {3, 4, 11, 12, 13, 14};
    static const char *units[] = {"eps/r0^2", "eps/r0^2", "eps", "-",
                                  "r0/t0",    "r0/t0"};
    enum { NW = 6 };
    char path[4200], *line = NULL;
    size_t cap = 0, n = 0, alloc = 0, q;
    double *col[NW] = {NULL};
    FILE *fp;
    struct sd_io_atomic a;
    enum sd_status st = SD_OK;
    path_in(path, sizeof path, dir, "series.csv");
    fp = fopen(path, "r");
    if (fp == NULL)
        SD_RETURN_ERROR(err, SD_EIO, "cannot open %s: %s", path,
                        strerror(errno));
    while (getline(&line, &cap, fp) >= 0) {
        double v[NCOL];
        char *p = line, *end;
        int k;
        if (line[0] < '0' || line[0] > '9')
            continue;
        for (k = 0; k < NCOL; k++) {
            v[k] = strtod(p, &end);
            p = end + (*end == ',');
        }
        if ((uint64_t)v[0] < first)
            continue;
        if (n == alloc) {
            alloc = alloc ? 2 * alloc : 1024;
            for (q = 0; q < NW; q++) {
                double *c = realloc(col[q], alloc * sizeof *c);
                if (c == NULL) {
                    st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                                      "no memory for the summary");
                    goto out;
                }
                col[q] = c;
            }
        }
        for (q = 0; q < NW; q++)
            col[q][n] = v[want[q]];
        n++;
    }
    *res = *res0;
    res->samples = n;
    st = sd_io_atomic_open(&a, (path_in(path, sizeof path, dir,
                                        "summary.txt"),
                                path),
                           err);
    if (st != SD_OK)
        goto out;
    fprintf(a.fp,
            "# softdisk run summary: time averages of series.csv rows with "
            "step >= %llu (after the transient), %zu samples;\n"
            "# errors: block-averaging standard errors of the mean "
            "(Flyvbjerg-Petersen); tau_int in samples\n"
            "# quantity mean stderr samples tau_int unit\n",
            (unsigned long long)first, n);
    for (q = 0; q < NW && n >= 2; q++) {
        struct sd_stats_block b;
        st = sd_stats_block(col[q], n, &b, err);
        if (st != SD_OK) {
            sd_io_atomic_abort(&a);
            goto out;
        }
        fprintf(a.fp, "%s %.10g %.3g %zu %.3g %s\n", columns[want[q]], b.mean,
                b.err, b.n, b.tau_int, units[q]);
        if (q == 0) {
            res->sigma = b.mean;
            res->sigma_err = b.err;
        } else if (q == 1) {
            res->pressure = b.mean;
            res->pressure_err = b.err;
        }
    }
    if (n < 2)
        fprintf(a.fp, "# fewer than 2 samples after the transient: no "
                      "averages\n");
    fprintf(a.fp, "steps %llu\nlambda_max %.6g eps/r0^2\n"
                  "stability_margin %.4f (dt lambda_max / 2; stable below 1)\n",
            (unsigned long long)res->steps, res->lambda_max, res->margin);
    st = sd_io_atomic_commit(&a, err);
out:
    fclose(fp);
    free(line);
    for (q = 0; q < NW; q++)
        free(col[q]);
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

/* The loop from the state's step to the end; s is the state at that step.
 * `fresh` is 1 when nothing was written yet at this step. */
static enum sd_status loop(const struct sd_params *p, struct sd_state *s,
                           const char *dir, FILE *series, double lambda0,
                           const struct sd_run_control *ctl,
                           struct sd_run_result *res, struct sd_error *err)
{
    struct sd_integrate *in = NULL;
    struct sd_drive drive;
    struct sd_stability stab;
    struct sd_checkpoint_meta meta;
    enum sd_integrator method;
    const uint64_t nsteps = sd_run_steps(p);
    const uint64_t start = s->step;
    char ckpt[4200], final[4200];
    double t0 = now_seconds(), last = t0;
    enum sd_status st;
    uint64_t n;
    path_in(ckpt, sizeof ckpt, dir, "checkpoint.bin");
    path_in(final, sizeof final, dir, "final.xyz");
    meta.params_hash = sd_params_hash(p);
    res->steps = nsteps;
    drive.gdot = p->gdot;
    st = sd_integrate_parse(p->integrator, &method, err);
    if (st != SD_OK)
        return st;
    in = sd_integrate_alloc(s, method, p->dt, p->skin, err);
    if (in == NULL)
        return err ? err->code : SD_ENOMEM;
    in->max_overlap = p->max_overlap;
    /* The estimate belongs to the run's starting state: a resumed run
     * carries it in the checkpoint and reports the same numbers. */
    if (isnan(lambda0)) {
        st = sd_stability_estimate(s, &in->cells->pairs, p->dt, 1000, &stab,
                                   err);
        if (st != SD_OK)
            goto out;
    } else {
        stab.lambda_max = lambda0;
        stab.margin = 0.5 * p->dt * lambda0;
    }
    meta.lambda_max = stab.lambda_max;
    res->lambda_max = stab.lambda_max;
    res->margin = stab.margin;
    if (ctl->log != NULL && ctl->verbose)
        fprintf(ctl->log,
                "softdisk run: %s, N = %zu, %s, dt = %g: lambda_max = %.4g, "
                "stability margin dt*lambda_max/2 = %.3f\n",
                p->scene, s->N, p->integrator, p->dt, stab.lambda_max,
                stab.margin);
    /* Linear stability of the starting state (SPEC §8): refuse before a
     * single row is written, since beyond it the run produces garbage that
     * need not blow up (contacts opening bound the growing mode). */
    if (stab.margin >= 1.0) {
        st = sd_error_set(err, SD_EBOUND, __FILE__, __LINE__,
                          "step %llu: dt = %g is above the stability limit "
                          "2/lambda_max = %.4g (margin dt*lambda_max/2 = %.3f "
                          ">= 1): the integration would be unstable; use a "
                          "smaller dt",
                          (unsigned long long)s->step, p->dt,
                          2.0 / stab.lambda_max, stab.margin);
        goto out;
    }
    if (ctl->log != NULL && stab.margin > 0.9)
        fprintf(ctl->log,
                "softdisk run: warning: stability margin %.3f > 0.9: dt = %g "
                "is close to or above the limit 2/lambda_max = %.3g\n",
                stab.margin, p->dt, 2.0 / stab.lambda_max);
    for (n = start;; n++) {
        const int sample = n % p->sample_every == 0;
        SD_ASSERT(s->step == n);
        if (n != start &&
            ((p->checkpoint_every > 0 && n % p->checkpoint_every == 0) ||
             (ctl->stop != NULL && *ctl->stop) || n == ctl->stop_at)) {
            /* The checkpoint records how much of series.csv belongs to the
             * steps before n, so a resume can cut what came after. */
            st = series_sync(series, dir, &meta.series_bytes, err);
            if (st == SD_OK)
                st = sd_checkpoint_write(ckpt, s, &meta, err);
            if (st != SD_OK)
                goto out;
            /* The Hessian changes under shear: check again at every
             * checkpoint (a cold, deterministic estimate, so a resumed run
             * makes the same decision). */
            {
                struct sd_stability now;
                st = sd_stability_estimate(s, &in->cells->pairs, p->dt, 300,
                                           &now, err);
                if (st != SD_OK)
                    goto out;
                if (now.margin >= 1.0) {
                    st = sd_error_set(
                        err, SD_EBOUND, __FILE__, __LINE__,
                        "step %llu: the stability margin dt*lambda_max/2 "
                        "rose to %.3f >= 1 (lambda_max = %.4g): use a smaller "
                        "dt (below %.4g)",
                        (unsigned long long)n, now.margin, now.lambda_max,
                        2.0 / now.lambda_max);
                    goto out;
                }
            }
            if ((ctl->stop != NULL && *ctl->stop) || n == ctl->stop_at) {
                res->step = n;
                st = SD_CONTINUE;
                goto out;
            }
        }
        st = sd_integrate_forces(in, s, &drive,
                                 sample ? (unsigned)SD_FORCE_ALL : 0u, err);
        if (st != SD_OK)
            goto out;
        if (sample && !write_row(series, s, in, p->gdot)) {
            st = sd_error_set(err, SD_ENONFINITE, __FILE__, __LINE__,
                              "step %llu: a measured value is not finite; "
                              "nothing written (use a smaller dt)",
                              (unsigned long long)n);
            goto out;
        }
        if (n == nsteps)
            break;
        st = sd_integrate_advance(in, s, &drive, err);
        if (st != SD_OK)
            goto out;
        if (ctl->progress && ctl->log != NULL) {
            double t = now_seconds();
            if (t - last >= 0.5) {
                double rate = (double)(n + 1 - start) / (t - t0);
                fprintf(ctl->log,
                        "\r%5.1f%%  step %llu/%llu  %.0f steps/s  ETA %.0f s ",
                        100.0 * (double)(n + 1) / (double)nsteps,
                        (unsigned long long)(n + 1),
                        (unsigned long long)nsteps, rate,
                        (double)(nsteps - n - 1) / rate);
                last = t;
            }
        }
    }
    if (ctl->progress && ctl->log != NULL)
        fprintf(ctl->log, "\r%5.1f%%  step %llu/%llu  done in %.1f s%20s\n",
                100.0, (unsigned long long)nsteps,
                (unsigned long long)nsteps, now_seconds() - t0, "");
    st = series_sync(series, dir, &meta.series_bytes, err);
    if (st == SD_OK)
        st = sd_io_write_xyz(final, s, err);
    if (st == SD_OK)
        st = sd_checkpoint_write(ckpt, s, &meta, err);
    res->step = nsteps;
out:
    sd_integrate_free(in);
    return st;
}

static enum sd_status prepare_dir(const char *dir, int force,
                                  struct sd_error *err)
{
    struct stat sb;
    size_t k;
    char path[4200];
    if (stat(dir, &sb) == 0) {
        if (!S_ISDIR(sb.st_mode))
            SD_RETURN_ERROR(err, SD_EINVAL, "out = %s exists and is not a "
                            "folder", dir);
        if (!force)
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "run folder %s exists: use --force to replace "
                            "it or --resume to continue it",
                            dir);
        for (k = 0; k < sizeof run_files / sizeof run_files[0]; k++) {
            path_in(path, sizeof path, dir, run_files[k]);
            remove(path);
        }
        return SD_OK;
    }
    if (mkdir(dir, 0777) != 0)
        SD_RETURN_ERROR(err, SD_EIO, "cannot create run folder %s: %s", dir,
                        strerror(errno));
    return SD_OK;
}

static enum sd_status write_params(const char *dir, const struct sd_params *p,
                                   struct sd_error *err)
{
    struct sd_io_atomic a;
    char path[4200];
    enum sd_status st;
    path_in(path, sizeof path, dir, "params.ini");
    st = sd_io_atomic_open(&a, path, err);
    if (st != SD_OK)
        return st;
    sd_params_print(p, a.fp);
    return sd_io_atomic_commit(&a, err);
}

/* The starting state: a file, or a fresh FIRE packing. */
static enum sd_status initial_state(const struct sd_params *p,
                                    struct sd_state **out, FILE *log,
                                    struct sd_error *err)
{
    enum sd_potential pot;
    enum sd_status st = sd_potential_parse(p->potential, &pot, err);
    if (st != SD_OK)
        return st;
    if (p->init[0] != '\0') {
        st = sd_io_read_xyz(p->init, (int)pot, out, err);
        if (st != SD_OK)
            return sd_error_prefix(err, "init");
        (*out)->potential = pot;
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
    /* A simple-shear run starts at zero strain in a Lees–Edwards box. */
    (*out)->box.lees_edwards = 1;
    (*out)->step = 0;
    (*out)->dt = p->dt;
    return SD_OK;
}

enum sd_status sd_run_start(const struct sd_params *p,
                            const struct sd_run_control *ctl,
                            struct sd_run_result *res, struct sd_error *err)
{
    struct sd_state *s = NULL;
    FILE *series = NULL;
    char path[4200];
    enum sd_status st;
    size_t k;
    memset(res, 0, sizeof *res);
    snprintf(res->dir, sizeof res->dir, "%s", p->out);
    st = prepare_dir(p->out, ctl->force, err);
    if (st != SD_OK)
        return st;
    st = write_params(p->out, p, err);
    if (st != SD_OK)
        return st;
    st = initial_state(p, &s, ctl->verbose ? ctl->log : NULL, err);
    if (st != SD_OK)
        return st;
    path_in(path, sizeof path, p->out, "initial.xyz");
    st = sd_io_write_xyz(path, s, err);
    if (st != SD_OK)
        goto out;
    path_in(path, sizeof path, p->out, "series.csv");
    series = fopen(path, "w");
    if (series == NULL) {
        st = sd_error_set(err, SD_EIO, __FILE__, __LINE__,
                          "cannot create %s: %s", path, strerror(errno));
        goto out;
    }
    fprintf(series, "%s", columns[0]);
    for (k = 1; k < NCOL; k++)
        fprintf(series, ",%s", columns[k]);
    fputc('\n', series);
    st = loop(p, s, p->out, series, (double)NAN, ctl, res, err);
    if (fclose(series) != 0 && st == SD_OK)
        st = sd_error_set(err, SD_EIO, __FILE__, __LINE__,
                          "cannot write %s", path);
    series = NULL;
    if (st == SD_OK)
        st = summarize(p->out, sd_run_transient_steps(p), res, res, err);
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
    char path[4200];
    enum sd_status st;
    memset(res, 0, sizeof *res);
    snprintf(res->dir, sizeof res->dir, "%s", dir);
    st = sd_params_init(&p, err);
    if (st != SD_OK)
        return st;
    path_in(path, sizeof path, dir, "params.ini");
    st = sd_params_read_file(&p, path, err);
    if (st == SD_OK)
        st = sd_params_validate(&p, path, err);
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
    path_in(path, sizeof path, dir, "checkpoint.bin");
    st = sd_checkpoint_read(path, &s, &meta, err);
    if (st != SD_OK)
        goto out;
    if (meta.params_hash != sd_params_hash(&p)) {
        st = sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                          "%s does not belong to %s/params.ini (parameters "
                          "changed since it was written)",
                          path, dir);
        goto out;
    }
    path_in(path, sizeof path, dir, "series.csv");
    /* Cut the rows written after the checkpoint; they are made again. */
    if (truncate(path, (off_t)meta.series_bytes) != 0) {
        st = sd_error_set(err, SD_EIO, __FILE__, __LINE__,
                          "cannot cut %s to %llu bytes: %s", path,
                          (unsigned long long)meta.series_bytes,
                          strerror(errno));
        goto out;
    }
    series = fopen(path, "a");
    if (series == NULL) {
        st = sd_error_set(err, SD_EIO, __FILE__, __LINE__,
                          "cannot open %s: %s", path, strerror(errno));
        goto out;
    }
    if (ctl->log != NULL && ctl->verbose)
        fprintf(ctl->log, "softdisk run: resuming %s at step %llu of %llu\n",
                dir, (unsigned long long)s->step,
                (unsigned long long)sd_run_steps(&p));
    if (s->step >= sd_run_steps(&p)) {
        /* Finished already: nothing to integrate; redo the summary. */
        res->lambda_max = meta.lambda_max;
        res->margin = 0.5 * p.dt * meta.lambda_max;
        res->steps = sd_run_steps(&p);
        res->step = s->step;
    } else {
        st = loop(&p, s, dir, series, meta.lambda_max, ctl, res, err);
    }
    if (fclose(series) != 0 && st == SD_OK)
        st = sd_error_set(err, SD_EIO, __FILE__, __LINE__,
                          "cannot write %s", path);
    series = NULL;
    if (st == SD_OK)
        st = summarize(dir, sd_run_transient_steps(&p), res, res, err);
out:
    if (series != NULL)
        fclose(series);
    sd_state_free(s);
    sd_params_free(&p);
    return st;
}
