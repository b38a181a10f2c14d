/* Phase separation: liquid area, bimodality, f* (include/softdisk/mips.h). */
#include "softdisk/mips.h"

#include "softdisk/cells.h"
#include "softdisk/io.h"
#include "softdisk/params.h"
#include "softdisk/scene.h"
#include "softdisk/stats.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A uniform grid of the disks for nearest-power-cell queries. */
struct grid {
    size_t m;      /* cells a side */
    double w;      /* cell side */
    size_t *start; /* m*m + 1 */
    size_t *order; /* disks by cell */
};

static int grid_make(const struct sd_state *s, struct grid *g)
{
    size_t i, k, c, n = s->N;
    size_t *cell = malloc((n ? n : 1) * sizeof *cell);
    double m = floor(s->box.L / 2.5);
    /* At most about 2 sqrt(N) cells a side: memory O(N) in any box. */
    if (m > 2.0 * ceil(sqrt((double)n)) + 2.0)
        m = 2.0 * ceil(sqrt((double)n)) + 2.0;
    if (m < 1.0)
        m = 1.0;
    g->m = (size_t)m;
    g->w = s->box.L / m;
    g->start = calloc(g->m * g->m + 1, sizeof *g->start);
    g->order = malloc((n ? n : 1) * sizeof *g->order);
    if (cell == NULL || g->start == NULL || g->order == NULL) {
        free(cell);
        return 0;
    }
    for (i = 0; i < n; i++) {
        size_t cx = (size_t)(s->x[i] / g->w), cy = (size_t)(s->y[i] / g->w);
        if (cx >= g->m)
            cx = g->m - 1;
        if (cy >= g->m)
            cy = g->m - 1;
        cell[i] = cy * g->m + cx;
        g->start[cell[i] + 1]++;
    }
    for (c = 0; c < g->m * g->m; c++)
        g->start[c + 1] += g->start[c];
    for (i = 0; i < n; i++)
        g->order[g->start[cell[i]]++] = i;
    for (k = g->m * g->m; k > 0; k--)
        g->start[k] = g->start[k - 1];
    g->start[0] = 0;
    free(cell);
    return 1;
}

/* The disk whose power |p - r_i|^2 - a_i^2 is least at (px, py): rings of
 * cells around the point until no farther ring can hold a smaller power
 * (a disk at least D away has power >= D^2 - a_max^2). */
static size_t nearest_power(const struct sd_state *s, const struct grid *g,
                            double amax, double px, double py)
{
    long cx = (long)(px / g->w), cy = (long)(py / g->w), ring;
    double best = (double)INFINITY;
    size_t who = 0;
    const long m = (long)g->m;
    SD_ASSERT(m >= 1);
    for (ring = 0; ring <= m / 2 + 1; ring++) {
        long dx, dy;
        double reach = ((double)ring - 1.0) * g->w;
        if (ring > 0 && reach > 0.0 && reach * reach - amax * amax > best)
            break;
        for (dy = -ring; dy <= ring; dy++)
            for (dx = -ring; dx <= ring; dx++) {
                size_t c, k;
                long ux, uy;
                if (labs(dx) != ring && labs(dy) != ring)
                    continue;
                /* Rings wider than the box would revisit cells. */
                if (2 * ring + 1 > m && (dx < -m / 2 || dx > (m - 1) / 2 ||
                                         dy < -m / 2 || dy > (m - 1) / 2))
                    continue;
                ux = ((cx + dx) % m + m) % m;
                uy = ((cy + dy) % m + m) % m;
                c = (size_t)(uy * m + ux);
                for (k = g->start[c]; k < g->start[c + 1]; k++) {
                    size_t i = g->order[k];
                    double ddx = px - s->x[i], ddy = py - s->y[i], pw;
                    sd_box_min_image(&s->box, &ddx, &ddy);
                    pw = ddx * ddx + ddy * ddy - s->a[i] * s->a[i];
                    if (pw < best) {
                        best = pw;
                        who = i;
                    }
                }
            }
    }
    return who;
}

