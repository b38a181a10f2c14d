/* softdisk verify DIR: re-run every reference case of DIR/cases.txt and
 * print a pass/fail table (docs/reference-cases.md). */
#include "app.h"

#include "softdisk/cells.h"
#include "softdisk/compare.h"
#include "softdisk/force.h"
#include "softdisk/io.h"
#include "softdisk/observe.h"
#include "softdisk/packing.h"
#include "softdisk/run.h"
#include "softdisk/state.h"
#include "softdisk/stats.h"

#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#define LINE 4096

const char *const app_usage_verify =
    "usage: softdisk verify DIR [--cases NAME,...] [--jobs J] [--write]\n"
    "\n"
    "Re-runs every case of DIR/cases.txt (golden/reference: the format is\n"
    "docs/reference-cases.md) and prints one row per checked quantity,\n"
    "its measure, its tolerance and pass/FAIL, then 'verify: K of N cases\n"
    "pass'. Cases: forces (eval of a state file against exact values),\n"
    "dynamics (a few steps of a scene against exact values at step 0 and\n"
    "the last step), packings (FIRE p0 and z over seeds) and ensemble\n"
    "(softdisk ensemble over packings). The statistical cases run on\n"
    "seeds 1000 above the reference's, so they are a test (z against\n"
    "independent packings), not a replay. --cases runs only the named\n"
    "cases; --jobs J is passed to the ensembles; --write re-makes the\n"
    "expected files of the statistical cases from the reference seeds.\n"
    "Work files go to build/verify (or $SOFTDISK_VERIFY_TMP).\n"
    "Exit status: 0 every case passes, 1 one fails or cannot run, 2 bad\n"
    "arguments.\n";

/* The seeds of a verify run are these above the reference's. */
#define SEED_SHIFT 1000

struct verify {
    const char *dir; /* the cases' folder */
    char tmp[SD_PATH_MAX];
    const char *jobs; /* --jobs, or NULL */
    int write;        /* --write */
    size_t cases, failed;
    int case_failed;
};

/* One table row. */
static void verdict(struct verify *v, const char *name, const char *what,
                    double measured, double tol)
{
    const int ok = isfinite(measured) && measured <= tol;
    printf("| %s | %s | %.3g | %.3g | %s |\n", name, what, measured, tol,
           ok ? "pass" : "FAIL");
    if (!ok)
        v->case_failed = 1;
}

/* DIR/FILE (FILE if absolute); empty if it does not fit. */
static void path_of(char *buf, size_t len, const char *dir, const char *file)
{
    const int n = file[0] == '/' ? snprintf(buf, len, "%s", file)
                                 : snprintf(buf, len, "%s/%s", dir, file);
    if (n < 0 || (size_t)n >= len)
        buf[0] = '\0';
}

/* "name value" lines of an oracle file into names/values (the first
 * nmax); rows "step n" start a new block: only the block of step
 * @p step is read (-1: the file has no blocks). Disk lines "disk i x y fx
 * fy" or "force i fx fy" go into xy / f (N each, may be NULL). */
struct oracle {
    char name[32][64];
    double value[32];
    size_t n, disks;
    double *x, *y, *fx, *fy;
    long last_step;
};

static enum sd_status read_oracle(const char *path, long step, size_t N,
                                  struct oracle *o, struct sd_error *err)
{
    char line[LINE];
    long cur = -1;
    FILE *fp = fopen(path, "r");
    o->n = o->disks = 0;
    o->last_step = -1;
    if (fp == NULL)
        SD_RETURN_ERROR(err, SD_EIO, "cannot open %s", path);
    while (fgets(line, sizeof line, fp) != NULL) {
        char key[64];
        double a, b, c, d;
        unsigned long i;
        if (line[0] == '#' || sscanf(line, "%63s", key) != 1)
            continue;
        if (strcmp(key, "step") == 0) {
            cur = strtol(line + 5, NULL, 10);
            o->last_step = cur;
            continue;
        }
        if (cur != step)
            continue;
        if (strcmp(key, "disk") == 0 &&
            sscanf(line + 5, "%lu %lf %lf %lf %lf", &i, &a, &b, &c, &d) == 5 &&
            i < N && o->x != NULL) {
            o->x[i] = a;
            o->y[i] = b;
            o->fx[i] = c;
            o->fy[i] = d;
            o->disks++;
        } else if (strcmp(key, "force") == 0 &&
                   sscanf(line + 6, "%lu %lf %lf", &i, &a, &b) == 3 && i < N &&
                   o->fx != NULL) {
            o->fx[i] = a;
            o->fy[i] = b;
            o->disks++;
        } else if (o->n < 32 && sscanf(line, "%*s %lf", &a) == 1) {
            snprintf(o->name[o->n], sizeof o->name[0], "%s", key);
            o->value[o->n++] = a;
        }
    }
    fclose(fp);
    return SD_OK;
}

