/* softdisk render: the images drawn, against hand-worked cases; the
 * colour quantities against brute-force forces and a written snapshot. */
#include "testlib.h"

#include "softdisk/box.h"
#include "softdisk/corr.h"
#include "softdisk/force.h"
#include "softdisk/io.h"
#include "softdisk/render.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* A state of @p n disks in a box of side 10, positions and radii given. */
static struct sd_state *tiny(size_t n, const double *x, const double *y,
                             const double *a, int le, double offset)
{
    struct sd_state *s = sd_state_alloc(n);
    struct sd_error err;
    size_t i;
    assert_non_null(s);
    assert_int_equal(sd_box_init(&s->box, 10.0, le, &err), SD_OK);
    if (le)
        assert_int_equal(sd_box_set_shear(&s->box, offset / 10.0, offset, &err),
                         SD_OK);
    for (i = 0; i < n; i++) {
        s->x[i] = x[i];
        s->y[i] = y[i];
        s->a[i] = a[i];
    }
    return s;
}

/* 1 if a circle at (x, y) of disk id is in out[0, n). */
static int has(const struct sd_render_disk *out, size_t n, double x, double y,
               size_t id)
{
    size_t k;
    for (k = 0; k < n; k++)
        if (fabs(out[k].x - x) < 1e-12 && fabs(out[k].y - y) < 1e-12 &&
            out[k].id == id)
            return 1;
    return 0;
}

/* A disk in the corner of a periodic box is drawn 4 times, one in the
 * middle once; under Lees-Edwards the image across the top sits at
 * x + Delta, the one across the bottom at x - Delta. */
static void test_render_images_periodic_and_lees_edwards(void **state)
{
    static const double x[] = {0.5, 5.0}, y[] = {0.5, 5.0}, a[] = {1.0, 1.0};
    static const double xt[] = {4.0}, yt[] = {9.6}, at[] = {1.0};
    struct sd_render_disk out[18];
    struct sd_state *s = tiny(2, x, y, a, 0, 0.0);
    size_t n;
    (void)state;
    n = sd_render_images(s, out);
    assert_int_equal(n, 5);
    assert_true(has(out, n, 0.5, 0.5, 0));
    assert_true(has(out, n, 10.5, 0.5, 0));
    assert_true(has(out, n, 0.5, 10.5, 0));
    assert_true(has(out, n, 10.5, 10.5, 0));
    assert_true(has(out, n, 5.0, 5.0, 1));
    sd_state_free(s);
    /* Offset 3: the corner disk's image one cell up is at (3.5, 10.5);
     * to the right (10.5, 0.5); nothing at (0.5, 10.5) any more. */
    s = tiny(2, x, y, a, 1, 3.0);
    n = sd_render_images(s, out);
    assert_int_equal(n, 4);
    assert_true(has(out, n, 0.5, 0.5, 0));
    assert_true(has(out, n, 10.5, 0.5, 0));
    assert_true(has(out, n, 3.5, 10.5, 0));
    assert_false(has(out, n, 0.5, 10.5, 0));
    sd_state_free(s);
    /* A disk at the top (y = 9.6) leaves through it: its image one cell
     * down is at (4 - 3, 9.6 - 10) = (1, -0.4). */
    s = tiny(1, xt, yt, at, 1, 3.0);
    n = sd_render_images(s, out);
    assert_int_equal(n, 2);
    assert_true(has(out, n, 4.0, 9.6, 0));
    assert_true(has(out, n, 1.0, -0.4, 0));
    sd_state_free(s);
}

/* The quantity of colour c (snapshot snap) into v. */
static enum sd_status values(struct sd_state *s, struct sd_render_options *o,
                             enum sd_render_color c, const char *snap,
                             double *v, char *label, struct sd_error *err)
{
    o->color = c;
    o->snapshot = snap;
    return sd_render_values(s, o, v, label, 64, err);
}

/* contacts and |F| are those of a brute-force pair list; species the
 * radii; nonaffine |dv| of a snapshot, whose positions are drawn. */
