/* softdisk render and animate: a state file's disks drawn to scale,
 * coloured by one per-disk quantity, and a run's snapshots as a film
 * (docs/render.md). */
#include "app.h"

#include "softdisk/render.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *const app_usage_render =
    "usage: softdisk render STATE.xyz [-o PIC.png] [--color C]\n"
    "                       [--snapshot RUNDIR/snapshots/step-S.txt]\n"
    "                       [--f F] [--network 0|1]\n"
    "\n"
    "Draws the disks of a state file to scale in their box, with the\n"
    "periodic images (shifted by the Lees-Edwards offset across the top\n"
    "and bottom) of the disks that cross its sides, coloured by one\n"
    "per-disk quantity with a colour bar (gnuplot):\n"
    "  species    the radius, r0 (default)\n"
    "  contacts   the number of overlapping neighbours\n"
    "  force      |F_i|, the contact force, eps/r0 (mobility 1: the\n"
    "             velocity relative to the driving)\n"
    "  nonaffine  |dv_i| of a run's velocity snapshot (--snapshot; its\n"
    "             positions are drawn, the radii come from STATE.xyz, e.g.\n"
    "             the run's final.xyz)\n"
    "  speed      |v_i| = |F_i + f n_i| of an SRF state (its directions)\n"
    "             at self-force F (--f; for srf-cpv the run's f then)\n"
    "--network 1 draws the contact-force network over the disks: a line\n"
    "between the centres of each contact, 4 widths by |f_ij| (PIC.net).\n"
    "Writes PIC.png (default: STATE with .png for .xyz), and beside it\n"
    "PIC.dat (one circle per line: x, y, radius, value, label) and PIC.gp\n"
    "(the script). Prints name-value lines: circles (disks and images),\n"
    "L, offset, the quantity's min and max. Exit status: 0 drawn, 1 an\n"
    "error or no gnuplot (PIC.dat and PIC.gp are written), 2 bad\n"
    "arguments.\n";

int app_cmd_render(int argc, char **argv)
{
    const char *state = NULL, *out = NULL;
    char png[SD_PATH_MAX];
    struct sd_render_options o;
    struct sd_io_plot plot;
    struct sd_render_info info;
    struct sd_error err;
    int k, plotted = 0;
    sd_error_clear(&err);
    sd_render_defaults(&o);
    for (k = 1; k < argc; k++) {
        const char *a = argv[k];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            fputs(app_usage_render, stdout);
            return EXIT_SUCCESS;
        }
        if (strcmp(a, "-o") == 0 || strcmp(a, "--out") == 0 ||
            strcmp(a, "--color") == 0 || strcmp(a, "--snapshot") == 0 ||
            strcmp(a, "--f") == 0 || strcmp(a, "--network") == 0) {
            const char *v = k + 1 < argc ? argv[++k] : NULL;
            char *end = NULL;
            if (v == NULL) {
                fprintf(stderr, "softdisk render: %s needs a value\n", a);
                return EXIT_USAGE;
            }
            if (strcmp(a, "--color") == 0) {
                if (sd_render_color_parse(v, &o.color, &err) != SD_OK) {
                    fprintf(stderr, "softdisk render: %s\n", err.msg);
                    return EXIT_USAGE;
                }
            } else if (strcmp(a, "--snapshot") == 0) {
                o.snapshot = v;
            } else if (strcmp(a, "--f") == 0) {
                o.f = strtod(v, &end);
                if (end == v || *end != '\0' || !isfinite(o.f)) {
                    fprintf(stderr, "softdisk render: --f %s: not a number\n",
                            v);
                    return EXIT_USAGE;
                }
            } else if (strcmp(a, "--network") == 0) {
                if (strcmp(v, "0") != 0 && strcmp(v, "1") != 0) {
                    fprintf(stderr, "softdisk render: --network %s: 0 or 1\n",
                            v);
                    return EXIT_USAGE;
                }
                o.network = v[0] == '1';
            } else {
                out = v;
            }
        } else if (a[0] == '-') {
            fprintf(stderr,
                    "softdisk render: unknown option '%s' (see softdisk "
                    "render --help)\n",
                    a);
            return EXIT_USAGE;
        } else if (state == NULL) {
            state = a;
        } else {
            fprintf(stderr,
                    "softdisk render: one state file only ('%s' and '%s' "
                    "given)\n",
                    state, a);
            return EXIT_USAGE;
        }
    }
    if (state == NULL) {
        fprintf(stderr, "softdisk render: missing STATE.xyz (see softdisk "
                        "render --help)\n");
        return EXIT_USAGE;
    }
    if (out == NULL) {
        const size_t n = strlen(state);
        const int xyz = n > 4 && strcmp(state + n - 4, ".xyz") == 0;
        if (n + 5 > sizeof png) {
            fprintf(stderr, "softdisk render: %s: too long a name\n", state);
            return EXIT_USAGE;
        }
        snprintf(png, sizeof png, "%.*s.png", (int)(xyz ? n - 4 : n), state);
        out = png;
    }
    if (sd_render_prepare(state, &o, out, &plot, &info, &err) != SD_OK) {
        fprintf(stderr, "softdisk render: %s\n", err.msg);
        return err.code == SD_EINVAL ? EXIT_USAGE : EXIT_FAILURE;
    }
    if (app_gnuplot(&plot, stderr, &plotted, &err) != SD_OK) {
        fprintf(stderr, "softdisk render: %s\n", err.msg);
        return EXIT_FAILURE;
    }
    printf("circles %zu (%zu disks and their images in the box)\n",
           info.circles, info.N);
    printf("L %.17g r0\n", info.L);
    printf("offset %.17g r0\n", info.offset);
    printf("min %.6g %s\n", info.vmin, info.label);
    printf("max %.6g %s\n", info.vmax, info.label);
    if (o.network)
        printf("bonds %zu (2 per contact), largest |f_ij| %.6g eps/r0\n",
               info.bonds, info.fmax);
    if (plotted)
        printf("render %s\n", out);
    return plotted ? EXIT_SUCCESS : EXIT_FAILURE;
}

