/* softdisk render: a state's disks to scale, coloured by one per-disk
 * quantity (docs/render.md). */
#include "softdisk/render.h"

#include "softdisk/cells.h"
#include "softdisk/corr.h"
#include "softdisk/force.h"
#include "softdisk/potential.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const color_names[] = {"species", "contacts", "force",
                                          "nonaffine", "speed"};
#define NCOLORS (sizeof color_names / sizeof color_names[0])

const char *sd_render_color_name(enum sd_render_color c)
{
    SD_ASSERT((size_t)c < NCOLORS);
    return color_names[c];
}

enum sd_status sd_render_color_parse(const char *name, enum sd_render_color *c,
                                     struct sd_error *err)
{
    size_t k;
    for (k = 0; k < NCOLORS; k++)
        if (strcmp(name, color_names[k]) == 0) {
            *c = (enum sd_render_color)k;
            return SD_OK;
        }
    SD_RETURN_ERROR(err, SD_EINVAL,
                    "color = %s: not one of species, contacts, force, "
                    "nonaffine, speed",
                    name);
}

void sd_render_defaults(struct sd_render_options *o)
{
    memset(o, 0, sizeof *o);
    o->color = SD_RENDER_SPECIES;
    o->f = (double)NAN;
}

size_t sd_render_images(const struct sd_state *s, struct sd_render_disk *out)
{
    const double L = s->box.L;
    const double delta = s->box.lees_edwards ? s->box.offset : 0.0;
    size_t i, n = 0;
    int di, dj;
    SD_ASSERT(s->id == NULL);
    for (i = 0; i < s->N; i++)
        for (dj = -1; dj <= 1; dj++)
            for (di = -2; di <= 2; di++) {
                /* The image one cell up sits at (x + Delta, y + L). */
                const double x = s->x[i] + di * L + dj * delta;
                const double y = s->y[i] + dj * L;
                const double a = s->a[i];
                if (x + a <= 0.0 || x - a >= L || y + a <= 0.0 || y - a >= L)
                    continue;
                SD_ASSERT(n < 9 * s->N);
                out[n].x = x;
                out[n].y = y;
                out[n].a = a;
                out[n].v = 0.0;
                out[n].id = i;
                n++;
            }
    return n;
}

/* Positions and |dv| of snapshot @p path into @p s and @p v. */
static enum sd_status from_snapshot(struct sd_state *s, const char *path,
                                    double *v, struct sd_error *err)
{
    struct sd_corr_snapshot snap;
    enum sd_status st = sd_corr_snapshot_read(path, &snap, err);
    size_t i;
    if (st != SD_OK)
        return st;
    if (snap.N != s->N || snap.box.L != s->box.L) {
        st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                          "snapshot %s has N = %zu, L = %.17g; the state "
                          "file N = %zu, L = %.17g: not the same run",
                          path, snap.N, snap.box.L, s->N, s->box.L);
        sd_corr_snapshot_free(&snap);
        return st;
    }
    for (i = 0; i < s->N; i++) {
        s->x[i] = snap.x[i];
        s->y[i] = snap.y[i];
        v[i] = sqrt(snap.dvx[i] * snap.dvx[i] + snap.dvy[i] * snap.dvy[i]);
    }
    s->box = snap.box;
    sd_corr_snapshot_free(&snap);
    return SD_OK;
}

/* What a colour needs that the options may lack, or give in vain. */
static enum sd_status check_options(const struct sd_state *s,
                                    const struct sd_render_options *o,
                                    struct sd_error *err)
{
    const enum sd_render_color c = o->color;
    if ((c == SD_RENDER_NONAFFINE) != (o->snapshot != NULL))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        c == SD_RENDER_NONAFFINE
                            ? "color = nonaffine needs snapshot = FILE (a "
                              "run's snapshots/step-S.txt)"
                            : "snapshot = FILE is for color = nonaffine "
                              "only");
    if ((c == SD_RENDER_SPEED) != !isnan(o->f))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        c == SD_RENDER_SPEED
                            ? "color = speed needs f = F, the self-force "
                              "(eps/r0; for srf-cpv the run's f at that "
                              "state, its series.csv)"
                            : "f = F is for color = speed only");
    if (c == SD_RENDER_SPEED && s->nx == NULL)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "color = speed: the state has no directions (an "
                        "SRF run's state file has them)");
    return SD_OK;
}