static void test_render_values_against_brute_force(void **state)
{
    struct sd_state *s = sd_test_random_state(64, 0.92, SD_POTENTIAL_HARMONIC,
                                              1, sd_test_seed(7));
    struct sd_forces *f;
    struct sd_corr_snapshot snap;
    struct sd_render_options o;
    struct sd_error err;
    double v[64];
    char label[64], path[600];
    size_t i;
    (void)state;
    assert_non_null(s);
    sd_render_defaults(&o);
    assert_int_equal(sd_box_set_shear(&s->box, 0.1, 0.1 * s->box.L, &err),
                     SD_OK);
    f = sd_test_forces_brute(s, SD_FORCE_ALL);
    assert_int_equal(values(s, &o, SD_RENDER_CONTACTS, NULL, v, label, &err),
                     SD_OK);
    for (i = 0; i < s->N; i++)
        assert_true(v[i] == (double)f->nc[i]);
    assert_int_equal(values(s, &o, SD_RENDER_FORCE, NULL, v, label, &err),
                     SD_OK);
    assert_string_equal(label, "|F| [eps/r0]");
    for (i = 0; i < s->N; i++)
        sd_assert_bits_equal(v[i],
                             sqrt(f->fx[i] * f->fx[i] + f->fy[i] * f->fy[i]));
    assert_int_equal(values(s, &o, SD_RENDER_SPECIES, NULL, v, label, &err),
                     SD_OK);
    for (i = 0; i < s->N; i++)
        sd_assert_bits_equal(v[i], s->a[i]);
    sd_force_free(f);
    /* A snapshot of 3-4-5 velocities at shifted positions. */
    assert_int_equal(sd_corr_snapshot_init(&snap, s->N, &err), SD_OK);
    snap.box = s->box;
    for (i = 0; i < s->N; i++) {
        snap.x[i] = fmod(s->x[i] + 0.25, s->box.L);
        snap.y[i] = s->y[i];
        snap.dvx[i] = 3e-3 * (double)(i % 3);
        snap.dvy[i] = 4e-3 * (double)(i % 3);
    }
    snprintf(path, sizeof path, "%s/snap.txt", sd_test_tmpdir());
    assert_int_equal(sd_corr_snapshot_write(path, &snap, &err), SD_OK);
    assert_int_equal(values(s, &o, SD_RENDER_NONAFFINE, NULL, v, label, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "snapshot"));
    assert_int_equal(values(s, &o, SD_RENDER_FORCE, path, v, label, &err),
                     SD_EINVAL);
    assert_int_equal(values(s, &o, SD_RENDER_NONAFFINE, path, v, label, &err),
                     SD_OK);
    for (i = 0; i < s->N; i++) {
        sd_assert_close(v[i], 5e-3 * (double)(i % 3), 1e-15, 1e-18);
        sd_assert_bits_equal(s->x[i], snap.x[i]);
    }
    sd_corr_snapshot_free(&snap);
    sd_state_free(s);
    /* A snapshot of another size is refused. */
    s = sd_test_random_state(32, 0.9, SD_POTENTIAL_HARMONIC, 0, 3);
    assert_int_equal(values(s, &o, SD_RENDER_NONAFFINE, path, v, label, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "not the same run"));
    sd_state_free(s);
}

/* speed is |F_i + f n_i| with the state's directions; it needs f and
 * directions, and f is refused for other colours. */