static double oracle_value(const struct oracle *o, const char *name)
{
    size_t k;
    for (k = 0; k < o->n; k++)
        if (strcmp(o->name[k], name) == 0)
            return o->value[k];
    return (double)NAN;
}

/* The contact forces of @p s (NULL with err set on failure). */
static struct sd_forces *forces_of(const struct sd_state *s,
                                   struct sd_error *err)
{
    struct sd_pairs pairs;
    struct sd_forces *f = NULL;
    sd_cells_pairs_init(&pairs);
    if (sd_cells_pairs_cell(s, 0.0, &pairs, err) == SD_OK &&
        (f = sd_force_alloc(s, err)) != NULL &&
        sd_force_compute(s, &pairs, SD_FORCE_ALL, f, err) != SD_OK) {
        sd_force_free(f);
        f = NULL;
    }
    sd_cells_pairs_free(&pairs);
    return f;
}

/* forces NAME STATE.xyz EXPECTED.txt: eval against golden/force's exact
 * values at 1e-14 of each group's scale, contacts exactly. */
static enum sd_status case_forces(struct verify *v, const char *name,
                                  const char *xyz, const char *txt,
                                  struct sd_error *err)
{
    struct sd_state *s = NULL;
    struct sd_forces *f = NULL;
    struct oracle o;
    double pmax, fbig = 0.0, dmax = 0.0, vals[3];
    size_t i;
    enum sd_status st = sd_io_read_xyz(xyz, -1, &s, err);
    memset(&o, 0, sizeof o);
    if (st == SD_OK && (f = forces_of(s, err)) == NULL)
        st = err->code;
    if (st == SD_OK) {
        o.fx = calloc(s->N, sizeof *o.fx);
        o.fy = calloc(s->N, sizeof *o.fy);
        if (o.fx == NULL || o.fy == NULL)
            st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__, "no memory");
    }
    if (st == SD_OK)
        st = read_oracle(txt, -1, s->N, &o, err);
    if (st == SD_OK && o.disks != s->N)
        st =
            sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                         "%s has %zu forces for %zu disks", txt, o.disks, s->N);
    if (st == SD_OK) {
        vals[0] = oracle_value(&o, "pxx");
        vals[1] = oracle_value(&o, "pyy");
        vals[2] = oracle_value(&o, "pxy");
        pmax = fmax(fabs(vals[0]), fmax(fabs(vals[1]), fabs(vals[2])));
        verdict(v, name, "energy, relative",
                fabs(f->energy - oracle_value(&o, "energy")) /
                    fabs(oracle_value(&o, "energy")),
                1e-14);
        verdict(v, name, "pxx pyy pxy, / max |P|",
                fmax(fabs(f->pxx - vals[0]),
                     fmax(fabs(f->pyy - vals[1]), fabs(f->pxy - vals[2]))) /
                    pmax,
                1e-14);
        for (i = 0; i < s->N; i++) {
            fbig = fmax(fbig, fmax(fabs(o.fx[i]), fabs(o.fy[i])));
            dmax = fmax(
                dmax, fmax(fabs(f->fx[i] - o.fx[i]), fabs(f->fy[i] - o.fy[i])));
        }
        verdict(v, name, "forces, / max |F component|", dmax / fbig, 1e-14);
        verdict(v, name, "contacts, difference",
                fabs((double)f->contacts - oracle_value(&o, "contacts")), 0.0);
    }
    free(o.fx);
    free(o.fy);
    sd_force_free(f);
    sd_state_free(s);
    return st;
}

