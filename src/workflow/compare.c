/* softdisk compare: two results side by side (docs/crossval.md). */
#include "softdisk/compare.h"

#include "softdisk/box.h"
#include "softdisk/io.h"
#include "softdisk/state.h"
#include "softdisk/stats.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

void sd_compare_defaults(struct sd_compare_options *o)
{
    SD_ASSERT(o != NULL);
    o->z_max = 3.0;
    o->tol_pos = 1e-12;
    o->tol_rel = 1e-12;
}

/* A new row; NULL with err set when the result is full (never truncated
 * in silence). */
static struct sd_compare_row *add_row(struct sd_compare_result *r,
                                      const char *name,
                                      enum sd_compare_kind kind,
                                      struct sd_error *err)
{
    struct sd_compare_row *w;
    if (r->n == SD_COMPARE_MAX_ROWS) {
        sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                     "more than %d quantities to compare", SD_COMPARE_MAX_ROWS);
        return NULL;
    }
    w = &r->row[r->n++];
    memset(w, 0, sizeof *w);
    snprintf(w->name, sizeof w->name, "%.95s", name);
    w->kind = kind;
    return w;
}

/* The verdict of a filled row. */
static void judge(struct sd_compare_result *r, struct sd_compare_row *w,
                  const struct sd_compare_options *o)
{
    w->diff = w->b - w->a;
    if (isnan(w->a) && isnan(w->b)) {
        /* Undefined in both (p/p0 without p0): nothing to disagree on. */
        w->na = 1;
        w->z = 0.0;
        w->agree = 1;
        return;
    }
    if (w->kind == SD_COMPARE_EXACT) {
        const double big = fmax(fabs(w->a), fabs(w->b));
        w->z = big > 0.0 ? fabs(w->diff) / big : 0.0;
        /* A target of 0 has no relative scale: its spreads are one. */
        w->agree = w->z <= o->tol_rel || fabs(w->diff) <= w->ea + w->eb;
    } else {
        const double e = sqrt(w->ea * w->ea + w->eb * w->eb);
        w->z = e > 0.0 ? w->diff / e
                       : (w->diff == 0.0 ? 0.0
                                         : copysign((double)INFINITY, w->diff));
        w->agree = fabs(w->z) <= o->z_max;
    }
    if (!w->agree)
        r->disagree++;
}

static int is_dir(const char *p)
{
    struct stat sb;
    return stat(p, &sb) == 0 && S_ISDIR(sb.st_mode);
}

static int ends_with(const char *s, const char *tail)
{
    const size_t n = strlen(s), m = strlen(tail);
    return n >= m && strcmp(s + n - m, tail) == 0;
}

/* A quantity only one side holds (a series column, a state file's
 * potential), listed in r->only ("A: x, y; B: z"). */
static void note_only(struct sd_compare_result *r, const char *side,
                      const char *name)
{
    size_t len = strlen(r->only);
    const char *last = strrchr(r->only, ';');
    int same = len > 0 && strncmp(last ? last + 2 : r->only, side, 1) == 0;
    snprintf(r->only + len, sizeof r->only - len, "%s%s%s",
             len == 0 ? "" : (same ? ", " : "; "), same ? "" : side,
             same ? name : ": ");
    if (!same) {
        len = strlen(r->only);
        snprintf(r->only + len, sizeof r->only - len, "%s", name);
    }
}

/* ---- state files ---------------------------------------------------- */