static void test_render_speed_of_an_srf_state(void **state)
{
    struct sd_state *s = sd_test_packing(64, 0.9, SD_POTENTIAL_HARMONIC, 3, 1);
    struct sd_forces *f;
    struct sd_render_options o;
    struct sd_error err;
    double v[64];
    char label[64];
    size_t i;
    (void)state;
    assert_non_null(s);
    assert_non_null(s->nx);
    sd_render_defaults(&o);
    assert_int_equal(values(s, &o, SD_RENDER_SPEED, NULL, v, label, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "f = F"));
    o.f = 2.5e-3;
    assert_int_equal(values(s, &o, SD_RENDER_FORCE, NULL, v, label, &err),
                     SD_EINVAL);
    assert_int_equal(values(s, &o, SD_RENDER_SPEED, NULL, v, label, &err),
                     SD_OK);
    assert_string_equal(label, "|v| [r0/t0]");
    f = sd_test_forces_brute(s, SD_FORCE_ALL);
    for (i = 0; i < s->N; i++) {
        const double vx = f->fx[i] + 2.5e-3 * s->nx[i];
        const double vy = f->fy[i] + 2.5e-3 * s->ny[i];
        sd_assert_bits_equal(v[i], sqrt(vx * vx + vy * vy));
    }
    sd_force_free(f);
    free(s->nx);
    free(s->ny);
    s->nx = s->ny = NULL;
    assert_int_equal(values(s, &o, SD_RENDER_SPEED, NULL, v, label, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "no directions"));
    sd_state_free(s);
}

/* The network: every overlapping pair of a brute-force search twice,
 * once from each centre, pointing at the other's nearest image, with
 * the harmonic |f_ij| = x / d. */
static void test_render_bonds_are_the_contacts(void **state)
{
    struct sd_state *s = sd_test_random_state(48, 0.92, SD_POTENTIAL_HARMONIC,
                                              1, sd_test_seed(11));
    struct sd_render_bond *b = NULL;
    struct sd_error err;
    size_t n = 0, i, j, k, pairs = 0;
    (void)state;
    assert_non_null(s);
    assert_int_equal(sd_box_set_shear(&s->box, 0.3, 0.3 * s->box.L, &err),
                     SD_OK);
    assert_int_equal(sd_render_bonds(s, &b, &n, &err), SD_OK);
    for (i = 0; i < s->N; i++)
        for (j = i + 1; j < s->N; j++) {
            double dx = s->x[i] - s->x[j], dy = s->y[i] - s->y[j], x;
            int found = 0;
            sd_box_min_image(&s->box, &dx, &dy);
            x = 1.0 - sqrt(dx * dx + dy * dy) / (s->a[i] + s->a[j]);
            if (!(x > 0.0))
                continue;
            pairs++;
            for (k = 0; k < n; k++) {
                /* From i: i's centre plus the segment is j's image. */
                double ex = b[k].x + b[k].dx - s->x[j];
                double ey = b[k].y + b[k].dy - s->y[j];
                if (b[k].x != s->x[i] || b[k].y != s->y[i])
                    continue;
                sd_box_min_image(&s->box, &ex, &ey);
                if (fabs(ex) < 1e-12 && fabs(ey) < 1e-12) {
                    found++;
                    sd_assert_close(b[k].force, x / (s->a[i] + s->a[j]), 1e-15,
                                    0.0);
                }
            }
            assert_int_equal(found, 1);
        }
    assert_true(pairs > 0);
    assert_int_equal(n, 2 * pairs);
    free(b);
    sd_state_free(s);
}

/* The files of a render: data of every circle, a script that draws them
 * to scale; a name without .png refused before anything is written. */