enum sd_status sd_render_values(struct sd_state *s,
                                const struct sd_render_options *o, double *v,
                                char *label, size_t len, struct sd_error *err)
{
    const enum sd_render_color c = o->color;
    struct sd_pairs pairs;
    struct sd_forces *f;
    enum sd_status st = check_options(s, o, err);
    size_t i;
    SD_ASSERT(s->id == NULL);
    if (st != SD_OK)
        return st;
    if (c == SD_RENDER_SPECIES) {
        for (i = 0; i < s->N; i++)
            v[i] = s->a[i];
        snprintf(label, len, "radius [r0]");
        return SD_OK;
    }
    if (c == SD_RENDER_NONAFFINE) {
        snprintf(label, len, "|dv| [r0/t0]");
        return from_snapshot(s, o->snapshot, v, err);
    }
    sd_cells_pairs_init(&pairs);
    st = sd_cells_pairs_cell(s, 0.0, &pairs, err);
    f = st == SD_OK ? sd_force_alloc(s, err) : NULL;
    if (st == SD_OK && f == NULL)
        st = SD_ENOMEM; /* err says why */
    if (f != NULL)
        st = sd_force_compute(s, &pairs, SD_FORCE_ALL, f, err);
    for (i = 0; f != NULL && st == SD_OK && i < s->N; i++) {
        double vx = f->fx[i], vy = f->fy[i];
        if (c == SD_RENDER_SPEED) {
            vx += o->f * s->nx[i];
            vy += o->f * s->ny[i];
        }
        v[i] = c == SD_RENDER_CONTACTS ? (double)f->nc[i]
                                       : sqrt(vx * vx + vy * vy);
    }
    snprintf(label, len, "%s",
             c == SD_RENDER_CONTACTS ? "contacts"
             : c == SD_RENDER_SPEED  ? "|v| [r0/t0]"
                                     : "|F| [eps/r0]");
    sd_force_free(f);
    sd_cells_pairs_free(&pairs);
    return st;
}

enum sd_status sd_render_bonds(const struct sd_state *s,
                               struct sd_render_bond **out, size_t *n,
                               struct sd_error *err)
{
    struct sd_pairs pairs;
    struct sd_render_bond *b = NULL;
    enum sd_status st;
    size_t k;
    *out = NULL;
    *n = 0;
    sd_cells_pairs_init(&pairs);
    st = sd_cells_pairs_cell(s, 0.0, &pairs, err);
    if (st == SD_OK) {
        b = malloc((2 * pairs.n + 1) * sizeof *b);
        if (b == NULL)
            st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                              "no memory for %zu bonds", 2 * pairs.n);
    }
    for (k = 0; st == SD_OK && k < pairs.n; k++) {
        const size_t i = pairs.i[k], j = pairs.j[k];
        const double d = s->a[i] + s->a[j];
        double dx = s->x[i] - s->x[j], dy = s->y[i] - s->y[j], x, u, fm;
        int side;
        sd_box_min_image(&s->box, &dx, &dy);
        x = 1.0 - sqrt(dx * dx + dy * dy) / d;
        if (!(x > 0.0))
            continue;
        fm = s->potential == SD_POTENTIAL_HERTZIAN
                 ? sd_potential_hertzian(x, 1.0 / d, &u)
                 : sd_potential_harmonic(x, 1.0 / d, &u);
        /* r_ij = r_i - r_j: from i the other centre is at -r_ij. */
        for (side = 0; side < 2; side++) {
            struct sd_render_bond *e = &b[(*n)++];
            e->x = side ? s->x[j] : s->x[i];
            e->y = side ? s->y[j] : s->y[i];
            e->dx = side ? dx : -dx;
            e->dy = side ? dy : -dy;
            e->force = fm;
        }
    }
    sd_cells_pairs_free(&pairs);
    if (st != SD_OK) {
        free(b);
        *n = 0;
        return st;
    }
    *out = b;
    return SD_OK;
}