enum sd_status sd_mips_area(const struct sd_state *s, double rel_error,
                            struct sd_mips_area *out, struct sd_error *err)
{
    struct sd_pairs pairs;
    struct grid g = {0, 0.0, NULL, NULL};
    unsigned char *gas = NULL, *cls = NULL;
    size_t *deg = NULL, i, k, ngas = 0, res = 64;
    double amin, amax;
    enum sd_status st;
    if (!(rel_error > 0.0 && rel_error < 1.0))
        SD_RETURN_ERROR(err, SD_EINVAL, "area error %g must lie in (0, 1)",
                        rel_error);
    sd_cells_pairs_init(&pairs);
    st = sd_cells_pairs_cell(s, 0.0, &pairs, err);
    if (st != SD_OK)
        return st;
    gas = calloc(s->N ? s->N : 1, 1);
    deg = calloc(s->N ? s->N : 1, sizeof *deg);
    if (gas == NULL || deg == NULL || !grid_make(s, &g)) {
        st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                          "no memory for the tessellation");
        goto out;
    }
    /* The gas: disks with fewer than 3 contacts (one pass, as in the
     * paper's appendix). */
    for (k = 0; k < pairs.n; k++) {
        double dx = s->x[pairs.i[k]] - s->x[pairs.j[k]];
        double dy = s->y[pairs.i[k]] - s->y[pairs.j[k]];
        double d = s->a[pairs.i[k]] + s->a[pairs.j[k]];
        sd_box_min_image(&s->box, &dx, &dy);
        if (dx * dx + dy * dy < d * d) {
            deg[pairs.i[k]]++;
            deg[pairs.j[k]]++;
        }
    }
    for (i = 0; i < s->N; i++) {
        gas[i] = deg[i] < 3;
        ngas += gas[i];
    }
    sd_state_radius_range(s, &amin, &amax);
    for (;;) {
        const double h = s->box.L / (double)res;
        size_t px, py, liquid = 0, boundary = 0;
        double aeff;
        free(cls);
        cls = malloc(res * res);
        if (cls == NULL) {
            st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                              "no memory for %zu pixels", res * res);
            goto out;
        }
        for (py = 0; py < res; py++)
            for (px = 0; px < res; px++) {
                size_t who = nearest_power(s, &g, amax, ((double)px + 0.5) * h,
                                           ((double)py + 0.5) * h);
                cls[py * res + px] = gas[who] ? 0 : 1;
                liquid += cls[py * res + px];
            }
        /* A pixel can be misclassified only if its square meets a
         * liquid-gas boundary; such a pixel differs from a neighbour or
         * has a neighbour that does. Count pixels with an unlike
         * neighbour, times 2 for those on the other side. */
        for (py = 0; py < res; py++)
            for (px = 0; px < res; px++) {
                unsigned char c = cls[py * res + px];
                size_t r = (px + 1) % res, u = (py + 1) % res;
                size_t l = (px + res - 1) % res, d = (py + res - 1) % res;
                if (cls[py * res + r] != c || cls[py * res + l] != c ||
                    cls[u * res + px] != c || cls[d * res + px] != c)
                    boundary++;
            }
        aeff = (double)liquid * h * h;
        out->a_eff = aeff;
        out->fraction = aeff / (s->box.L * s->box.L);
        out->bound = 2.0 * (double)boundary * h * h;
        out->h = h;
        out->gas_disks = ngas;
        if (out->bound <= rel_error * aeff || boundary == 0)
            break;
        if (res >= 8192) {
            st = sd_error_set(err, SD_EMAXITER, __FILE__, __LINE__,
                              "A_eff: the area error %g needs pixels finer "
                              "than L/8192",
                              rel_error);
            goto out;
        }
        res *= 2;
    }
out:
    sd_cells_pairs_free(&pairs);
    free(gas);
    free(deg);
    free(cls);
    free(g.start);
    free(g.order);
    return st;
}

double sd_mips_bimodality(const double *x, size_t n)
{
    double m = 0.0, m2 = 0.0, m3 = 0.0, m4 = 0.0, g, kex, dn = (double)n;
    size_t i;
    if (n < 4)
        return (double)NAN;
    for (i = 0; i < n; i++)
        m += x[i];
    m /= dn;
    for (i = 0; i < n; i++) {
        double d = x[i] - m;
        m2 += d * d;
        m3 += d * d * d;
        m4 += d * d * d * d;
    }
    m2 /= dn;
    m3 /= dn;
    m4 /= dn;
    if (!(m2 > 0.0))
        return (double)NAN;
    /* Sample skewness and excess kurtosis with the usual small-sample
     * corrections (as in SAS/SPSS). */
    g = sqrt(dn * (dn - 1.0)) / (dn - 2.0) * m3 / pow(m2, 1.5);
    kex = (dn - 1.0) / ((dn - 2.0) * (dn - 3.0)) *
          ((dn + 1.0) * (m4 / (m2 * m2) - 3.0) + 6.0);
    return (g * g + 1.0) /
           (kex + 3.0 * (dn - 1.0) * (dn - 1.0) / ((dn - 2.0) * (dn - 3.0)));
}

