/* softdisk fc-sweep: f_c of SRF-CSF by a quasi-static sweep in f. */
#include "softdisk/sweep.h"

#include "softdisk/integrate.h"
#include "softdisk/io.h"
#include "softdisk/packing.h"
#include "softdisk/rng.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* Parse a comma-separated list of whole numbers; empty gives `fallback`. */
static enum sd_status parse_list(const char *text, uint64_t fallback,
                                 const char *key, uint64_t *out, size_t *n,
                                 struct sd_error *err)
{
    const char *p = text;
    *n = 0;
    if (*p == '\0') {
        out[(*n)++] = fallback;
        return SD_OK;
    }
    while (*p) {
        char *end = NULL;
        unsigned long long u;
        if (*p < '0' || *p > '9')
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "%s = '%s' is not a comma-separated list of "
                            "whole numbers",
                            key, text);
        u = strtoull(p, &end, 10);
        if (*n == SD_SWEEP_MAX)
            SD_RETURN_ERROR(err, SD_EINVAL, "%s: more than %d values", key,
                            SD_SWEEP_MAX);
        out[(*n)++] = (uint64_t)u;
        p = end;
        if (*p == ',')
            p++;
        else if (*p != '\0')
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "%s = '%s' is not a comma-separated list of "
                            "whole numbers",
                            key, text);
    }
    return SD_OK;
}

/* One CSF relaxation at f from s (changed in place): stagnated or not
 * within the time limit; the time it took and the last mean speed. */
static enum sd_status relax(const struct sd_params *p, struct sd_state *s,
                            double f, int *stagnated, double *t,
                            double *speed, struct sd_error *err)
{
    struct sd_drive d;
    struct sd_integrate *in;
    enum sd_integrator method;
    enum sd_status st = sd_integrate_parse(p->integrator, &method, err);
    const uint64_t limit = (uint64_t)ceil(p->time / p->dt - 1e-9);
    uint64_t n;
    if (st != SD_OK)
        return st;
    memset(&d, 0, sizeof d);
    d.scene = SD_SCENE_SRF_CSF;
    d.f = f;
    d.nx = s->nx;
    d.ny = s->ny;
    in = sd_integrate_alloc(s, method, p->dt, p->skin, err);
    if (in == NULL)
        return err ? err->code : SD_ENOMEM;
    in->max_overlap = p->max_overlap;
    *stagnated = 0;
    s->step = 0;
    for (n = 0;; n++) {
        st = sd_integrate_forces(in, s, &d, 0u, err);
        if (st != SD_OK)
            break;
        if (n % p->sample_every == 0) {
            double v = 0.0;
            size_t i;
            for (i = 0; i < s->N; i++)
                v += sqrt(in->k1x[i] * in->k1x[i] + in->k1y[i] * in->k1y[i]);
            *speed = v / (double)s->N;
            *t = (double)n * p->dt;
            if (*speed < p->stop_speed) {
                *stagnated = 1;
                break;
            }
        }
        if (n >= limit)
            break;
        st = sd_integrate_advance(in, s, &d, err);
        if (st != SD_OK)
            break;
    }
    sd_integrate_free(in);
    return st;
}