/* A name that goes into a gnuplot string: no quote, backslash or %. */
static enum sd_status plain_name(const char *what, const char *name,
                                 struct sd_error *err)
{
    if (strpbrk(name, "'\"\\%") != NULL)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s = %s: a quote, backslash or %% in it would break "
                        "the gnuplot script; rename it",
                        what, name);
    return SD_OK;
}

/* Disks that fit the box: with a side of at least 4 times the largest
 * radius every disk meets the box at most 4 times (the images drawn). */
static enum sd_status fits(const struct sd_state *s, const char *path,
                           struct sd_error *err)
{
    double a = 0.0;
    size_t i;
    for (i = 0; i < s->N; i++)
        a = fmax(a, s->a[i]);
    if (!(s->box.L >= 4.0 * a))
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s: box side L = %.17g is below 4 times the largest "
                        "radius %.17g: not a state softdisk can draw",
                        path, s->box.L, a);
    return SD_OK;
}

/* PNG's path with ".png" replaced by @p ext. */
static enum sd_status sibling(const char *png, const char *suffix,
                              const char *ext, char *buf, size_t len,
                              struct sd_error *err)
{
    const size_t n = strlen(png);
    if (n < 5 || strcmp(png + n - 4, suffix) != 0)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "out = %s: the picture's name must "
                        "end in %s",
                        png, suffix);
    if (n + 1 > len || strpbrk(png, "'\"\\") != NULL)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "out = %s: too long, or a quote or backslash in it",
                        png);
    snprintf(buf, len, "%.*s%s", (int)(n - 4), png, ext);
    return SD_OK;
}

/* The circles with their values into DAT. */
static enum sd_status write_data(const char *dat,
                                 const struct sd_render_disk *d, size_t n,
                                 const char *label, struct sd_error *err)
{
    struct sd_io_atomic at;
    enum sd_status st = sd_io_atomic_open(&at, dat, err);
    size_t k;
    if (st != SD_OK)
        return st;
    fprintf(at.fp,
            "# softdisk render: one circle per disk and per image that "
            "crosses into the box\n# x[r0] y[r0] radius[r0] %s label\n",
            label);
    for (k = 0; k < n; k++)
        fprintf(at.fp, "%.10g %.10g %.10g %.10g %zu\n", d[k].x, d[k].y, d[k].a,
                d[k].v, d[k].id);
    return sd_io_atomic_commit(&at, err);
}

/* The box [0, L]^2 drawn to scale. gnuplot leaves out every circle whose
 * centre is outside the plotted range, so the range reaches @p amax (the
 * largest radius) beyond the box, where the centres of the images that
 * cross into it lie, and white panels in front cover what is outside the
 * box; its outline is the frame. */
static void put_box(FILE *fp, double L, double amax)
{
    /* The panels reach a little beyond the range, over the seam where
     * the circles are cut at it. */
    const double m = 1.02 * amax, w = 1.1 * m;
    fprintf(fp,
            "set size ratio -1\nset xrange [%.17g:%.17g]\n"
            "set yrange [%.17g:%.17g]\nunset border\nset tics out nomirror\n"
            "set object 1 rect from %.17g,%.17g to 0,%.17g front noclip fc "
            "rgb 'white' fs solid noborder\n"
            "set object 2 rect from %.17g,%.17g to %.17g,%.17g front noclip "
            "fc rgb 'white' fs solid noborder\n"
            "set object 3 rect from 0,%.17g to %.17g,0 front noclip fc rgb "
            "'white' fs solid noborder\n"
            "set object 4 rect from 0,%.17g to %.17g,%.17g front noclip fc "
            "rgb 'white' fs solid noborder\n"
            "set object 5 rect from 0,0 to %.17g,%.17g front fs empty border "
            "lc rgb 'black' lw 1.5\n",
            -m, L + m, -m, L + m, -w, -w, L + w, L, -w, L + w, L + w, -w, L, L,
            L, L + w, L, L);
}