double sd_mips_threshold(const double *x, size_t n)
{
    enum { NB = 64 };
    double lo = (double)INFINITY, hi = -(double)INFINITY, w, best = -1.0;
    double hist[NB] = {0}, total = 0.0, sum = 0.0, wb = 0.0, sb = 0.0, t;
    size_t i;
    int k, kbest = NB / 2;
    for (i = 0; i < n; i++)
        if (x[i] > 0.0) {
            lo = fmin(lo, log(x[i]));
            hi = fmax(hi, log(x[i]));
        }
    if (!(hi > lo))
        return n ? x[0] : (double)NAN;
    w = (hi - lo) / NB;
    for (i = 0; i < n; i++)
        if (x[i] > 0.0) {
            k = (int)((log(x[i]) - lo) / w);
            hist[k < NB ? k : NB - 1] += 1.0;
        }
    for (k = 0; k < NB; k++) {
        total += hist[k];
        sum += hist[k] * (k + 0.5);
    }
    for (k = 0; k < NB - 1; k++) {
        double wf, mb, mf, between;
        wb += hist[k];
        sb += hist[k] * (k + 0.5);
        wf = total - wb;
        if (wb == 0.0 || wf == 0.0)
            continue;
        mb = sb / wb;
        mf = (sum - sb) / wf;
        between = wb * wf * (mb - mf) * (mb - mf);
        if (between > best) {
            best = between;
            kbest = k;
        }
    }
    t = lo + (kbest + 1) * w;
    return exp(t);
}

double sd_mips_fstar(const double *f, const double *w, size_t n)
{
    size_t k;
    for (k = 0; k + 1 < n; k++)
        if ((w[k] - 0.5) * (w[k + 1] - 0.5) <= 0.0 && w[k] != w[k + 1])
            return f[k] + (0.5 - w[k]) * (f[k + 1] - f[k]) / (w[k + 1] - w[k]);
    return (double)NAN;
}

enum sd_status sd_mips_speed_decay(const double *t, const double *v, size_t n,
                                   double *b, double *b_err,
                                   struct sd_error *err)
{
    double *lt = malloc((n ? n : 1) * sizeof *lt);
    double *lv = malloc((n ? n : 1) * sizeof *lv);
    double mx = 0.0, my = 0.0, sxx = 0.0, sxy = 0.0, ss = 0.0, g = 1.0;
    size_t i, m = 0;
    enum sd_status st = SD_OK;
    *b = *b_err = (double)NAN;
    if (lt == NULL || lv == NULL) {
        free(lt);
        free(lv);
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory for %zu samples", n);
    }
    for (i = 0; i < n; i++)
        if (t[i] > 0.0 && v[i] > 0.0) {
            lt[m] = log(t[i]);
            lv[m] = log(v[i]);
            mx += lt[m];
            my += lv[m];
            m++;
        }
    if (m >= 4) {
        mx /= (double)m;
        my /= (double)m;
        for (i = 0; i < m; i++) {
            sxx += (lt[i] - mx) * (lt[i] - mx);
            sxy += (lt[i] - mx) * (lv[i] - my);
        }
    }
    if (m >= 4 && sxx > 0.0) {
        struct sd_stats_block blk;
        /* b = Sxy / Sxx; the residuals, in time order, carry the
         * correlation that widens its error. */
        *b = sxy / sxx;
        for (i = 0; i < m; i++) {
            lv[i] -= my + *b * (lt[i] - mx);
            ss += lv[i] * lv[i];
        }
        st = sd_stats_block(lv, m, &blk, err);
        if (st == SD_OK) {
            if (2.0 * blk.tau_int > g)
                g = 2.0 * blk.tau_int;
            *b_err = sqrt(ss / (double)(m - 2)) * sqrt(g / sxx);
        }
    }
    free(lt);
    free(lv);
    return st;
}

/* The columns mips reads; "step" and "t[t0]" split and time the rows. */
static const char *const columns[] = {"step",      "t[t0]",
                                      "f[eps/r0]", "mean_speed[r0/t0]",
                                      "p_over_p0", "f_over_p0"};
enum { C_STEP, C_T, C_F, C_V, C_P, C_FP, NCOL };

/* One run folder: its statistics and, if it flows, its speeds after the
 * transient in *speed (owned by the caller). */