static enum sd_status compare_states(const char *pa, const char *pb,
                                     const struct sd_compare_options *o,
                                     struct sd_compare_result *r,
                                     struct sd_error *err)
{
    struct sd_state *a = NULL, *b = NULL;
    struct sd_compare_row *w;
    double dmax = 0.0, amax = 0.0;
    size_t i, imax = 0;
    int pot_a = -1, pot_b = -1;
    enum sd_status st = sd_io_xyz_potential(pa, &pot_a, err);
    if (st == SD_OK)
        st = sd_io_xyz_potential(pb, &pot_b, err);
    if (st == SD_OK)
        st = sd_io_read_xyz(pa, 0, &a, err);
    if (st == SD_OK)
        st = sd_io_read_xyz(pb, 0, &b, err);
    if (st != SD_OK)
        goto out;
    r->what = "state files";
    if (a->N != b->N) {
        st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                          "%s has %zu disks, %s has %zu: not the same system",
                          pa, a->N, pb, b->N);
        goto out;
    }
    /* Six rows at most: the result has room for them. */
    w = add_row(r, "L[r0]", SD_COMPARE_EXACT, err);
    SD_ASSERT(w != NULL);
    w->a = a->box.L;
    w->b = b->box.L;
    judge(r, w, o);
    w = add_row(r, "offset[r0]", SD_COMPARE_CONFIG, err);
    SD_ASSERT(w != NULL);
    {
        /* The offsets as a distance along the boundary, modulo L. */
        double d = b->box.offset - a->box.offset;
        d -= a->box.L * floor(d / a->box.L + 0.5);
        w->a = a->box.offset;
        w->b = b->box.offset;
        w->diff = fabs(d);
        w->z = w->diff / (o->tol_pos * a->box.L);
        w->agree = w->z <= 1.0;
        r->disagree += !w->agree;
    }
    for (i = 0; i < a->N; i++) {
        double dx = b->x[i] - a->x[i], dy = b->y[i] - a->y[i], d;
        sd_box_min_image(&a->box, &dx, &dy);
        d = sqrt(dx * dx + dy * dy);
        if (d > dmax) {
            dmax = d;
            imax = i;
        }
        amax = fmax(amax, fabs(b->a[i] - a->a[i]));
    }
    w = add_row(r, "max |r_B - r_A| (minimum image)[r0]", SD_COMPARE_CONFIG,
                err);
    SD_ASSERT(w != NULL);
    w->a = (double)imax; /* the disk (file order) where it is largest */
    w->b = (double)imax;
    w->diff = dmax;
    w->z = dmax / (o->tol_pos * a->box.L);
    w->agree = w->z <= 1.0;
    r->disagree += !w->agree;
    w = add_row(r, "max |a_B - a_A|[r0]", SD_COMPARE_CONFIG, err);
    SD_ASSERT(w != NULL);
    w->diff = amax;
    w->z = amax == 0.0 ? 0.0 : (double)INFINITY;
    w->agree = amax == 0.0;
    r->disagree += !w->agree;
    if ((a->nx != NULL) != (b->nx != NULL)) {
        st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                          "%s has %s, %s %s: not the same scene", pa,
                          a->nx ? "directions" : "no directions", pb,
                          b->nx ? "has directions" : "has none");
        goto out;
    }
    if (a->nx != NULL) {
        /* The quenched directions n_i (SRF): copies, so exactly. */
        double nmax = 0.0;
        for (i = 0; i < a->N; i++)
            nmax = fmax(nmax, hypot(b->nx[i] - a->nx[i], b->ny[i] - a->ny[i]));
        w = add_row(r, "max |n_B - n_A|", SD_COMPARE_CONFIG, err);
        SD_ASSERT(w != NULL);
        w->diff = nmax;
        w->z = nmax / o->tol_rel;
        w->agree = nmax <= o->tol_rel;
        r->disagree += !w->agree;
    }
    /* The potential where both headers name one; a file that names none
     * (from another program) is not taken to be harmonic. */
    if (pot_a >= 0 && pot_b >= 0) {
        w = add_row(r, "potential", SD_COMPARE_CONFIG, err);
        SD_ASSERT(w != NULL);
        w->a = (double)pot_a;
        w->b = (double)pot_b;
        w->agree = pot_a == pot_b;
        w->z = w->agree ? 0.0 : (double)INFINITY;
        r->disagree += !w->agree;
    } else if (pot_a >= 0 || pot_b >= 0) {
        note_only(r, pot_a >= 0 ? "A" : "B", "potential");
    }
out:
    sd_state_free(a);
    sd_state_free(b);
    return st;
}

/* ---- force files ---------------------------------------------------- */