/* The values of columns @p names (matched up to their unit bracket) in
 * the row of step @p step of a series, in one pass; NaN for a column or
 * row the file does not have. */
static void series_values(const char *csv, long step, const char *const *names,
                          size_t k, double *vals)
{
    char line[LINE], *tok, *save = NULL;
    int col[8], c;
    size_t q;
    FILE *fp = fopen(csv, "r");
    SD_ASSERT(k <= 8);
    for (q = 0; q < k; q++) {
        vals[q] = (double)NAN;
        col[q] = -1;
    }
    if (fp == NULL || fgets(line, sizeof line, fp) == NULL) {
        if (fp != NULL)
            fclose(fp);
        return;
    }
    line[strcspn(line, "\r\n")] = '\0';
    for (c = 0, tok = strtok_r(line, ",", &save); tok != NULL;
         tok = strtok_r(NULL, ",", &save), c++)
        for (q = 0; q < k; q++) {
            const size_t n = strlen(names[q]);
            if (strncmp(tok, names[q], n) == 0 &&
                (tok[n] == '[' || tok[n] == '\0'))
                col[q] = c;
        }
    while (fgets(line, sizeof line, fp) != NULL)
        if (strtol(line, NULL, 10) == step) {
            save = NULL;
            for (c = 0, tok = strtok_r(line, ",", &save); tok != NULL;
                 tok = strtok_r(NULL, ",", &save), c++)
                for (q = 0; q < k; q++)
                    if (col[q] == c)
                        vals[q] = strtod(tok, NULL);
            break;
        }
    fclose(fp);
}

/* The keys of a dynamics case .ini (state = FILE, scene, integrator, dt,
 * steps, the rate) as key=value words for a run. */
static enum sd_status dynamics_params(const char *ini, const char *dir,
                                      const char *out, struct sd_params *p,
                                      struct sd_error *err)
{
    char line[LINE], word[LINE + SD_PATH_MAX];
    enum sd_status st = sd_params_init(p, err);
    FILE *fp = fopen(ini, "r");
    if (fp == NULL) {
        sd_params_free(p);
        SD_RETURN_ERROR(err, SD_EIO, "cannot open %s", ini);
    }
    while (st == SD_OK && fgets(line, sizeof line, fp) != NULL) {
        char key[64], val[LINE];
        if (line[0] == '#' || sscanf(line, " %63[^= ] = %4095s", key, val) != 2)
            continue;
        if (strcmp(key, "state") == 0) {
            char path[SD_PATH_MAX];
            path_of(path, sizeof path, dir, val);
            snprintf(word, sizeof word, "init=%s", path);
        } else
            snprintf(word, sizeof word, "%s=%s", key, val);
        st = sd_params_set_arg(p, word, err);
    }
    fclose(fp);
    snprintf(word, sizeof word, "out=%s", out);
    if (st == SD_OK)
        st = sd_params_set_arg(p, "sample_every=1", err);
    if (st == SD_OK)
        st = sd_params_set_arg(p, "checkpoint_every=0", err);
    if (st == SD_OK)
        st = sd_params_set_arg(p, word, err);
    if (st == SD_OK)
        st = sd_run_resolve_init(p, ini, err);
    if (st == SD_OK)
        st = sd_params_validate(p, SD_PARAMS_RUN, ini, err);
    if (st != SD_OK)
        sd_params_free(p);
    return st;
}

/* A dynamics row's positions (minimum image, against L) and the forces
 * of those positions (against F_s) in @p cur, against the oracle's. */
