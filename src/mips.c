/* Phase separation: liquid area, bimodality, f* (include/softdisk/mips.h). */
#include "softdisk/mips.h"

#include "softdisk/cells.h"
#include "softdisk/io.h"
#include "softdisk/params.h"
#include "softdisk/run.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* A uniform grid of the disks for nearest-power-cell queries. */
struct grid {
    size_t m;       /* cells a side */
    double w;       /* cell side */
    size_t *start;  /* m*m + 1 */
    size_t *order;  /* disks by cell */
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
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "area error %g must lie in (0, 1)", rel_error);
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

/* Mean speeds of all runs, pooled for one threshold. */
enum sd_status sd_mips_runs(const char *const *dirs, size_t n,
                            double rel_error, struct sd_mips_run *runs,
                            double *threshold, double *fstar,
                            struct sd_error *err)
{
    static const char *const names[] = {"f[eps/r0]", "mean_speed[r0/t0]",
                                        "p_over_p0", "f_over_p0"};
    double **speed = calloc(n ? n : 1, sizeof *speed);
    double *pool = NULL, *fs = NULL, *ws = NULL;
    size_t *order = NULL, total = 0, r, i;
    enum sd_status st = SD_OK;
    *threshold = *fstar = (double)NAN;
    if (speed == NULL)
        SD_RETURN_ERROR(err, SD_ENOMEM, "no memory");
    for (r = 0; r < n && st == SD_OK; r++) {
        struct sd_params p;
        struct sd_state *s = NULL;
        double *cols[4];
        char path[4200];
        size_t m;
        memset(&runs[r], 0, sizeof runs[r]);
        st = sd_params_init(&p, err);
        snprintf(path, sizeof path, "%s/params.ini", dirs[r]);
        if (st == SD_OK)
            st = sd_params_read_file(&p, path, err);
        if (st == SD_OK && strncmp(p.scene, "srf", 3) != 0)
            st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                              "%s: scene %s is not an SRF scene", dirs[r],
                              p.scene);
        if (st == SD_OK)
            st = sd_run_read_columns(dirs[r], names, 4,
                                     sd_run_transient_steps(&p), cols, &m,
                                     err);
        sd_params_free(&p);
        if (st != SD_OK)
            break;
        if (m < 4 || cols[0] == NULL || cols[1] == NULL) {
            st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                              "%s: %zu samples after the transient (4 or "
                              "more needed)",
                              dirs[r], m);
        } else {
            double fm = 0.0, vm = 0.0, pmax = -(double)INFINITY, fp = 0.0;
            for (i = 0; i < m; i++) {
                fm += cols[0][i];
                vm += cols[1][i];
                if (cols[2] != NULL)
                    pmax = fmax(pmax, cols[2][i]);
                if (cols[3] != NULL)
                    fp += cols[3][i];
            }
            runs[r].f = fm / (double)m;
            runs[r].mean_speed = vm / (double)m;
            runs[r].f_over_p0 = cols[3] ? fp / (double)m : (double)NAN;
            runs[r].max_p_over_p0 = cols[2] ? pmax : (double)NAN;
            runs[r].separated = cols[2] != NULL && pmax > 1.05;
            runs[r].samples = m;
            runs[r].bimodality = sd_mips_bimodality(cols[1], m);
            speed[r] = cols[1];
            cols[1] = NULL;
            total += m;
        }
        free(cols[0]);
        free(cols[1]);
        free(cols[2]);
        free(cols[3]);
        if (st != SD_OK)
            break;
        snprintf(path, sizeof path, "%s/final.xyz", dirs[r]);
        st = sd_io_read_xyz(path, -1, &s, err);
        if (st == SD_OK)
            st = sd_mips_area(s, rel_error, &runs[r].area, err);
        sd_state_free(s);
    }
    if (st != SD_OK)
        goto out;
    pool = malloc((total ? total : 1) * sizeof *pool);
    fs = malloc((n ? n : 1) * sizeof *fs);
    ws = malloc((n ? n : 1) * sizeof *ws);
    order = malloc((n ? n : 1) * sizeof *order);
    if (pool == NULL || fs == NULL || ws == NULL || order == NULL) {
        st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__, "no memory");
        goto out;
    }
    total = 0;
    for (r = 0; r < n; r++)
        for (i = 0; i < runs[r].samples; i++)
            pool[total++] = speed[r][i];
    *threshold = sd_mips_threshold(pool, total);
    for (r = 0; r < n; r++) {
        double w = 0.0;
        for (i = 0; i < runs[r].samples; i++)
            w += speed[r][i] > *threshold;
        runs[r].fast_weight = w / (double)runs[r].samples;
        order[r] = r;
    }
    /* Runs by mean f (insertion sort: a handful of runs). */
    for (r = 1; r < n; r++)
        for (i = r; i > 0 && runs[order[i]].f < runs[order[i - 1]].f; i--) {
            size_t t = order[i];
            order[i] = order[i - 1];
            order[i - 1] = t;
        }
    for (r = 0; r < n; r++) {
        fs[r] = runs[order[r]].f;
        ws[r] = runs[order[r]].fast_weight;
    }
    *fstar = sd_mips_fstar(fs, ws, n);
out:
    for (r = 0; r < n; r++)
        free(speed[r]);
    free(speed);
    free(pool);
    free(fs);
    free(ws);
    free(order);
    return st;
}