static void test_render_prepare_writes_data_and_script(void **state)
{
    struct sd_state *s =
        sd_test_random_state(32, 0.9, SD_POTENTIAL_HERTZIAN, 0, 5);
    struct sd_io_plot plot;
    struct sd_render_info info;
    struct sd_render_options o;
    struct sd_error err;
    char xyz[600], png[600], dat[600], gp[600], *text;
    const char *dir = sd_test_tmpdir();
    size_t lines = 0;
    const char *c;
    (void)state;
    snprintf(xyz, sizeof xyz, "%s/s.xyz", dir);
    snprintf(png, sizeof png, "%s/pic.png", dir);
    snprintf(dat, sizeof dat, "%s/pic.dat", dir);
    snprintf(gp, sizeof gp, "%s/pic.gp", dir);
    assert_int_equal(sd_io_write_xyz(xyz, s, &err), SD_OK);
    sd_render_defaults(&o);
    o.color = SD_RENDER_CONTACTS;
    assert_int_equal(sd_render_prepare(xyz, &o, "pic.jpg", &plot, &info, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, ".png"));
    assert_int_equal(sd_render_prepare(xyz, &o, png, &plot, &info, &err),
                     SD_OK);
    assert_int_equal(info.N, 32);
    assert_true(info.circles >= 32);
    assert_true(plot.ready);
    text = sd_test_slurp(dat, NULL);
    assert_non_null(text);
    for (c = text; *c; c++)
        lines += *c == '\n';
    assert_int_equal(lines, info.circles + 2);
    free(text);
    text = sd_test_slurp(gp, NULL);
    assert_non_null(text);
    assert_non_null(strstr(text, "with circles lc palette"));
    assert_non_null(strstr(text, "set size ratio -1"));
    /* The range reaches beyond the box, so that gnuplot draws the images
     * whose centres lie outside it; panels in front hide the rest. */
    assert_non_null(strstr(text, "set xrange [-"));
    assert_non_null(strstr(text, "set object 5 rect from 0,0 to"));
    assert_non_null(strstr(text, "set cbtics 1"));
    assert_null(strstr(text, "with vectors"));
    free(text);
    /* With the network: a .net file of 2 segments per contact, drawn. */
    o.network = 1;
    assert_int_equal(sd_render_prepare(xyz, &o, png, &plot, &info, &err),
                     SD_OK);
    text = sd_test_slurp(gp, NULL);
    assert_non_null(text);
    assert_non_null(strstr(text, "with vectors nohead lw 3.5"));
    free(text);
    snprintf(dat, sizeof dat, "%s/pic.net", dir);
    text = sd_test_slurp(dat, NULL);
    assert_non_null(text);
    for (lines = 0, c = text; *c; c++)
        lines += *c == '\n';
    assert_int_equal(lines, info.bonds + 2);
    free(text);
    sd_state_free(s);
}

/* A run folder with 3 snapshots: every = 2 draws steps 0 and 20, one
 * block each, with their times in the frame titles; no snapshots, a name
 * not .gif, or color = speed refused. */
static void test_render_animate_draws_every_kth_snapshot(void **state)
{
    struct sd_state *s =
        sd_test_random_state(16, 0.85, SD_POTENTIAL_HARMONIC, 1, 9);
    struct sd_corr_snapshot snap;
    struct sd_render_options o;
    struct sd_render_movie m;
    struct sd_io_plot plot;
    struct sd_error err;
    char dir[600], path[700], gif[700], *text;
    const char *c;
    size_t k, i, blocks = 0;
    (void)state;
    snprintf(dir, sizeof dir, "%s/run", sd_test_tmpdir());
    mkdir(dir, 0777);
    snprintf(path, sizeof path, "%s/initial.xyz", dir);
    assert_int_equal(sd_io_write_xyz(path, s, &err), SD_OK);
    snprintf(gif, sizeof gif, "%s/film.gif", dir);
    sd_render_defaults(&o);
    o.color = SD_RENDER_NONAFFINE;
    assert_int_equal(sd_render_animate(dir, &o, 1, gif, &plot, &m, &err),
                     SD_EIO);
    assert_non_null(strstr(err.msg, "snapshot_every"));
    snprintf(path, sizeof path, "%s/%s", dir, SD_CORR_SNAPSHOT_DIR);
    mkdir(path, 0777);
    assert_int_equal(sd_corr_snapshot_init(&snap, s->N, &err), SD_OK);
    for (k = 0; k < 3; k++) {
        snap.step = 10 * k;
        snap.t = 1.5 * (double)k;
        snap.box = s->box;
        assert_int_equal(sd_box_set_shear(&snap.box, 0.01 * (double)k,
                                          0.01 * (double)k * s->box.L, &err),
                         SD_OK);
        for (i = 0; i < s->N; i++) {
            snap.x[i] = s->x[i];
            snap.y[i] = s->y[i];
            snap.dvx[i] = 1e-3 * (double)k;
            snap.dvy[i] = 0.0;
        }
        sd_corr_snapshot_path(path, sizeof path, dir, snap.step);
        assert_int_equal(sd_corr_snapshot_write(path, &snap, &err), SD_OK);
    }
    sd_corr_snapshot_free(&snap);
    assert_int_equal(sd_render_animate(dir, &o, 2, "film.png", &plot, &m, &err),
                     SD_EINVAL);
    o.color = SD_RENDER_SPEED;
    o.f = 1e-3;
    assert_int_equal(sd_render_animate(dir, &o, 2, gif, &plot, &m, &err),
                     SD_EINVAL);
    sd_render_defaults(&o);
    o.color = SD_RENDER_NONAFFINE;
    assert_int_equal(sd_render_animate(dir, &o, 2, gif, &plot, &m, &err),
                     SD_OK);
    assert_int_equal(m.snapshots, 3);
    assert_int_equal(m.frames, 2);
    assert_int_equal(m.first, 0);
    assert_int_equal(m.last, 20);
    sd_assert_close(m.vmax, 2e-3, 1e-15, 0.0);
    snprintf(path, sizeof path, "%s/film.dat", dir);
    text = sd_test_slurp(path, NULL);
    assert_non_null(text);
    for (c = text; (c = strstr(c, "\n\n\n")) != NULL; c += 3)
        blocks++;
    assert_int_equal(blocks, 2);
    free(text);
    snprintf(path, sizeof path, "%s/film.gp", dir);
    text = sd_test_slurp(path, NULL);
    assert_non_null(text);
    assert_non_null(strstr(text, "gif animate"));
    assert_non_null(strstr(text, "T[2] = 3; G[2] = 0.02"));
    assert_non_null(strstr(text, "do for [k = 1:2]"));
    free(text);
    sd_state_free(s);
}