static enum sd_status check_config(struct verify *v, const char *name,
                                   long step, const struct sd_state *cur,
                                   const struct oracle *o, double Fs,
                                   struct sd_error *err)
{
    char what[96];
    struct sd_forces *f;
    double dm = 0.0;
    size_t i;
    for (i = 0; i < cur->N; i++) {
        double dx = cur->x[i] - o->x[i], dy = cur->y[i] - o->y[i];
        sd_box_min_image(&cur->box, &dx, &dy);
        dm = fmax(dm, hypot(dx, dy));
    }
    snprintf(what, sizeof what, "step %ld: positions, / L", step);
    verdict(v, name, what, dm / cur->box.L, 1e-14);
    f = forces_of(cur, err);
    if (f == NULL)
        return err->code;
    dm = 0.0;
    for (i = 0; i < cur->N; i++)
        dm = fmax(dm, hypot(f->fx[i] - o->fx[i], f->fy[i] - o->fy[i]));
    sd_force_free(f);
    snprintf(what, sizeof what,
             "step %ld: forces, / F_s = max(max |F_i|, eps/d_min)", step);
    verdict(v, name, what, dm / Fs, 1e-14);
    return SD_OK;
}

/* dynamics NAME CASE.ini ORACLE.txt: the scene run by softdisk run, its
 * series rows of step 0 and the last step and its final positions
 * against the dynamics oracle at the tolerances of docs/golden.md §2. */
static enum sd_status case_dynamics(struct verify *v, const char *name,
                                    const char *ini, const char *txt,
                                    struct sd_error *err)
{
    /* The series columns checked, in this order. */
    static const char *const col[6] = {"pxx_c",           "pyy_c", "pxy_c",
                                       "energy_per_disk", "f",     "vpar"};
    char out[SD_PATH_MAX + 64], csv[SD_PATH_MAX + 80], xyz[SD_PATH_MAX + 80];
    struct sd_params p;
    struct sd_run_control ctl;
    struct sd_run_result res;
    struct sd_state *s = NULL, *s0 = NULL;
    struct oracle o;
    long K, step;
    enum sd_status st;
    memset(&o, 0, sizeof o);
    snprintf(out, sizeof out, "%s/dynamics-%s", v->tmp, name);
    {
        /* The case's state is named relative to its .ini. */
        char idir[SD_PATH_MAX];
        const char *slash = strrchr(ini, '/');
        snprintf(idir, sizeof idir, "%.*s", slash ? (int)(slash - ini) : 1,
                 slash ? ini : ".");
        st = dynamics_params(ini, idir, out, &p, err);
    }
    if (st != SD_OK)
        return st;
    K = (long)sd_params_steps(&p);
    memset(&ctl, 0, sizeof ctl);
    ctl.force = 1;
    st = sd_run_start(&p, &ctl, &res, err);
    sd_params_free(&p);
    snprintf(csv, sizeof csv, "%s/series.csv", out);
    snprintf(xyz, sizeof xyz, "%s/final.xyz", out);
    if (st == SD_OK)
        st = sd_io_read_xyz(xyz, -1, &s, err);
    snprintf(xyz, sizeof xyz, "%s/initial.xyz", out);
    if (st == SD_OK)
        st = sd_io_read_xyz(xyz, -1, &s0, err);
    if (st == SD_OK && s0->N != s->N)
        st = sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                          "%s: %zu disks, final.xyz %zu", xyz, s0->N, s->N);
    if (st == SD_OK) {
        o.x = calloc(s->N, sizeof *o.x);
        o.y = calloc(s->N, sizeof *o.y);
        o.fx = calloc(s->N, sizeof *o.fx);
        o.fy = calloc(s->N, sizeof *o.fy);
        if (!o.x || !o.y || !o.fx || !o.fy)
            st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__, "no memory");
    }
    for (step = 0; st == SD_OK && step <= K; step += K) {
        char what[96];
        double pmax = 0.0, pd = 0.0, Fs = 0.5, e0, got[6];
        size_t i, q;
        st = read_oracle(txt, step, s->N, &o, err);
        if (st != SD_OK || o.disks != s->N) {
            st = st != SD_OK ? st
                             : sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                                            "%s: no row of step %ld with %zu "
                                            "disks",
                                            txt, step, s->N);
            break;
        }
        series_values(csv, step, col, 6, got);
        for (q = 0; q < 3; q++) {
            const double a = oracle_value(&o, col[q]);
            pmax = fmax(pmax, fabs(a));
            pd = fmax(pd, fabs(got[q] - a));
        }
        e0 = oracle_value(&o, "energy_per_disk");
        snprintf(what, sizeof what, "step %ld: energy per disk, relative",
                 step);
        verdict(v, name, what, fabs(got[3] - e0) / fabs(e0), 1e-14);
        snprintf(what, sizeof what, "step %ld: P^c, / max |P^c|", step);
        verdict(v, name, what, pd / pmax, 1e-14);
        for (i = 0; i < s->N; i++)
            Fs = fmax(Fs, hypot(o.fx[i], o.fy[i]));
        if (isfinite(oracle_value(&o, "f"))) {
            const double f0 = oracle_value(&o, "f");
            const double v0 = oracle_value(&o, "vpar");
            const double sc = fabs(f0) + Fs;
            snprintf(what, sizeof what,
                     "step %ld: f, vpar, / (|value| + |f| + F_s)", step);
            verdict(v, name, what,
                    fmax(fabs(got[4] - f0) / (fabs(f0) + sc),
                         fabs(got[5] - v0) / (fabs(v0) + sc)),
                    1e-14);
        }
        /* The state of the row: the run's initial.xyz, or final.xyz. */
        st = check_config(v, name, step, step == 0 ? s0 : s, &o, Fs, err);
        if (st != SD_OK)
            break;
        if (K == 0)
            break;
    }
    free(o.x);
    free(o.y);
    free(o.fx);
    free(o.fy);
    sd_state_free(s);
    sd_state_free(s0);
    return st;
}

