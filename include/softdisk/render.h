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

/** What colours each disk. */
enum sd_render_color {
    SD_RENDER_SPECIES,  /**< its radius, r0 (two species) */
    SD_RENDER_CONTACTS, /**< its number of overlapping neighbours */
    SD_RENDER_FORCE,    /**< |F_i|, the contact force on it, eps/r0 (with
                             mobility 1 its velocity relative to the
                             driving: the non-affine velocity under SS) */
    SD_RENDER_NONAFFINE /**< |dv_i| of a run's velocity snapshot, r0/t0 */
};

/** The name of a colour ("species", "contacts", "force", "nonaffine"). */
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
 * For SD_RENDER_NONAFFINE the snapshot file @p snapshot (of the same N)
 * gives |dv_i| and its positions replace those of @p s (the state file
 * gives the radii); for the others @p snapshot must be NULL.
 * @param[out] label the quantity with its unit, for the colour bar
 * @return SD_EINVAL (a snapshot missing or not wanted, another N);
 *         the errors of reading the snapshot or of the forces
 */
enum sd_status sd_render_values(struct sd_state *s, enum sd_render_color c,
                                const char *snapshot, double *v, char *label,
                                size_t len, struct sd_error *err);

/** What was drawn. */
struct sd_render_info {
    size_t N;          /**< disks */
    size_t circles;    /**< circles drawn, images included */
    double L;          /**< box side, r0 */
    int lees_edwards;  /**< 1: a sheared (Lees-Edwards) box */
    double offset;     /**< Lees-Edwards offset, r0 (0 if periodic) */
    double vmin, vmax; /**< range of the colour quantity */
    char label[64];    /**< the quantity with its unit */
};

/**
 * Draw state file @p state coloured by @p c into @p png: the circles in
 * PNG with ".png" replaced by ".dat" (x, y, radius, value, label), a
 * script with ".gp", both written atomically, and @p plot set up for the
 * caller's gnuplot (the PNG is written under a temporary name and
 * renamed). @p png must end in ".png".
 * @return SD_EINVAL (a bad name, a snapshot mismatch), SD_EIO, the
 *         errors of reading the state
 */
enum sd_status sd_render_prepare(const char *state, enum sd_render_color c,
                                 const char *snapshot, const char *png,
                                 struct sd_io_plot *plot,
                                 struct sd_render_info *info,
                                 struct sd_error *err);

#endif