/* A forces file of softdisk eval --forces: comment lines, the header
 * i,fx,fy, then one row per disk in file order. */
static enum sd_status read_forces(const char *path, double **f, size_t *n,
                                  struct sd_error *err)
{
    char line[512];
    size_t cap = 0, lineno = 0;
    int header = 0;
    enum sd_status st = SD_OK;
    FILE *fp = fopen(path, "r");
    *f = NULL;
    *n = 0;
    if (fp == NULL)
        SD_RETURN_ERROR(err, SD_EIO, "cannot open %s", path);
    while (st == SD_OK && fgets(line, sizeof line, fp) != NULL) {
        unsigned long long i;
        double fx, fy;
        char extra;
        lineno++;
        if (line[0] == '#')
            continue;
        if (!header) {
            header = strncmp(line, "i,fx,fy", 7) == 0 &&
                     (line[7] == '\n' || line[7] == '\r' || line[7] == '\0');
            if (!header)
                st = sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                                  "%s:%zu: expected the header i,fx,fy", path,
                                  lineno);
            continue;
        }
        if (sscanf(line, "%llu,%lf,%lf %c", &i, &fx, &fy, &extra) != 3 ||
            i != *n || !isfinite(fx) || !isfinite(fy)) {
            st = sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                              "%s:%zu: expected disk %zu as i,fx,fy with "
                              "finite forces",
                              path, lineno, *n);
            break;
        }
        if (2 * (*n + 1) > cap) {
            double *g;
            cap = cap ? 2 * cap : 1024;
            g = realloc(*f, cap * sizeof *g);
            if (g == NULL) {
                st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                                  "no memory for %s", path);
                break;
            }
            *f = g;
        }
        (*f)[2 * *n] = fx;
        (*f)[2 * *n + 1] = fy;
        (*n)++;
    }
    fclose(fp);
    if (st == SD_OK && *n == 0)
        st = sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                          "%s: no forces (a file of softdisk eval --forces)",
                          path);
    if (st != SD_OK) {
        free(*f);
        *f = NULL;
    }
    return st;
}

static enum sd_status compare_forces(const char *pa, const char *pb,
                                     const struct sd_compare_options *o,
                                     struct sd_compare_result *r,
                                     struct sd_error *err)
{
    double *fa = NULL, *fb = NULL, dmax = 0.0, scale = 0.0;
    size_t na, nb, i, imax = 0;
    struct sd_compare_row *w;
    enum sd_status st = read_forces(pa, &fa, &na, err);
    if (st == SD_OK)
        st = read_forces(pb, &fb, &nb, err);
    if (st == SD_OK && na != nb)
        st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                          "%s has %zu disks, %s has %zu: not the same system",
                          pa, na, pb, nb);
    if (st == SD_OK) {
        r->what = "force files (relative to the largest |F| of A)";
        for (i = 0; i < na; i++) {
            const double dx = fb[2 * i] - fa[2 * i];
            const double dy = fb[2 * i + 1] - fa[2 * i + 1];
            const double d = sqrt(dx * dx + dy * dy);
            scale = fmax(scale, hypot(fa[2 * i], fa[2 * i + 1]));
            if (d > dmax) {
                dmax = d;
                imax = i;
            }
        }
        w = add_row(r, "max |F_B - F_A| / max |F_A|", SD_COMPARE_CONFIG, err);
        SD_ASSERT(w != NULL);
        w->a = (double)imax; /* the disk where it is largest */
        w->b = (double)imax;
        w->diff =
            scale > 0.0 ? dmax / scale : (dmax > 0.0 ? (double)INFINITY : 0.0);
        w->z = w->diff / o->tol_rel;
        w->agree = w->z <= 1.0;
        r->disagree += !w->agree;
    }
    free(fa);
    free(fb);
    return st;
}

/* ---- summaries ------------------------------------------------------ */