/* The largest radius of @p s. */
static double largest_radius(const struct sd_state *s)
{
    double a = 0.0;
    size_t i;
    for (i = 0; i < s->N; i++)
        a = fmax(a, s->a[i]);
    return a;
}

/* The colour bar of colour @p c over [lo, hi]: two colours for the
 * species, one per whole number for contacts, a rainbow otherwise. */
static void put_palette(FILE *fp, enum sd_render_color c, double lo, double hi)
{
    if (c == SD_RENDER_SPECIES) {
        fprintf(fp,
                "set palette defined (0 '#3b6fb6', 1 '#e8892b')\n"
                "set palette maxcolors 2\nset cbtics (%.6g, %.6g)\n",
                lo, hi);
    } else if (c == SD_RENDER_CONTACTS) {
        /* One colour per whole number, centred on it; at least two (a
         * palette of one colour is no palette to gnuplot). */
        lo = floor(lo + 0.5);
        hi = floor(hi + 0.5) > lo ? floor(hi + 0.5) : lo + 1.0;
        fprintf(fp,
                "set cbrange [%.17g:%.17g]\nset cbtics 1\n"
                "set palette maxcolors %d\nset palette rgb 33,13,10\n",
                lo - 0.5, hi + 0.5, (int)(hi - lo) + 1);
    } else {
        fprintf(fp, "set palette rgb 33,13,10\n");
    }
}

/* The width class of each bond, 1 to 4 by |f| / max |f| in quarters. */
static int width_class(double f, double fmax)
{
    const int k = fmax > 0.0 ? (int)ceil(4.0 * f / fmax) : 1;
    return k < 1 ? 1 : (k > 4 ? 4 : k);
}

/* The network into NET: a segment per bond, with its width class. */
static enum sd_status write_net(const char *net, const struct sd_state *s,
                                struct sd_render_info *in, struct sd_error *err)
{
    struct sd_render_bond *b = NULL;
    struct sd_io_atomic at;
    size_t n = 0, k;
    enum sd_status st = sd_render_bonds(s, &b, &n, err);
    if (st == SD_OK)
        st = sd_io_atomic_open(&at, net, err);
    if (st != SD_OK) {
        free(b);
        return st;
    }
    in->bonds = n;
    in->fmax = 0.0;
    for (k = 0; k < n; k++)
        in->fmax = fmax(in->fmax, b[k].force);
    fprintf(at.fp,
            "# softdisk render: the contact-force network, each contact from "
            "both centres towards the other's nearest image\n"
            "# x[r0] y[r0] dx[r0] dy[r0] |f_ij|[eps/r0] width_class(1-4: "
            "|f_ij|/max in quarters; max %.6g eps/r0)\n",
            in->fmax);
    for (k = 0; k < n; k++)
        fprintf(at.fp, "%.10g %.10g %.10g %.10g %.6g %d\n", b[k].x, b[k].y,
                b[k].dx, b[k].dy, b[k].force,
                width_class(b[k].force, in->fmax));
    free(b);
    return sd_io_atomic_commit(&at, err);
}

/* The script: the box to scale, the circles filled by the palette, the
 * network over them (@p net, or NULL). */
