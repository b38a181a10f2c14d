/**
 * @file render.h
 * `softdisk render` (docs/render.md): the disks of a state file drawn to
 * scale in their box, with the periodic (and Lees-Edwards) images that
 * cross its sides, coloured by one per-disk quantity with a colour bar —
 * the pictures of the paper's Fig. 1b-d. This module computes the
 * quantity and writes the drawing as data and a gnuplot script (the
 * application runs gnuplot, as for every plot).
 */
#ifndef SOFTDISK_RENDER_H
#define SOFTDISK_RENDER_H

#include "softdisk/error.h"
#include "softdisk/io.h"
#include "softdisk/state.h"

#include <stddef.h>
#include <stdint.h>

/** What colours each disk. */
enum sd_render_color {
    SD_RENDER_SPECIES,   /**< its radius, r0 (two species) */
    SD_RENDER_CONTACTS,  /**< its number of overlapping neighbours */
    SD_RENDER_FORCE,     /**< |F_i|, the contact force on it, eps/r0 (with
                              mobility 1 its velocity relative to the
                              driving: the non-affine velocity under SS) */
    SD_RENDER_NONAFFINE, /**< |dv_i| of a run's velocity snapshot, r0/t0 */
    SD_RENDER_SPEED      /**< |v_i| = |F_i + f n_i| of an SRF state (its
                              directions) at self-force f, r0/t0 */
};

/** How to draw. */
struct sd_render_options {
    enum sd_render_color color; /**< what colours the disks */
    const char *snapshot;       /**< SD_RENDER_NONAFFINE: the snapshot file
                                     (else NULL) */
    double f;                   /**< SD_RENDER_SPEED: the self-force,
                                     eps/r0 (NaN: not given) */
    int network;                /**< 1: the contact-force network too */
};

/** Options with color species, no snapshot, f NaN, no network. */
void sd_render_defaults(struct sd_render_options *o);

/** The name of a colour ("species", "contacts", "force", "nonaffine",
 * "speed"). */
const char *sd_render_color_name(enum sd_render_color c);

/**
 * Parse a colour name.
 * @return SD_EINVAL listing the names
 */
enum sd_status sd_render_color_parse(const char *name, enum sd_render_color *c,
                                     struct sd_error *err);

/** One drawn circle: a disk or one of its images. */
struct sd_render_disk {
    double x, y; /**< centre, r0 (may lie outside [0, L) for an image) */
    double a;    /**< radius, r0 */
    double v;    /**< the colour quantity of the disk */
    size_t id;   /**< the disk's label */
};

/**
 * The circles that meet the box [0, L)^2: every disk of @p s and each of
 * its images x + i L + j Delta, y + j L (Delta the Lees-Edwards offset,
 * 0 in a periodic box; i in -2..2, j in -1..1) whose disk crosses into
 * the box, into @p out (room for 9 s->N; the count returned). v is 0.
 */
size_t sd_render_images(const struct sd_state *s, struct sd_render_disk *out);

/**
 * The colour quantity of every disk of @p s, in label order, into @p v.
 * For SD_RENDER_NONAFFINE the snapshot file o->snapshot (of the same N)
 * gives |dv_i| and its positions replace those of @p s (the state file
 * gives the radii); for the others o->snapshot must be NULL. For
 * SD_RENDER_SPEED @p s must have directions and o->f be given.
 * @param[out] label the quantity with its unit, for the colour bar
 * @return SD_EINVAL (a snapshot or f missing or not wanted, another N,
 *         no directions); the errors of reading the snapshot or of the
 *         forces
 */
enum sd_status sd_render_values(struct sd_state *s,
                                const struct sd_render_options *o, double *v,
                                char *label, size_t len, struct sd_error *err);

/** One segment of the contact-force network: centre to centre. */
struct sd_render_bond {
    double x, y;   /**< the centre of disk i, r0 */
    double dx, dy; /**< to the nearest image of disk j, r0 */
    double force;  /**< |f_ij|, eps/r0 */
};

/**
 * The contact-force network of @p s: each overlapping pair i < j twice,
 * from each centre towards the nearest image of the other (so a bond
 * across a side shows at both), into @p out (room for 2 pairs), the
 * count returned through @p n.
 * @return the errors of the pair list; SD_ENOMEM
 */
enum sd_status sd_render_bonds(const struct sd_state *s,
                               struct sd_render_bond **out, size_t *n,
                               struct sd_error *err);

/** What was drawn. */
struct sd_render_info {
    size_t N;          /**< disks */
    size_t circles;    /**< circles drawn, images included */
    double L;          /**< box side, r0 */
    int lees_edwards;  /**< 1: a sheared (Lees-Edwards) box */
    double amax;       /**< the largest radius, r0 */
    double offset;     /**< Lees-Edwards offset, r0 (0 if periodic) */
    double vmin, vmax; /**< range of the colour quantity */
    char label[64];    /**< the quantity with its unit */
    size_t bonds;      /**< network segments drawn (2 per contact) */
    double fmax;       /**< largest |f_ij| of the network, eps/r0 */
};

/**
 * Draw state file @p state as @p o says into @p png: the circles in PNG
 * with ".png" replaced by ".dat" (x, y, radius, value, label), with
 * o->network the bonds in ".net" (x, y, dx, dy, |f_ij|, width class 1-4
 * by |f_ij| / max |f_ij|), a script with ".gp", all written atomically,
 * and @p plot set up for the caller's gnuplot (the PNG is written under
 * a temporary name and renamed). @p png must end in ".png".
 * @return SD_EINVAL (a bad name, a snapshot mismatch), SD_EIO, the
 *         errors of reading the state
 */
enum sd_status sd_render_prepare(const char *state,
                                 const struct sd_render_options *o,
                                 const char *png, struct sd_io_plot *plot,
                                 struct sd_render_info *info,
                                 struct sd_error *err);

/** Most frames of an animation. */
#define SD_RENDER_MAX_FRAMES 2000

/** What an animation drew. */
struct sd_render_movie {
    size_t snapshots;  /**< snapshot files in the run folder */
    size_t frames;     /**< frames drawn (every k-th snapshot) */
    uint64_t first;    /**< step of the first frame */
    uint64_t last;     /**< step of the last frame */
    double vmin, vmax; /**< range of the colour over all frames (one
                            colour bar for the whole film) */
    char label[64];    /**< the quantity with its unit */
};

/**
 * Draw the velocity snapshots of run folder @p rundir
 * (RUNDIR/snapshots/step-S.txt, in step order, every @p every-th) as the
 * frames of an animated GIF @p gif (must end in ".gif"): each frame the
 * disks at the snapshot's positions (radii from RUNDIR/initial.xyz) with
 * their images in the box of that moment (its Lees-Edwards offset),
 * coloured by o->color (nonaffine: the snapshot's |dv|; species,
 * contacts, force from the positions; speed is refused: f changes in
 * time), one colour range for all frames, and the time and strain in
 * each frame's title. Writes GIF's .dat (one block per frame) and .gp
 * atomically and sets up @p plot for the caller's gnuplot.
 * @return SD_EIO (no snapshots folder, sd_corr_snapshot_list), SD_EINVAL
 *         (no snapshot in it, too many frames, a bad name or colour); the
 *         errors of reading the files
 */
enum sd_status
sd_render_animate(const char *rundir, const struct sd_render_options *o,
                  size_t every, const char *gif, struct sd_io_plot *plot,
                  struct sd_render_movie *info, struct sd_error *err);

#endif
