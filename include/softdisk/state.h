/**
 * @file state.h
 * The system and its state: disks, radii, box, potential (physics.md §1).
 *
 * Everything a bit-exact continuation needs lives here; workspaces (cells,
 * forces, FIRE) are derived and can be rebuilt from it without changing a
 * bit.
 */
#ifndef SOFTDISK_STATE_H
#define SOFTDISK_STATE_H

#include "softdisk/box.h"
#include "softdisk/error.h"
#include "softdisk/potential.h"

#include <stddef.h>
#include <stdint.h>

/** Radius of a small disk of the standard mixture, r0 units. */
#define SD_RADIUS_SMALL 1.0
/** Radius of a large disk of the standard mixture, r0 units. */
#define SD_RADIUS_LARGE 1.4

/** State format version, written to state files and checkpoints. */
#define SD_STATE_VERSION 1

/** N disks in a square box. */
struct sd_state {
    size_t N;                    /**< number of disks */
    double *a;                   /**< radius of each disk, r0 units, > 0 */
    double *x;                   /**< x positions in [0, L), r0 */
    double *y;                   /**< y positions in [0, L), r0 */
    double *nx;                  /**< direction x components (SRF) or NULL */
    double *ny;                  /**< direction y components (SRF) or NULL */
    struct sd_box box;           /**< side, boundaries, strain, offset */
    enum sd_potential potential; /**< pair potential */
    uint64_t step;               /**< step index; time = step * dt */
    double dt;                   /**< step size used for time, t0; 0 if none */
    double p0;                   /**< pressure of the jammed packing, or NaN */
    uint32_t *id;                /**< label of the disk in each memory slot,
                                      or NULL: slot i holds disk i */
};

/*
 * Memory order. For locality the disks may be stored in an order other than
 * their labels (sd_state_permute, e.g. along the cell order); every output
 * (state files, checkpoints, messages naming a disk) uses the labels, and
 * every computation is independent of the memory order (integer sums), so
 * results do not change by a bit.
 */

/** The label of the disk in memory slot @p p. */
static inline size_t sd_state_label(const struct sd_state *s, size_t p)
{
    return s->id != NULL ? (size_t)s->id[p] : p;
}

/**
 * Store the disks in a new memory order: new slot q gets the disk of old
 * slot order[q] (radius, position, direction, label). @p order must be a
 * permutation of 0..N-1.
 * @return SD_ENOMEM
 */
enum sd_status sd_state_permute(struct sd_state *s, const uint32_t *order,
                                struct sd_error *err);

/**
 * A state in label order: @p s itself if it is stored so (then *copy is
 * NULL), else a new copy in label order, returned in *copy for the caller
 * to free. For writers and order-sensitive diagnostics.
 * @return NULL with err set (SD_ENOMEM)
 */
const struct sd_state *sd_state_in_label_order(const struct sd_state *s,
                                               struct sd_state **copy,
                                               struct sd_error *err);

/**
 * Allocate a state for N disks, radii, positions zero, no directions.
 * @return NULL on allocation failure
 */
struct sd_state *sd_state_alloc(size_t N);

/** Free a state; NULL is allowed. */
void sd_state_free(struct sd_state *s);

/**
 * Make the standard 50:50 mixture at packing fraction phi: disks 0..N/2-1
 * have radius 1, N/2..N-1 radius 1.4, and L follows from phi (physics.md §1).
 * Positions are set to zero.
 * @return SD_EINVAL for N odd or zero, or phi outside (0, 1)
 */
enum sd_status sd_state_init_mixture(struct sd_state *s, double phi,
                                     enum sd_potential potential,
                                     int lees_edwards, struct sd_error *err);

/** Largest and smallest radius. */
void sd_state_radius_range(const struct sd_state *s, double *amin,
                           double *amax);

/** Packing fraction sum_i pi a_i^2 / L^2. */
double sd_state_phi(const struct sd_state *s);

/**
 * Check every radius and position: finite, radius > 0, position in [0, L).
 * @return SD_EINVAL naming the first bad disk and value
 */
enum sd_status sd_state_validate(const struct sd_state *s,
                                 struct sd_error *err);

/** Copy @p src into @p dst (same N), including directions when present. */
enum sd_status sd_state_copy(struct sd_state *dst, const struct sd_state *src,
                             struct sd_error *err);

#endif