/* A key of a small "key = value" file, or NULL. */
static const char *ini_get(const char *path, const char *key, char *buf,
                           size_t len)
{
    char line[LINE];
    const char *r = NULL;
    FILE *fp = fopen(path, "r");
    if (fp == NULL)
        return NULL;
    while (r == NULL && fgets(line, sizeof line, fp) != NULL) {
        char k[64], val[LINE];
        if (line[0] != '#' &&
            sscanf(line, " %63[^= ] = %4095[^\n]", k, val) == 2 &&
            strcmp(k, key) == 0) {
            snprintf(buf, len, "%s", val);
            r = buf;
        }
    }
    fclose(fp);
    return r;
}

/* packings NAME P.ini P.txt: FIRE packings of n disks at each phi of
 * phis over seeds first..first+count-1 (the reference's, or SEED_SHIFT
 * above); p0 and z without rattlers, mean and standard error over the
 * seeds, against P.txt's by z <= z_max of the file. */
static enum sd_status case_packings(struct verify *v, const char *name,
                                    const char *ini, const char *txt,
                                    struct sd_error *err)
{
    char buf[LINE], phis[LINE], *tok, *save = NULL, line[LINE];
    unsigned long long n = 0, first = 0, count = 0;
    double zmax = 0.0;
    enum sd_potential pot = SD_POTENTIAL_HARMONIC;
    FILE *out = NULL;
    enum sd_status st = SD_OK;
    if (!ini_get(ini, "n", buf, sizeof buf) || sscanf(buf, "%llu", &n) != 1 ||
        !ini_get(ini, "seeds", buf, sizeof buf) ||
        sscanf(buf, "%llu:%llu", &first, &count) != 2 || count < first ||
        !ini_get(ini, "z_max", buf, sizeof buf) ||
        sscanf(buf, "%lf", &zmax) != 1 ||
        !ini_get(ini, "phis", phis, sizeof phis) ||
        !ini_get(ini, "potential", buf, sizeof buf) ||
        sd_potential_parse(buf, &pot, err) != SD_OK)
        SD_RETURN_ERROR(err, SD_EFORMAT,
                        "%s: needs n, seeds = A:B, phis, potential, z_max",
                        ini);
    count = count - first + 1;
    if (v->write) {
        out = fopen(txt, "w");
        if (out == NULL)
            SD_RETURN_ERROR(err, SD_EIO, "cannot write %s", txt);
        fprintf(out,
                "# softdisk verify --write %s: FIRE packings, N = %llu, seeds "
                "%llu:%llu; per phi the mean and standard error over seeds "
                "(a statistical reference made by softdisk)\n# phi quantity "
                "mean se packings\n",
                ini, n, first, first + count - 1);
    } else
        first += SEED_SHIFT;
    for (tok = strtok_r(phis, ",", &save); tok != NULL && st == SD_OK;
         tok = strtok_r(NULL, ",", &save)) {
        const double phi = strtod(tok, NULL);
        double *p0 = calloc(count, sizeof *p0), *z = calloc(count, sizeof *z);
        double m[2], se[2];
        unsigned long long k;
        if (p0 == NULL || z == NULL)
            st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__, "no memory");
        for (k = 0; k < count && st == SD_OK; k++) {
            struct sd_packing_params pp;
            struct sd_packing_report rep;
            struct sd_state *s = NULL;
            sd_packing_defaults(&pp);
            pp.N = (size_t)n;
            pp.phi = phi;
            pp.potential = pot;
            pp.seed = first + k;
            st = sd_packing_make(&pp, &s, &rep, NULL, err);
            sd_state_free(s);
            p0[k] = rep.p0;
            z[k] = rep.z_no_rattlers;
        }
        if (st == SD_OK) {
            sd_stats_mean_se(p0, count, &m[0], &se[0]);
            sd_stats_mean_se(z, count, &m[1], &se[1]);
        }
        if (st == SD_OK && out != NULL)
            fprintf(out, "%s p0 %.17g %.3g %llu\n%s z %.17g %.3g %llu\n", tok,
                    m[0], se[0], count, tok, m[1], se[1], count);
        if (st == SD_OK && out == NULL) {
            FILE *fp = fopen(txt, "r");
            int found = 0;
            if (fp == NULL)
                st = sd_error_set(err, SD_EIO, __FILE__, __LINE__,
                                  "cannot open %s", txt);
            while (st == SD_OK && fgets(line, sizeof line, fp) != NULL) {
                char ph[64], q[32], what[160];
                double mm, ee;
                int j;
                if (line[0] == '#' ||
                    sscanf(line, "%63s %31s %lf %lf", ph, q, &mm, &ee) != 4 ||
                    strtod(ph, NULL) != phi)
                    continue;
                j = strcmp(q, "p0") == 0 ? 0 : strcmp(q, "z") == 0 ? 1 : -1;
                if (j < 0)
                    continue;
                found++;
                snprintf(what, sizeof what,
                         "phi %s: %s %.6g +- %.2g against %.6g +- %.2g, |z|",
                         tok, q, m[j], se[j], mm, ee);
                verdict(v, name, what,
                        fabs(m[j] - mm) / sqrt(se[j] * se[j] + ee * ee), zmax);
            }
            if (fp != NULL)
                fclose(fp);
            if (st == SD_OK && found != 2)
                st = sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                                  "%s: no p0 and z rows of phi %s", txt, tok);
        }
        free(p0);
        free(z);
    }
    if (out != NULL && fclose(out) != 0 && st == SD_OK)
        st = sd_error_set(err, SD_EIO, __FILE__, __LINE__, "cannot write %s",
                          txt);
    return st;
}