/* A summary.txt of softdisk run with at least one averaged quantity. */
static enum sd_status summary_of(const char *path, struct sd_io_summary *s,
                                 struct sd_error *err)
{
    enum sd_status st = sd_io_read_summary(path, s, err);
    if (st == SD_OK && s->n == 0)
        SD_RETURN_ERROR(err, SD_EFORMAT,
                        "%s has no averaged quantities (lines 'name mean "
                        "stderr samples tau_int block_len plateau drift "
                        "fixed', docs/run.md)",
                        path);
    return st;
}

static enum sd_status compare_summaries(const char *pa, const char *pb,
                                        const struct sd_compare_options *o,
                                        struct sd_compare_result *r,
                                        struct sd_error *err)
{
    struct sd_io_summary sa, sb;
    const struct sd_io_summary_line *qa = sa.q, *qb = sb.q;
    size_t na, nb, i, j;
    enum sd_status st = summary_of(pa, &sa, err);
    if (st == SD_OK)
        st = summary_of(pb, &sb, err);
    if (st != SD_OK)
        return st;
    na = sa.n;
    nb = sb.n;
    r->what = "summaries";
    /* The same system first: N, L and phi exactly. */
    {
        const char *const names[] = {"N[disks]", "L[r0]", "phi"};
        const double va[] = {sa.N, sa.L, sa.phi}, vb[] = {sb.N, sb.L, sb.phi};
        for (i = 0; i < 3; i++) {
            struct sd_compare_row *w;
            if (isnan(va[i]) && isnan(vb[i]))
                continue;
            w = add_row(r, names[i], SD_COMPARE_EXACT, err);
            SD_ASSERT(w != NULL); /* at most 3 rows so far */
            w->a = va[i];
            w->b = vb[i];
            judge(r, w, o);
        }
    }
    for (i = 0; i < na; i++) {
        struct sd_compare_row *w;
        for (j = 0; j < nb && strcmp(qa[i].name, qb[j].name) != 0; j++)
            ;
        if (j == nb)
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "%s averages %s, %s does not: not the same scene",
                            pa, qa[i].name, pb);
        w = add_row(r, qa[i].name,
                    qa[i].fixed && qb[j].fixed ? SD_COMPARE_EXACT
                                               : SD_COMPARE_STATISTICAL,
                    err);
        if (w == NULL)
            return err != NULL ? err->code : SD_EINVAL;
        w->a = qa[i].mean;
        w->ea = qa[i].err;
        w->b = qb[j].mean;
        w->eb = qb[j].err;
        w->lower = !qa[i].plateau || !qb[j].plateau;
        judge(r, w, o);
    }
    if (nb > na)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s averages %zu quantities, %s %zu: not the same "
                        "scene",
                        pb, nb, pa, na);
    return SD_OK;
}

/* ---- ensemble tables ------------------------------------------------ */

#define TABLE_COLS 64
#define TABLE_ROWS 2048

struct table {
    size_t ncol, nrow;
    char names[TABLE_COLS][64];
    double v[TABLE_ROWS][TABLE_COLS];
};

static enum sd_status read_table(const char *path, struct table *t,
                                 struct sd_error *err)
{
    char line[16384];
    FILE *fp = fopen(path, "r");
    int header = 0;
    t->ncol = t->nrow = 0;
    if (fp == NULL)
        SD_RETURN_ERROR(err, SD_EIO, "cannot open %s", path);
    while (fgets(line, sizeof line, fp) != NULL) {
        char *tok, *save = NULL;
        size_t k = 0;
        if (line[0] == '#')
            continue;
        line[strcspn(line, "\r\n")] = '\0';
        if (header && t->nrow == TABLE_ROWS) {
            fclose(fp);
            SD_RETURN_ERROR(err, SD_EINVAL, "%s has more than %d rows", path,
                            TABLE_ROWS);
        }
        for (tok = strtok_r(line, ",", &save); tok != NULL;
             tok = strtok_r(NULL, ",", &save), k++) {
            if (k == TABLE_COLS) {
                fclose(fp);
                SD_RETURN_ERROR(err, SD_EINVAL, "%s has more than %d columns",
                                path, TABLE_COLS);
            }
            if (!header)
                snprintf(t->names[k], sizeof t->names[k], "%s", tok);
            else
                t->v[t->nrow][k] = strtod(tok, NULL);
        }
        if (!header) {
            t->ncol = k;
            header = 1;
            continue;
        }
        if (k != t->ncol) {
            fclose(fp);
            SD_RETURN_ERROR(err, SD_EFORMAT,
                            "%s: row %zu has %zu columns, the header %zu", path,
                            t->nrow + 1, k, t->ncol);
        }
        t->nrow++;
    }
    fclose(fp);
    if (t->ncol < 3 || t->nrow == 0)
        SD_RETURN_ERROR(err, SD_EFORMAT, "%s: no table", path);
    return SD_OK;
}