/* A box below 4 times the largest radius is refused before anything is
 * drawn; disks that all have one contact get a palette of two colours. */
static void test_render_refuses_too_small_a_box(void **state)
{
    static const double x[] = {4.0, 6.2}, y[] = {5.0, 5.0}, a[] = {1.0, 1.4};
    struct sd_state *s = tiny(2, x, y, a, 0, 0.0);
    struct sd_render_options o;
    struct sd_render_info info;
    struct sd_io_plot plot;
    struct sd_error err;
    char xyz[600], png[600], gp[600], *text;
    const char *dir = sd_test_tmpdir();
    (void)state;
    snprintf(xyz, sizeof xyz, "%s/two.xyz", dir);
    snprintf(png, sizeof png, "%s/two.png", dir);
    snprintf(gp, sizeof gp, "%s/two.gp", dir);
    assert_int_equal(sd_io_write_xyz(xyz, s, &err), SD_OK);
    sd_render_defaults(&o);
    o.color = SD_RENDER_CONTACTS;
    assert_int_equal(sd_render_prepare(xyz, &o, png, &plot, &info, &err),
                     SD_OK);
    text = sd_test_slurp(gp, NULL);
    assert_non_null(text);
    assert_non_null(strstr(text, "set palette maxcolors 2"));
    free(text);
    assert_int_equal(sd_box_init(&s->box, 5.0, 0, &err), SD_OK);
    s->x[0] = 1.5;
    s->x[1] = 3.7;
    s->y[0] = s->y[1] = 2.5;
    assert_int_equal(sd_io_write_xyz(xyz, s, &err), SD_OK);
    assert_int_equal(sd_render_prepare(xyz, &o, png, &plot, &info, &err),
                     SD_EINVAL);
    assert_non_null(strstr(err.msg, "4 times the largest radius"));
    sd_state_free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_render_images_periodic_and_lees_edwards),
        cmocka_unit_test(test_render_values_against_brute_force),
        cmocka_unit_test(test_render_speed_of_an_srf_state),
        cmocka_unit_test(test_render_bonds_are_the_contacts),
        cmocka_unit_test(test_render_prepare_writes_data_and_script),
        cmocka_unit_test(test_render_animate_draws_every_kth_snapshot),
        cmocka_unit_test(test_render_refuses_too_small_a_box),
    };
    return cmocka_run_group_tests_name("render", tests, NULL, NULL);
}