/* ensemble NAME E.ini E.csv: softdisk ensemble of E.ini (its seeds
 * SEED_SHIFT higher) against the reference ensemble.csv E.csv by softdisk
 * compare, |z| <= z_max of E.ini's comment line "# verify z_max = Z". */
static enum sd_status case_ensemble(struct verify *v, const char *name,
                                    const char *ini, const char *csv,
                                    struct sd_error *err)
{
    char seeds[LINE], word[SD_PATH_MAX + 80], out[SD_PATH_MAX + 64], buf[LINE];
    char got[SD_PATH_MAX + 80], line[LINE];
    char *args[8];
    unsigned long long a, b;
    double zmax = 0.0;
    int argc = 0, rc;
    FILE *fp = fopen(ini, "r");
    if (fp == NULL)
        SD_RETURN_ERROR(err, SD_EIO, "cannot open %s", ini);
    while (fgets(line, sizeof line, fp) != NULL)
        if (sscanf(line, "# verify z_max = %lf", &zmax) == 1)
            break;
    fclose(fp);
    if (!(zmax > 0.0) || !ini_get(ini, "seeds", buf, sizeof buf) ||
        sscanf(buf, "%llu:%llu", &a, &b) != 2)
        SD_RETURN_ERROR(err, SD_EFORMAT,
                        "%s: needs seeds = A:B and a line '# verify z_max = "
                        "Z'",
                        ini);
    /* A folder per seed set: an ensemble folder would take the other
     * seeds as added ones and reduce over both. */
    snprintf(out, sizeof out, "%s/ensemble-%s-%s", v->tmp, name,
             v->write ? "reference" : "verify");
    snprintf(seeds, sizeof seeds, "seeds=%llu:%llu",
             a + (v->write ? 0 : SEED_SHIFT), b + (v->write ? 0 : SEED_SHIFT));
    snprintf(word, sizeof word, "out=%s", out);
    args[argc++] = (char *)"ensemble";
    args[argc++] = (char *)ini;
    args[argc++] = seeds;
    args[argc++] = word;
    args[argc++] = (char *)"--quiet";
    if (v->jobs != NULL) {
        args[argc++] = (char *)"--jobs";
        args[argc++] = (char *)v->jobs;
    }
    args[argc] = NULL;
    /* The ensemble's own report goes to OUT.log, not into the table. */
    {
        char log[SD_PATH_MAX + 80];
        int saved, fd;
        snprintf(log, sizeof log, "%s.log", out);
        fflush(stdout);
        saved = dup(STDOUT_FILENO);
        fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0666);
        if (saved < 0 || fd < 0) {
            if (saved >= 0)
                close(saved);
            if (fd >= 0)
                close(fd);
            SD_RETURN_ERROR(err, SD_EIO, "cannot write %s", log);
        }
        dup2(fd, STDOUT_FILENO);
        close(fd);
        rc = app_cmd_ensemble(argc, args);
        fflush(stdout);
        dup2(saved, STDOUT_FILENO);
        close(saved);
    }
    if (rc != 0)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "softdisk ensemble %s %s out=%s failed (exit %d)", ini,
                        seeds, out, rc);
    snprintf(got, sizeof got, "%s/ensemble.csv", out);
    if (v->write) {
        struct sd_io_atomic w;
        char *text = NULL;
        FILE *in = fopen(got, "r");
        long len;
        enum sd_status st;
        if (in == NULL)
            SD_RETURN_ERROR(err, SD_EIO, "cannot open %s", got);
        fseek(in, 0, SEEK_END);
        len = ftell(in);
        rewind(in);
        text = malloc((size_t)len + 1);
        if (text == NULL || fread(text, 1, (size_t)len, in) != (size_t)len) {
            fclose(in);
            free(text);
            SD_RETURN_ERROR(err, SD_EIO, "cannot read %s", got);
        }
        fclose(in);
        text[len] = '\0';
        st = sd_io_atomic_open(&w, csv, err);
        if (st == SD_OK) {
            fputs(text, w.fp);
            st = sd_io_atomic_commit(&w, err);
        }
        free(text);
        return st;
    }
    {
        struct sd_compare_options o;
        struct sd_compare_result *r = malloc(sizeof *r);
        enum sd_status st;
        size_t i;
        if (r == NULL)
            SD_RETURN_ERROR(err, SD_ENOMEM, "no memory");
        sd_compare_defaults(&o);
        o.z_max = zmax;
        st = sd_compare_paths(csv, got, &o, r, err);
        for (i = 0; st == SD_OK && i < r->n; i++) {
            const struct sd_compare_row *w = &r->row[i];
            char what[200];
            if (w->na)
                continue;
            snprintf(what, sizeof what,
                     "%s: %.6g +- %.2g against %.6g +- %.2g, %s", w->name, w->b,
                     w->eb, w->a, w->ea,
                     w->kind == SD_COMPARE_EXACT ? "relative" : "|z|");
            verdict(v, name, what, fabs(w->z),
                    w->kind == SD_COMPARE_EXACT ? o.tol_rel : zmax);
        }
        free(r);
        return st;
    }
}