static enum sd_status measure_run(const char *dir, double rel_error,
                                  struct sd_mips_run *run, double **speed,
                                  struct sd_error *err)
{
    struct sd_params p;
    struct sd_state *s = NULL;
    double *cols[NCOL] = {NULL};
    char path[SD_PATH_MAX];
    size_t m = 0, i, k, first_row = 0;
    uint64_t first;
    int csf;
    const struct sd_scene *sc;
    enum sd_status st;
    memset(run, 0, sizeof *run);
    *speed = NULL;
    st = sd_params_init(&p, err);
    snprintf(path, sizeof path, "%s/params.ini", dir);
    if (st == SD_OK)
        st = sd_params_read_file(&p, path, err);
    sc = st == SD_OK ? sd_scene_find(p.scene, NULL) : NULL;
    if (st == SD_OK && (sc == NULL || !sc->directions))
        st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                          "%s: scene %s is not an SRF scene", dir, p.scene);
    if (st != SD_OK) {
        sd_params_free(&p);
        return st;
    }
    /* At constant force a solid may relax toward arrest. */
    csf = sc->stagnates;
    first = sd_params_transient_steps(&p);
    run->stop_speed = p.stop_speed;
    run->f = p.f;
    /* Every row: the last one tells a stagnated run, those from the
     * transient on are the window. */
    st = sd_io_read_columns(dir, columns, NCOL, 0, cols, &m, err);
    if (st == SD_OK && (cols[C_STEP] == NULL || cols[C_T] == NULL ||
                        cols[C_F] == NULL || cols[C_V] == NULL))
        st = sd_error_set(err, SD_EFORMAT, __FILE__, __LINE__,
                          "%s/series.csv has no step, t[t0], f[eps/r0] or "
                          "mean_speed[r0/t0] column",
                          dir);
    if (st != SD_OK)
        goto out;
    while (first_row < m && cols[C_STEP][first_row] < (double)first)
        first_row++;
    run->samples = m - first_row;
    run->last_speed = m > 0 ? cols[C_V][m - 1] : (double)NAN;
    run->mean_speed = run->f_over_p0 = run->max_p_over_p0 = (double)NAN;
    run->bimodality = run->fast_weight = (double)NAN;
    run->decay = run->decay_err = (double)NAN;
    /* Stagnation as the run decides it (run.c): a CSF sample below
     * stop_speed ends the run, so it is the last row. */
    if (csf && p.stop_speed > 0.0 && m > 0 && cols[C_V][m - 1] < p.stop_speed) {
        run->state = SD_MIPS_STAGNATED;
        run->stagnated_step = (uint64_t)cols[C_STEP][m - 1];
    }
    if (run->samples > 0) {
        const size_t n = run->samples;
        double fm = 0.0, vm = 0.0, fp = 0.0, pmax = -(double)INFINITY;
        for (i = first_row; i < m; i++) {
            fm += cols[C_F][i];
            vm += cols[C_V][i];
            if (cols[C_P] != NULL)
                pmax = fmax(pmax, cols[C_P][i]);
            if (cols[C_FP] != NULL)
                fp += cols[C_FP][i];
        }
        run->f = fm / (double)n;
        run->mean_speed = vm / (double)n;
        if (cols[C_FP] != NULL)
            run->f_over_p0 = fp / (double)n;
        if (cols[C_P] != NULL) {
            run->max_p_over_p0 = pmax;
            run->separated = pmax > 1.05;
        }
    }
    if (csf && run->state != SD_MIPS_STAGNATED) {
        st = sd_mips_speed_decay(cols[C_T] + first_row, cols[C_V] + first_row,
                                 run->samples, &run->decay, &run->decay_err,
                                 err);
        if (st != SD_OK)
            goto out;
        if (run->decay < SD_MIPS_DECAY_EXPONENT &&
            run->decay + SD_MIPS_DECAY_SIGMAS * run->decay_err < 0.0)
            run->state = SD_MIPS_RELAXING;
    }
    if (run->state == SD_MIPS_FLOWING) {
        if (run->samples < 4) {
            st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                              "%s: %zu samples after the transient (4 or "
                              "more needed)",
                              dir, run->samples);
            goto out;
        }
        run->bimodality =
            sd_mips_bimodality(cols[C_V] + first_row, run->samples);
        *speed = malloc(run->samples * sizeof **speed);
        if (*speed == NULL) {
            st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__, "no memory");
            goto out;
        }
        for (i = 0; i < run->samples; i++)
            (*speed)[i] = cols[C_V][first_row + i];
    }
    snprintf(path, sizeof path, "%s/final.xyz", dir);
    st = sd_io_read_xyz(path, -1, &s, err);
    if (st == SD_OK)
        st = sd_mips_area(s, rel_error, &run->area, err);
    sd_state_free(s);