/* A packing of size N and its directions from one seed. */
static enum sd_status start_state(const struct sd_params *p, size_t N,
                                  uint64_t seed, struct sd_state **out,
                                  struct sd_error *err)
{
    struct sd_packing_params pp;
    struct sd_packing_report rep;
    enum sd_status st;
    gsl_rng *r;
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

enum sd_status sd_sweep_run(const struct sd_params *p,
                            const struct sd_run_control *ctl,
                            struct sd_sweep_result *res, struct sd_error *err)
{
    uint64_t ns[SD_SWEEP_MAX], seeds[SD_SWEEP_MAX];
    size_t nn, nseed, a, b;
    char path[4200];
    struct sd_io_atomic csv, sum;
    struct stat sb;
    enum sd_status st;
    memset(res, 0, sizeof *res);
    if (strcmp(p->scene, "srf-csf") != 0 || !(p->stop_speed > 0.0) ||
        !(p->time > 0.0))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "fc-sweep needs scene = srf-csf, stop_speed > 0 (the "
                        "stagnation test) and time > 0 (the limit per f); "
                        "got scene = %s, stop_speed = %g, time = %g",
                        p->scene, p->stop_speed, p->time);
    st = parse_list(p->ns, p->n, "ns", ns, &nn, err);
    if (st == SD_OK)
        st = parse_list(p->seeds, p->seed, "seeds", seeds, &nseed, err);
    if (st != SD_OK)
        return st;
    if (nn * nseed > SD_SWEEP_MAX)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "fc-sweep: %zu sizes x %zu seeds exceed %d runs", nn,
                        nseed, SD_SWEEP_MAX);
    if (stat(p->out, &sb) == 0 && !ctl->force)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "folder %s exists: use --force to replace its sweep",
                        p->out);
    if (stat(p->out, &sb) != 0 && mkdir(p->out, 0777) != 0)
        SD_RETURN_ERROR(err, SD_EIO, "cannot create %s: %s", p->out,
                        strerror(errno));
    snprintf(path, sizeof path, "%s/sweep.csv", p->out);
    st = sd_io_atomic_open(&csv, path, err);
    if (st != SD_OK)
        return st;
    fprintf(csv.fp, "N,seed,f[eps/r0],f_over_p0,stagnated,t[t0],"
                    "mean_speed[r0/t0]\n");
    for (a = 0; a < nn && st == SD_OK; a++)
        for (b = 0; b < nseed && st == SD_OK; b++) {
            struct sd_state *s = NULL, *keep = NULL;
            const size_t N = (size_t)ns[a];
            double f = p->f_start > 0.0 ? p->f_start : p->df;
            double last = 0.0, t = 0.0, speed = 0.0;
            int stag = 0, doubling = p->bracket != 0;
            size_t k = res->n;
            st = start_state(p, N, seeds[b], &s, err);
            if (st == SD_OK) {
                keep = sd_state_alloc(N);
                if (keep == NULL)
                    st = SD_ENOMEM;
            }
            while (st == SD_OK) {
                st = sd_state_copy(keep, s, err);
                if (st == SD_OK)
                    st = relax(p, s, f, &stag, &t, &speed, err);
                if (st != SD_OK)
                    break;
                res->runs++;
                fprintf(csv.fp, "%zu,%llu,%.17g,%.17g,%d,%.17g,%.17g\n", N,
                        (unsigned long long)seeds[b], f, f / s->p0, stag, t,
                        speed);
                if (ctl->log != NULL && ctl->verbose)
                    fprintf(ctl->log,
                            "fc-sweep: N %zu seed %llu f %.6g (f/p0 %.4g): "
                            "%s at t = %g\n",
                            N, (unsigned long long)seeds[b], f, f / s->p0,
                            stag ? "stagnated" : "flows", t);
                if (stag) {
                    last = f;
                    f = doubling ? 2.0 * f : f + p->df;
                    continue;
                }
                if (doubling && f > last + p->df) {
                    /* Bracketed: back to the state that stagnated at
                     * `last`, and on by df. */
                    doubling = 0;
                    st = sd_state_copy(s, keep, err);
                    f = last + p->df;
                    continue;
                }
                break;
            }
            if (st == SD_OK) {
                res->N[k] = N;
                res->seed[k] = seeds[b];
                res->p0[k] = s->p0;
                res->fc[k] = last;
                res->f_flow[k] = f;
                res->n++;
            }
            sd_state_free(s);
            sd_state_free(keep);
        }
    if (st != SD_OK) {
        sd_io_atomic_abort(&csv);
        return st;
    }
    st = sd_io_atomic_commit(&csv, err);
    if (st != SD_OK)
        return st;
    /* f_c(N): mean and standard error over seeds, then the fit. */
    snprintf(path, sizeof path, "%s/summary.txt", p->out);
    st = sd_io_atomic_open(&sum, path, err);
    if (st != SD_OK)
        return st;
    fprintf(sum.fp, "# softdisk fc-sweep: f_c = the largest f that "
                    "stagnates (mean speed < %g r0/t0 within %g t0), df = "
                    "%g, phi = %g, %s\n"
                    "# N seed f_c[eps/r0] f_c_over_p0 p0[eps/r0^2]\n",
            p->stop_speed, p->time, p->df, p->phi, p->potential);
    for (a = 0; a < res->n; a++)
        fprintf(sum.fp, "fc %zu %llu %.10g %.6g %.10g\n", res->N[a],
                (unsigned long long)res->seed[a], res->fc[a],
                res->fc[a] / res->p0[a], res->p0[a]);
    {
        double x[SD_SWEEP_MAX], y[SD_SWEEP_MAX], e[SD_SWEEP_MAX];
        size_t m = 0;
        for (a = 0; a < nn; a++) {
            double mean = 0.0, q = 0.0;
            size_t c = 0;
            for (b = 0; b < res->n; b++)
                if (res->N[b] == ns[a]) {
                    mean += res->fc[b];
                    c++;
                }
            mean /= (double)c;
            for (b = 0; b < res->n; b++)
                if (res->N[b] == ns[a])
                    q += (res->fc[b] - mean) * (res->fc[b] - mean);
            /* One seed: the resolution df/2 stands for the error. */
            e[m] = c > 1 ? sqrt(q / (double)(c - 1) / (double)c)
                         : 0.5 * p->df;
            if (!(e[m] > 0.0))
                e[m] = 0.5 * p->df;
            x[m] = (double)ns[a];
            y[m] = mean;
            fprintf(sum.fp, "fc_mean %llu %.10g +- %.3g (%zu seeds)\n",
                    (unsigned long long)ns[a], mean, e[m], c);
            m++;
        }
        if (m >= 4) {
            struct sd_error ferr;
            res->fit_ok =
                sd_fit_offset_power(x, y, e, m, 1.0, &res->fit, &ferr) ==
                SD_OK;
            if (res->fit_ok)
                fprintf(sum.fp,
                        "fit f_c(N) = f_inf + a N^-b: f_inf %.6g +- %.2g, a "
                        "%.4g +- %.2g, b %.4g +- %.2g, chi2/dof %.3g\n",
                        res->fit.xc, res->fit.xc_err, res->fit.A,
                        res->fit.A_err, res->fit.beta, res->fit.beta_err,
                        res->fit.chi2 / (double)res->fit.dof);
            else
                fprintf(sum.fp, "fit failed: %s\n", ferr.msg);
        } else {
            fprintf(sum.fp, "# no f_c(N) fit: %zu size(s), the fit needs 4\n",
                    m);
        }
    }
    return sd_io_atomic_commit(&sum, err);
}