int app_cmd_verify(int argc, char **argv)
{
    struct verify v;
    struct sd_error err;
    const char *only = NULL, *tmp = getenv("SOFTDISK_VERIFY_TMP");
    char cases[SD_PATH_MAX + 16], line[LINE];
    FILE *fp;
    int k;
    memset(&v, 0, sizeof v);
    sd_error_clear(&err);
    for (k = 1; k < argc; k++) {
        if (strcmp(argv[k], "--help") == 0 || strcmp(argv[k], "-h") == 0) {
            fputs(app_usage_verify, stdout);
            return EXIT_SUCCESS;
        }
        if ((strcmp(argv[k], "--cases") == 0 ||
             strcmp(argv[k], "--jobs") == 0) &&
            k + 1 < argc) {
            if (argv[k][2] == 'c')
                only = argv[++k];
            else
                v.jobs = argv[++k];
        } else if (strcmp(argv[k], "--write") == 0)
            v.write = 1;
        else if (argv[k][0] == '-' || v.dir != NULL) {
            fprintf(stderr, "softdisk verify: unexpected '%s'\n%s", argv[k],
                    app_usage_verify);
            return EXIT_USAGE;
        } else
            v.dir = argv[k];
    }
    if (v.dir == NULL) {
        fprintf(stderr, "softdisk verify: missing DIR\n%s", app_usage_verify);
        return EXIT_USAGE;
    }
    snprintf(cases, sizeof cases, "%s/cases.txt", v.dir);
    fp = fopen(cases, "r");
    if (fp == NULL) {
        fprintf(stderr, "softdisk verify: cannot open %s\n", cases);
        return EXIT_FAILURE;
    }
    if (tmp == NULL) {
        mkdir("build", 0777);
        tmp = "build/verify";
    }
    if (snprintf(v.tmp, sizeof v.tmp, "%s", tmp) >= (int)sizeof v.tmp) {
        fprintf(stderr,
                "softdisk verify: the work folder's path is too long\n");
        fclose(fp);
        return EXIT_USAGE;
    }
    mkdir(v.tmp, 0777);
    printf(
        "# softdisk verify %s%s: one row per checked quantity\n| case | "
        "quantity | measured | tolerance | verdict |\n|---|---|---|---|---|\n",
        v.dir,
        v.write ? " --write (the statistical cases' expected files)" : "");
    while (fgets(line, sizeof line, fp) != NULL) {
        char kind[32], name[64], f1[SD_PATH_MAX], f2[SD_PATH_MAX];
        char p1[SD_PATH_MAX], p2[SD_PATH_MAX];
        enum sd_status st;
        if (line[0] == '#' ||
            sscanf(line, "%31s %63s %1023s %1023s", kind, name, f1, f2) != 4)
            continue;
        if (only != NULL) {
            const char *at = strstr(only, name);
            const size_t n = strlen(name);
            if (at == NULL || (at != only && at[-1] != ',') ||
                (at[n] != '\0' && at[n] != ','))
                continue;
        }
        path_of(p1, sizeof p1, v.dir, f1);
        path_of(p2, sizeof p2, v.dir, f2);
        if (v.write && strcmp(kind, "packings") != 0 &&
            strcmp(kind, "ensemble") != 0)
            continue;
        v.cases++;
        v.case_failed = 0;
        fflush(stdout);
        if (strcmp(kind, "forces") == 0)
            st = case_forces(&v, name, p1, p2, &err);
        else if (strcmp(kind, "dynamics") == 0)
            st = case_dynamics(&v, name, p1, p2, &err);
        else if (strcmp(kind, "packings") == 0)
            st = case_packings(&v, name, p1, p2, &err);
        else if (strcmp(kind, "ensemble") == 0)
            st = case_ensemble(&v, name, p1, p2, &err);
        else
            st = sd_error_set(&err, SD_EFORMAT, __FILE__, __LINE__,
                              "%s: unknown kind '%s'", cases, kind);
        if (st != SD_OK) {
            printf("| %s | (did not run: %s) | - | - | FAIL |\n", name,
                   err.msg);
            v.case_failed = 1;
            sd_error_clear(&err);
        }
        v.failed += (size_t)v.case_failed;
        fflush(stdout);
    }
    fclose(fp);
    if (v.write) {
        printf("verify --write: %zu expected files written\n", v.cases);
        return v.failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
    }
    printf("verify: %zu of %zu cases pass\n", v.cases - v.failed, v.cases);
    return v.failed == 0 && v.cases > 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