const char *const app_usage_animate =
    "usage: softdisk animate RUNDIR [-o FILM.gif] [--color C] [--every K]\n"
    "\n"
    "The velocity snapshots of a run folder (RUNDIR/snapshots/step-S.txt,\n"
    "written with snapshot_every or snapshot_spacing), every K-th (default\n"
    "1), as the frames of an animated GIF: the disks at each snapshot's\n"
    "positions (radii from RUNDIR/initial.xyz) in the box of that moment,\n"
    "with the images its Lees-Edwards offset gives, coloured by C: nonaffine\n"
    "(default, the snapshot's |dv|, r0/t0), species, contacts or force (as\n"
    "softdisk render), one colour bar for the whole film, the time and\n"
    "strain in each frame's title. Writes FILM.gif (default\n"
    "RUNDIR/animation.gif), FILM.dat (a block per frame) and FILM.gp. Exit\n"
    "status: 0 drawn, 1 an error or no gnuplot, 2 bad arguments.\n";

int app_cmd_animate(int argc, char **argv)
{
    const char *dir = NULL, *out = NULL;
    char gif[SD_PATH_MAX];
    struct sd_render_options o;
    struct sd_io_plot plot;
    struct sd_render_movie info;
    struct sd_error err;
    size_t every = 1;
    int k, plotted = 0;
    sd_error_clear(&err);
    sd_render_defaults(&o);
    o.color = SD_RENDER_NONAFFINE;
    for (k = 1; k < argc; k++) {
        const char *a = argv[k];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            fputs(app_usage_animate, stdout);
            return EXIT_SUCCESS;
        }
        if (strcmp(a, "-o") == 0 || strcmp(a, "--out") == 0 ||
            strcmp(a, "--color") == 0 || strcmp(a, "--every") == 0) {
            const char *v = k + 1 < argc ? argv[++k] : NULL;
            char *end = NULL;
            if (v == NULL) {
                fprintf(stderr, "softdisk animate: %s needs a value\n", a);
                return EXIT_USAGE;
            }
            if (strcmp(a, "--color") == 0) {
                if (sd_render_color_parse(v, &o.color, &err) != SD_OK) {
                    fprintf(stderr, "softdisk animate: %s\n", err.msg);
                    return EXIT_USAGE;
                }
            } else if (strcmp(a, "--every") == 0) {
                unsigned long long u = strtoull(v, &end, 10);
                if (v[0] < '1' || v[0] > '9' || *end != '\0' || u > 1000000) {
                    fprintf(stderr,
                            "softdisk animate: --every %s: a whole number "
                            ">= 1\n",
                            v);
                    return EXIT_USAGE;
                }
                every = (size_t)u;
            } else {
                out = v;
            }
        } else if (a[0] == '-') {
            fprintf(stderr,
                    "softdisk animate: unknown option '%s' (see softdisk "
                    "animate --help)\n",
                    a);
            return EXIT_USAGE;
        } else if (dir == NULL) {
            dir = a;
        } else {
            fprintf(stderr,
                    "softdisk animate: one RUNDIR only ('%s' and '%s' "
                    "given)\n",
                    dir, a);
            return EXIT_USAGE;
        }
    }
    if (dir == NULL) {
        fprintf(stderr, "softdisk animate: missing RUNDIR (see softdisk "
                        "animate --help)\n");
        return EXIT_USAGE;
    }
    if (out == NULL) {
        if (strlen(dir) + 16 > sizeof gif) {
            fprintf(stderr, "softdisk animate: %s: too long a name\n", dir);
            return EXIT_USAGE;
        }
        snprintf(gif, sizeof gif, "%s/animation.gif", dir);
        out = gif;
    }
    if (sd_render_animate(dir, &o, every, out, &plot, &info, &err) != SD_OK) {
        fprintf(stderr, "softdisk animate: %s\n", err.msg);
        return err.code == SD_EINVAL ? EXIT_USAGE : EXIT_FAILURE;
    }
    if (app_gnuplot(&plot, stderr, &plotted, &err) != SD_OK) {
        fprintf(stderr, "softdisk animate: %s\n", err.msg);
        return EXIT_FAILURE;
    }
    printf("frames %zu (every %zu-th of %zu snapshots, steps %llu to %llu)\n",
           info.frames, every, info.snapshots, (unsigned long long)info.first,
           (unsigned long long)info.last);
    printf("min %.6g %s\n", info.vmin, info.label);
    printf("max %.6g %s\n", info.vmax, info.label);
    if (plotted)
        printf("animate %s\n", out);
    return plotted ? EXIT_SUCCESS : EXIT_FAILURE;
}