/* The column of the error partner of column k (NAME_se[unit] for
 * NAME[unit]), or 0. */
static size_t partner(const struct table *t, size_t k, const char *suffix)
{
    char want[160];
    const char *u = strchr(t->names[k], '[');
    size_t j;
    if (u != NULL)
        snprintf(want, sizeof want, "%.*s%s%s", (int)(u - t->names[k]),
                 t->names[k], suffix, u);
    else
        snprintf(want, sizeof want, "%s%s", t->names[k], suffix);
    for (j = 0; j < t->ncol; j++)
        if (strcmp(t->names[j], want) == 0)
            return j;
    return 0;
}

static enum sd_status compare_tables(const char *pa, const char *pb,
                                     const struct sd_compare_options *o,
                                     struct sd_compare_result *r,
                                     struct sd_error *err)
{
    struct table *ta = malloc(sizeof *ta), *tb = malloc(sizeof *tb);
    size_t i, j, k, nkey;
    enum sd_status st = SD_OK;
    if (ta == NULL || tb == NULL) {
        st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                          "no memory for two tables");
        goto out;
    }
    if ((st = read_table(pa, ta, err)) != SD_OK ||
        (st = read_table(pb, tb, err)) != SD_OK)
        goto out;
    r->what = "ensemble tables";
    if (ta->ncol != tb->ncol || ta->nrow != tb->nrow) {
        st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                          "%s has %zu columns and %zu rows, %s %zu and %zu: "
                          "not the same ensemble",
                          pa, ta->ncol, ta->nrow, pb, tb->ncol, tb->nrow);
        goto out;
    }
    for (k = 0; k < ta->ncol; k++)
        if (strcmp(ta->names[k], tb->names[k]) != 0) {
            st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                              "column %zu is %s in %s and %s in %s", k + 1,
                              ta->names[k], pa, tb->names[k], pb);
            goto out;
        }
    /* Rows by size and rate: the first column, and the second unless it
     * is the packing count (an ensemble of fc-sweep members has no rate). */
    nkey = strcmp(ta->names[1], "packings") == 0 ? 1 : 2;
    for (i = 0; i < ta->nrow; i++) {
        for (j = 0; j < tb->nrow; j++)
            if (ta->v[i][0] == tb->v[j][0] &&
                (nkey == 1 || ta->v[i][1] == tb->v[j][1]))
                break;
        if (j == tb->nrow) {
            st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                              "%s has a row %s = %g%s%s%s that %s has not", pa,
                              ta->names[0], ta->v[i][0], nkey == 2 ? ", " : "",
                              nkey == 2 ? ta->names[1] : "", "", pb);
            goto out;
        }
        for (k = 2; k < ta->ncol; k++) {
            const size_t se = partner(ta, k, "_se"),
                         bl = partner(ta, k, "_block");
            struct sd_compare_row *w;
            char name[200];
            int lower = 0;
            if (se == 0)
                continue;
            if (nkey == 2)
                snprintf(name, sizeof name, "%s (%s %g, %s %g)", ta->names[k],
                         ta->names[0], ta->v[i][0], ta->names[1], ta->v[i][1]);
            else
                snprintf(name, sizeof name, "%s (%s %g)", ta->names[k],
                         ta->names[0], ta->v[i][0]);
            w = add_row(r, name, SD_COMPARE_STATISTICAL, err);
            if (w == NULL) {
                st = err != NULL ? err->code : SD_EINVAL;
                goto out;
            }
            w->a = ta->v[i][k];
            w->b = tb->v[j][k];
            w->ea = ta->v[i][se];
            w->eb = tb->v[j][se];
            /* One packing: no scatter, the block errors stand in. */
            if (!isfinite(w->ea) && bl != 0)
                w->ea = ta->v[i][bl], lower = 1;
            if (!isfinite(w->eb) && bl != 0)
                w->eb = tb->v[j][bl], lower = 1;
            w->lower = lower;
            judge(r, w, o);
        }
    }