static enum sd_status write_script(const char *gp, const char *dat,
                                   const char *net, const char *png,
                                   const char *state, enum sd_render_color c,
                                   const struct sd_render_info *in,
                                   struct sd_error *err)
{
    struct sd_io_atomic at;
    enum sd_status st = sd_io_atomic_open(&at, gp, err);
    double lo = in->vmin, hi = in->vmax;
    char le[64] = "";
    if (st != SD_OK)
        return st;
    if (in->lees_edwards)
        snprintf(le, sizeof le, ", Lees-Edwards offset %.4g r0", in->offset);
    if (!(hi > lo))
        hi = lo + (lo != 0.0 ? fabs(lo) * 1e-3 : 1.0);
    fprintf(at.fp,
            "# softdisk render: gnuplot %s\n"
            "if (!exists('suffix')) suffix = ''\n"
            "set terminal pngcairo noenhanced size 900,820 font ',11'\n"
            "set output '%s'.suffix\n"
            "set xlabel 'x [r0]'\nset ylabel 'y [r0]'\n"
            "set cblabel '%s'\nset cbrange [%.17g:%.17g]\n"
            "set title \"%s: N = %zu, L = %.6g r0%s; colour: %s\"\n"
            "set style fill solid 1.0 noborder\nset key below\n",
            gp, png, in->label, lo, hi, state, in->N, in->L, le,
            sd_render_color_name(c));
    put_box(at.fp, in->L, in->amax);
    put_palette(at.fp, c, lo, hi);
    fprintf(at.fp, "plot '%s' using 1:2:3:4 with circles lc palette notitle",
            dat);
    if (net != NULL) {
        static const double lw[] = {0.5, 1.2, 2.2, 3.5};
        int k;
        for (k = 1; k <= 4; k++)
            fprintf(
                at.fp,
                ", \\\n  '%s' using ($6 == %d ? $1 : NaN):2:3:4 with vectors "
                "nohead lw %.1f lc rgb 'black' %s",
                net, k, lw[k - 1],
                k == 4 ? "title 'contact forces, width by |f_ij|'" : "notitle");
    }
    fputc('\n', at.fp);
    return sd_io_atomic_commit(&at, err);
}

enum sd_status sd_render_prepare(const char *state,
                                 const struct sd_render_options *o,
                                 const char *png, struct sd_io_plot *plot,
                                 struct sd_render_info *info,
                                 struct sd_error *err)
{
    char dat[SD_PATH_MAX], gp[SD_PATH_MAX], net[SD_PATH_MAX];
    struct sd_state *s = NULL;
    struct sd_render_disk *d = NULL;
    double *v = NULL;
    enum sd_status st;
    size_t k, n = 0;
    memset(info, 0, sizeof *info);
    st = sibling(png, ".png", ".dat", dat, sizeof dat, err);
    if (st == SD_OK)
        st = sibling(png, ".png", ".gp", gp, sizeof gp, err);
    if (st == SD_OK)
        st = sibling(png, ".png", ".net", net, sizeof net, err);
    if (st == SD_OK)
        st = plain_name("state", state, err);
    if (st == SD_OK)
        st = sd_io_read_xyz(state, -1, &s, err);
    if (st == SD_OK)
        st = fits(s, state, err);
    if (st != SD_OK) {
        sd_state_free(s);
        return st;
    }
    v = malloc(s->N * sizeof *v);
    d = malloc(9 * s->N * sizeof *d);
    if (v == NULL || d == NULL)
        st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                          "no memory for %zu disks", s->N);
    if (st == SD_OK)
        st = sd_render_values(s, o, v, info->label, sizeof info->label, err);
    if (st == SD_OK) {
        n = sd_render_images(s, d);
        info->N = s->N;
        info->circles = n;
        info->L = s->box.L;
        info->lees_edwards = s->box.lees_edwards;
        info->amax = largest_radius(s);
        info->offset = s->box.lees_edwards ? s->box.offset : 0.0;
        info->vmin = HUGE_VAL;
        info->vmax = -HUGE_VAL;
        for (k = 0; k < n; k++) {
            d[k].v = v[d[k].id];
            info->vmin = fmin(info->vmin, d[k].v);
            info->vmax = fmax(info->vmax, d[k].v);
        }
        st = write_data(dat, d, n, info->label, err);
    }
    if (st == SD_OK && o->network)
        st = write_net(net, s, info, err);
    if (st == SD_OK)
        st = write_script(gp, dat, o->network ? net : NULL, png, state,
                          o->color, info, err);
    if (st == SD_OK) {
        sd_io_plot_init(plot, gp, "render", dat);
        sd_io_plot_add(plot, png);
    }
    free(v);
    free(d);
    sd_state_free(s);
    return st;
}

