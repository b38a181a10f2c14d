/**
 * @file box.h
 * The square box: periodic or Lees–Edwards (physics.md §4).
 *
 * Lees–Edwards: the image of the box above is shifted by the offset Delta in
 * x. The accumulated strain gamma is kept for output; the offset is advanced
 * incrementally and kept reduced in [0, L) so its precision does not decay
 * with total strain.
 */
#ifndef SOFTDISK_BOX_H
#define SOFTDISK_BOX_H

#include "softdisk/error.h"

/** A square L x L box. */
struct sd_box {
    double L;         /**< side length, r0 units, > 0 */
    int lees_edwards; /**< 1: Lees–Edwards shear boundaries; 0: periodic */
    double gamma;     /**< accumulated strain, dimensionless, default 0 */
    double offset;    /**< reduced Lees–Edwards offset Delta in [0, L), r0 */
};

/**
 * Initialise a box of side @p L with zero strain and offset.
 * @return SD_EINVAL if L is not finite and positive
 */
enum sd_status sd_box_init(struct sd_box *box, double L, int lees_edwards,
                           struct sd_error *err);

/**
 * Set the strain and reduced offset of a Lees–Edwards box, e.g. from a file.
 * @return SD_EINVAL for a periodic box with offset != 0, an offset outside
 *         [0, L), or non-finite values
 */
enum sd_status sd_box_set_shear(struct sd_box *box, double gamma, double offset,
                                struct sd_error *err);

/**
 * Advance the strain by @p dgamma: gamma += dgamma, Delta += dgamma L,
 * reduced into [0, L) incrementally (never from gamma L with fmod).
 */
void sd_box_shear(struct sd_box *box, double dgamma);

/**
 * sd_box_wrap for a position outside [0, L)^2 (or not finite): the
 * out-of-line part, with the arithmetic.
 */
void sd_box_wrap_outside(const struct sd_box *box, double *x, double *y);

/**
 * Bring a position into the box: y into [0, L), and for every box height
 * crossed x is shifted by -Delta (up) or +Delta (down); then x into [0, L).
 * A position already inside is left as it is (the test inline, so the
 * integrator's loops call nothing for the disks that stay in the box).
 */
static inline void sd_box_wrap(const struct sd_box *box, double *x, double *y)
{
    const double L = box->L;
    if (*x >= 0.0 && *x < L && *y >= 0.0 && *y < L)
        return;
    sd_box_wrap_outside(box, x, y);
}

/**
 * Minimum image of a separation (physics.md §4), in place:
 * dy > L/2: dy -= L, dx -= Delta; dy < -L/2: dy += L, dx += Delta;
 * then dx into [-L/2, L/2]. Exactly antisymmetric: the image of (-dx, -dy)
 * is minus the image of (dx, dy), bit for bit.
 * Requires |dx|, |dy| < L on entry (true for two wrapped positions).
 */
static inline void sd_box_min_image(const struct sd_box *box, double *dx,
                                    double *dy)
{
    const double L = box->L;
    const double half = 0.5 * L;
    double ddx = *dx;
    double ddy = *dy;
    if (ddy > half) {
        ddy -= L;
        ddx -= box->offset;
    } else if (ddy < -half) {
        ddy += L;
        ddx += box->offset;
    }
    /* |ddx| < 2L here: at most two corrections, each exact-antisymmetric. */
    while (ddx > half)
        ddx -= L;
    while (ddx < -half)
        ddx += L;
    *dx = ddx;
    *dy = ddy;
}

/**
 * Side of the square box holding N disks of the standard mixture at packing
 * fraction phi (physics.md §1): L = sqrt(N pi (1 + 1.4^2) / (2 phi)).
 */
double sd_box_side_mixture(size_t N, double phi);

#endif