out:
    free(ta);
    free(tb);
    return st;
}

/* ---- series --------------------------------------------------------- */

static enum sd_status series_means(const char *path, char (*names)[64],
                                   size_t *k, double *mean, double *e,
                                   int *plateau, struct sd_error *err)
{
    char dir[SD_PATH_MAX], line[4096], *tok, *save = NULL;
    const char *ptrs[SD_IO_MAX_COLUMNS];
    double *cols[SD_IO_MAX_COLUMNS];
    size_t n = 0, q, m = 0;
    enum sd_status st;
    FILE *fp = fopen(path, "r");
    const char *slash = strrchr(path, '/');
    if (fp == NULL)
        SD_RETURN_ERROR(err, SD_EIO, "cannot open %s", path);
    if (fgets(line, sizeof line, fp) == NULL) {
        fclose(fp);
        SD_RETURN_ERROR(err, SD_EFORMAT, "%s is empty", path);
    }
    fclose(fp);
    line[strcspn(line, "\r\n")] = '\0';
    for (tok = strtok_r(line, ",", &save); tok != NULL && m < SD_IO_MAX_COLUMNS;
         tok = strtok_r(NULL, ",", &save)) {
        if (strcmp(tok, "step") == 0 || strcmp(tok, "t[t0]") == 0)
            continue;
        snprintf(names[m], 64, "%s", tok);
        ptrs[m] = names[m];
        m++;
    }
    if (!ends_with(path, "/series.csv") && strcmp(path, "series.csv") != 0)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s: a series is compared as RUNDIR/series.csv", path);
    snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - path) : 1,
             slash ? path : ".");
    st = sd_io_read_columns(dir, ptrs, m, 0, cols, &n, err);
    if (st != SD_OK)
        return st;
    for (q = 0; q < m && st == SD_OK; q++) {
        struct sd_stats_block b;
        if (cols[q] == NULL || n < 2) {
            mean[q] = (double)NAN;
            e[q] = 0.0;
            plateau[q] = 0;
            continue;
        }
        st = sd_stats_block(cols[q], n, &b, err);
        if (st == SD_OK) {
            mean[q] = b.mean;
            e[q] = b.err;
            plateau[q] = b.plateau;
        }
    }
    for (q = 0; q < m; q++)
        free(cols[q]);
    *k = m;
    return st;
}