/* One frame: snapshot @p path into @p s (positions, box) and its
 * circles with the colour quantity, as block @p k of @p fp. */
static enum sd_status put_frame(FILE *fp, const char *path, struct sd_state *s,
                                const struct sd_render_options *o, double *v,
                                struct sd_render_disk *d,
                                struct sd_render_movie *m, double *t,
                                double *strain, struct sd_error *err)
{
    struct sd_corr_snapshot snap;
    struct sd_render_options oo = *o;
    enum sd_status st = sd_corr_snapshot_read(path, &snap, err);
    size_t i, n;
    if (st != SD_OK)
        return st;
    if (snap.N != s->N) {
        sd_corr_snapshot_free(&snap);
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "%s has N = %zu, the run's initial.xyz %zu", path,
                        snap.N, s->N);
    }
    for (i = 0; i < s->N; i++) {
        s->x[i] = snap.x[i];
        s->y[i] = snap.y[i];
        if (o->color == SD_RENDER_NONAFFINE)
            v[i] = sqrt(snap.dvx[i] * snap.dvx[i] + snap.dvy[i] * snap.dvy[i]);
    }
    s->box = snap.box;
    *t = snap.t;
    *strain = snap.box.gamma;
    if (m->frames == 0)
        m->first = snap.step;
    m->last = snap.step;
    sd_corr_snapshot_free(&snap);
    if (o->color == SD_RENDER_NONAFFINE) {
        snprintf(m->label, sizeof m->label, "|dv| [r0/t0]");
    } else {
        oo.snapshot = NULL;
        st = sd_render_values(s, &oo, v, m->label, sizeof m->label, err);
        if (st != SD_OK)
            return st;
    }
    n = sd_render_images(s, d);
    for (i = 0; i < n; i++) {
        d[i].v = v[d[i].id];
        m->vmin = fmin(m->vmin, d[i].v);
        m->vmax = fmax(m->vmax, d[i].v);
        fprintf(fp, "%.8g %.8g %.8g %.8g\n", d[i].x, d[i].y, d[i].a, d[i].v);
    }
    fprintf(fp, "\n\n");
    return SD_OK;
}

/* The film's script: one frame per block, the title from the arrays. */
static enum sd_status write_movie_script(const char *gp, const char *dat,
                                         const char *gif, const char *rundir,
                                         const struct sd_state *s,
                                         const struct sd_render_options *o,
                                         const struct sd_render_movie *m,
                                         const double *t, const double *strain,
                                         struct sd_error *err)
{
    struct sd_io_atomic at;
    enum sd_status st = sd_io_atomic_open(&at, gp, err);
    double lo = m->vmin, hi = m->vmax;
    size_t k;
    if (st != SD_OK)
        return st;
    if (!(hi > lo))
        hi = lo + (lo != 0.0 ? fabs(lo) * 1e-3 : 1.0);
    fprintf(
        at.fp,
        "# softdisk animate: gnuplot %s\n"
        "if (!exists('suffix')) suffix = ''\n"
        "set terminal gif animate noenhanced delay 20 size 700,640 font ',10'\n"
        "set output '%s'.suffix\n"
        "set xlabel 'x [r0]'\nset ylabel 'y [r0]'\n"
        "set cblabel '%s'\nset cbrange [%.17g:%.17g]\n"
        "set style fill solid 1.0 noborder\n",
        gp, gif, m->label, lo, hi);
    put_box(at.fp, s->box.L, largest_radius(s));
    put_palette(at.fp, o->color, lo, hi);
    fprintf(at.fp, "array T[%zu]\narray G[%zu]\n", m->frames, m->frames);
    for (k = 0; k < m->frames; k++)
        fprintf(at.fp, "T[%zu] = %.10g; G[%zu] = %.10g\n", k + 1, t[k], k + 1,
                strain[k]);
    fprintf(at.fp,
            "do for [k = 1:%zu] {\n"
            "  set title sprintf(\"%s: t = %%.6g t0, strain %%.4g, frame %%d "
            "of %zu; colour: %s\", T[k], G[k], k)\n"
            "  plot '%s' index (k - 1) using 1:2:3:4 with circles lc palette "
            "notitle\n}\n",
            m->frames, rundir, m->frames, sd_render_color_name(o->color), dat);
    return sd_io_atomic_commit(&at, err);
}