out:
    for (k = 0; k < NCOL; k++)
        free(cols[k]);
    sd_params_free(&p);
    if (st != SD_OK) {
        free(*speed);
        *speed = NULL;
    }
    return st;
}

/* The pooled threshold, weights and f* of the flowing runs. */
static enum sd_status pool_runs(struct sd_mips_run *runs, size_t n,
                                double *const *speed, struct sd_mips_pool *pool,
                                struct sd_error *err)
{
    double *all = NULL, *fs = NULL, *ws = NULL;
    size_t *order = NULL, r, i, q;
    enum sd_status st = SD_OK;
    for (r = 0; r < n; r++)
        if (speed[r] != NULL) {
            pool->flowing++;
            pool->samples += runs[r].samples;
        }
    if (pool->flowing == 0) {
        pool->verdict = SD_MIPS_POOL_NO_FLOWING;
        return SD_OK;
    }
    if (pool->flowing == 1) {
        pool->verdict = SD_MIPS_POOL_ONE_RUN;
        return SD_OK;
    }
    all = malloc(pool->samples * sizeof *all);
    fs = malloc(pool->flowing * sizeof *fs);
    ws = malloc(pool->flowing * sizeof *ws);
    order = malloc(pool->flowing * sizeof *order);
    if (all == NULL || fs == NULL || ws == NULL || order == NULL) {
        st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__, "no memory");
        goto out;
    }
    /* Bimodality of ln |v|: the modes differ by an order of magnitude,
     * and on a log scale a skewed single mode is not taken for two. */
    for (r = 0, q = 0; r < n; r++)
        for (i = 0; speed[r] != NULL && i < runs[r].samples; i++)
            all[q++] = speed[r][i] > 0.0 ? log(speed[r][i]) : -HUGE_VAL;
    for (i = 0; i < q; i++)
        if (!isfinite(all[i])) {
            st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                              "a flowing run has a mean speed <= 0");
            goto out;
        }
    pool->bimodality = sd_mips_bimodality(all, q);
    if (!(pool->bimodality > SD_MIPS_BIMODAL)) {
        pool->verdict = SD_MIPS_POOL_UNIMODAL;
        goto out;
    }
    for (r = 0, q = 0; r < n; r++)
        for (i = 0; speed[r] != NULL && i < runs[r].samples; i++)
            all[q++] = speed[r][i];
    pool->verdict = SD_MIPS_POOL_SPLIT;
    pool->threshold = sd_mips_threshold(all, q);
    for (r = 0, q = 0; r < n; r++) {
        double w = 0.0;
        if (speed[r] == NULL)
            continue;
        for (i = 0; i < runs[r].samples; i++)
            w += speed[r][i] > pool->threshold;
        runs[r].fast_weight = w / (double)runs[r].samples;
        order[q++] = r;
    }
    /* Flowing runs by mean f (insertion sort: a handful of runs). */
    for (r = 1; r < q; r++)
        for (i = r; i > 0 && runs[order[i]].f < runs[order[i - 1]].f; i--) {
            size_t t = order[i];
            order[i] = order[i - 1];
            order[i - 1] = t;
        }
    for (r = 0; r < q; r++) {
        fs[r] = runs[order[r]].f;
        ws[r] = runs[order[r]].fast_weight;
    }
    pool->fstar = sd_mips_fstar(fs, ws, q);
out:
    free(all);
    free(fs);
    free(ws);
    free(order);
    return st;
}

enum sd_status sd_mips_runs(const char *const *dirs, size_t n, double rel_error,
                            struct sd_mips_run *runs, struct sd_mips_pool *pool,
                            struct sd_error *err)
{
    double **speed = calloc(n ? n : 1, sizeof *speed);
    enum sd_status st = SD_OK;
    size_t r;
    memset(pool, 0, sizeof *pool);
    pool->bimodality = pool->threshold = pool->fstar = (double)NAN;
    if (speed == NULL)
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory");
    for (r = 0; r < n && st == SD_OK; r++)
        st = measure_run(dirs[r], rel_error, &runs[r], &speed[r], err);
    if (st == SD_OK)
        st = pool_runs(runs, n, speed, pool, err);
    for (r = 0; r < n; r++)
        free(speed[r]);
    free(speed);
    return st;
}