static enum sd_status compare_series(const char *pa, const char *pb,
                                     const struct sd_compare_options *o,
                                     struct sd_compare_result *r,
                                     struct sd_error *err)
{
    char na[SD_IO_MAX_COLUMNS][64], nb[SD_IO_MAX_COLUMNS][64];
    double ma[SD_IO_MAX_COLUMNS], ea[SD_IO_MAX_COLUMNS];
    double mb[SD_IO_MAX_COLUMNS], eb[SD_IO_MAX_COLUMNS];
    int pla[SD_IO_MAX_COLUMNS], plb[SD_IO_MAX_COLUMNS];
    size_t ka, kb, q;
    enum sd_status st = series_means(pa, na, &ka, ma, ea, pla, err);
    if (st == SD_OK)
        st = series_means(pb, nb, &kb, mb, eb, plb, err);
    if (st != SD_OK)
        return st;
    r->what = "series (means over all rows, block-averaging errors)";
    r->only[0] = '\0';
    for (q = 0; q < ka; q++) {
        struct sd_compare_row *w;
        size_t j;
        for (j = 0; j < kb && strcmp(na[q], nb[j]) != 0; j++)
            ;
        if (j == kb) {
            note_only(r, "A", na[q]);
            continue;
        }
        if (!isfinite(ma[q]) || !isfinite(mb[j]))
            continue;
        /* A column whose spread is rounding on both sides (one the scene
         * holds fixed, v_par in CPV, f in CSF) is compared exactly: its
         * z would be rounding over rounding. */
        w = add_row(r, na[q],
                    ea[q] <= SD_COMPARE_ROUNDING * fabs(ma[q]) &&
                            eb[j] <= SD_COMPARE_ROUNDING * fabs(mb[j])
                        ? SD_COMPARE_EXACT
                        : SD_COMPARE_STATISTICAL,
                    err);
        SD_ASSERT(w != NULL); /* at most SD_IO_MAX_COLUMNS rows */
        w->a = ma[q];
        w->ea = ea[q];
        w->b = mb[j];
        w->eb = eb[j];
        w->lower = w->kind == SD_COMPARE_STATISTICAL && (!pla[q] || !plb[j]);
        judge(r, w, o);
    }
    for (q = 0; q < kb; q++) {
        size_t j;
        for (j = 0; j < ka && strcmp(nb[q], na[j]) != 0; j++)
            ;
        if (j == ka)
            note_only(r, "B", nb[q]);
    }
    if (r->n == 0)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s and %s have no column in common: not the same "
                        "scene",
                        pa, pb);
    return SD_OK;
}

/* ---- dispatch ------------------------------------------------------- */

/* What a path holds, and the file to read. */
enum kind { K_NONE, K_STATE, K_SUMMARY, K_TABLE, K_SERIES, K_FORCES };

static enum kind kind_of(const char *p, char *file, size_t len)
{
    struct stat sb;
    snprintf(file, len, "%s", p);
    if (is_dir(p)) {
        snprintf(file, len, "%s/ensemble.csv", p);
        if (stat(file, &sb) == 0)
            return K_TABLE;
        snprintf(file, len, "%s/summary.txt", p);
        if (stat(file, &sb) == 0)
            return K_SUMMARY;
        return K_NONE;
    }
    if (ends_with(p, ".xyz"))
        return K_STATE;
    if (ends_with(p, "summary.txt"))
        return K_SUMMARY;
    if (ends_with(p, "ensemble.csv"))
        return K_TABLE;
    if (ends_with(p, "series.csv"))
        return K_SERIES;
    if (ends_with(p, ".csv"))
        return K_FORCES;
    return K_NONE;
}

enum sd_status sd_compare_paths(const char *a, const char *b,
                                const struct sd_compare_options *o,
                                struct sd_compare_result *r,
                                struct sd_error *err)
{
    char fa[SD_PATH_MAX], fb[SD_PATH_MAX];
    enum kind ka, kb;
    SD_ASSERT(a != NULL && b != NULL && o != NULL && r != NULL);
    memset(r, 0, sizeof *r);
    if (!(o->z_max > 0.0 && o->tol_pos > 0.0 && o->tol_rel > 0.0))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "tolerances must be positive (z %g, pos %g, rel %g)",
                        o->z_max, o->tol_pos, o->tol_rel);
    ka = kind_of(a, fa, sizeof fa);
    kb = kind_of(b, fb, sizeof fb);
    if (ka == K_NONE || kb == K_NONE)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s is not a state file (.xyz), a summary.txt, a "
                        "series.csv, an ensemble.csv, a forces file (.csv "
                        "of eval --forces), or a run or ensemble folder",
                        ka == K_NONE ? a : b);
    if (ka != kb)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s and %s hold different kinds of result", a, b);
    switch (ka) {
    case K_STATE:
        return compare_states(fa, fb, o, r, err);
    case K_SUMMARY:
        return compare_summaries(fa, fb, o, r, err);
    case K_TABLE:
        return compare_tables(fa, fb, o, r, err);
    case K_SERIES:
        return compare_series(fa, fb, o, r, err);
    case K_FORCES:
        return compare_forces(fa, fb, o, r, err);
    case K_NONE:
        break;
    }
    SD_ASSERT(0);
    return SD_EINVAL;
}