enum sd_status
sd_render_animate(const char *rundir, const struct sd_render_options *o,
                  size_t every, const char *gif, struct sd_io_plot *plot,
                  struct sd_render_movie *info, struct sd_error *err)
{
    char dat[SD_PATH_MAX], gp[SD_PATH_MAX], init[SD_PATH_MAX];
    char **names = NULL;
    struct sd_state *s = NULL;
    struct sd_render_disk *d = NULL;
    struct sd_io_atomic at;
    double *v = NULL, *t = NULL, *g = NULL;
    size_t k, n = 0;
    enum sd_status st;
    memset(info, 0, sizeof *info);
    info->vmin = HUGE_VAL;
    info->vmax = -HUGE_VAL;
    SD_ASSERT(every >= 1);
    if (o->color == SD_RENDER_SPEED || o->snapshot != NULL || o->network)
        SD_RETURN_ERROR(err, SD_EINVAL,
                        "animate: color = speed, snapshot and network are "
                        "for softdisk render (f changes in time; the "
                        "snapshots are the run's)");
    st = sibling(gif, ".gif", ".dat", dat, sizeof dat, err);
    if (st == SD_OK)
        st = sibling(gif, ".gif", ".gp", gp, sizeof gp, err);
    if (st == SD_OK)
        st = plain_name("RUNDIR", rundir, err);
    if (st == SD_OK)
        st = sd_corr_snapshot_list(rundir, &names, &n, err);
    if (st == SD_OK) {
        info->snapshots = n;
        info->frames = (n + every - 1) / every;
        if (info->frames > SD_RENDER_MAX_FRAMES)
            st = sd_error_set(err, SD_EINVAL, __FILE__, __LINE__,
                              "%zu snapshots at every = %zu give %zu frames, "
                              "more than %d: use a larger every",
                              n, every, info->frames, SD_RENDER_MAX_FRAMES);
    }
    snprintf(init, sizeof init, "%s/initial.xyz", rundir);
    if (st == SD_OK)
        st = sd_io_read_xyz(init, -1, &s, err);
    if (st == SD_OK)
        st = fits(s, init, err);
    if (st == SD_OK) {
        v = malloc(s->N * sizeof *v);
        d = malloc(9 * s->N * sizeof *d);
        t = malloc(info->frames * sizeof *t);
        g = malloc(info->frames * sizeof *g);
        if (v == NULL || d == NULL || t == NULL || g == NULL)
            st = sd_error_set(err, SD_ENOMEM, __FILE__, __LINE__,
                              "no memory for the frames");
    }
    if (st == SD_OK)
        st = sd_io_atomic_open(&at, dat, err);
    if (st == SD_OK) {
        const size_t frames = info->frames;
        fprintf(at.fp,
                "# softdisk animate: one block per frame (every %zu-th "
                "snapshot); x[r0] y[r0] radius[r0] value\n",
                every);
        for (info->frames = 0, k = 0; st == SD_OK && k < n; k += every) {
            st = put_frame(at.fp, names[k], s, o, v, d, info, &t[info->frames],
                           &g[info->frames], err);
            info->frames += st == SD_OK;
        }
        SD_ASSERT(st != SD_OK || info->frames == frames);
        if (st == SD_OK)
            st = sd_io_atomic_commit(&at, err);
        else
            sd_io_atomic_abort(&at);
    }
    if (st == SD_OK)
        st = write_movie_script(gp, dat, gif, rundir, s, o, info, t, g, err);
    if (st == SD_OK) {
        sd_io_plot_init(plot, gp, "animate", dat);
        sd_io_plot_add(plot, gif);
    }
    sd_corr_snapshot_list_free(names, n);
    free(v);
    free(d);
    free(t);
    free(g);
    sd_state_free(s);
    return st;
}
