/**
 * @file integrate.h
 * Overdamped integrators (physics.md §3): explicit Euler and Heun (RK2).
 *
 *   Euler: r^{n+1} = r^n + dt v(r^n, t^n)
 *   Heun:  k1 = v(r^n, t^n); r* = r^n + dt k1; k2 = v(r*, t^{n+1});
 *          r^{n+1} = r^n + dt (k1 + k2)/2
 * with v_i = D F_i + c_i and c_i the driving of the scene. The
 * Lees–Edwards offset used by stage 2 is the one at t^{n+1}. Positions are
 * wrapped into the box only at the end of a step, never between stages.
 *
 * A step is two calls, so the caller can sample the configuration r^n with
 * its own forces and velocities in between:
 *   sd_integrate_forces  - F(r^n) and k1 (optionally energy, virial, contacts)
 *   sd_integrate_advance - stage 2 if Heun, then r^{n+1}, strain, wrap, step++
 */
#ifndef SOFTDISK_INTEGRATE_H
#define SOFTDISK_INTEGRATE_H

#include "softdisk/cells.h"
#include "softdisk/error.h"
#include "softdisk/force.h"
#include "softdisk/scene.h"
#include "softdisk/state.h"

#include <stdint.h>

/** Which integrator. */
enum sd_integrator {
    SD_INTEGRATOR_EULER = 0, /**< first order */
    SD_INTEGRATOR_HEUN = 1   /**< second order, the paper's */
};

/** Integrator workspace. */
struct sd_integrate {
    enum sd_integrator method; /**< Euler or Heun */
    double dt;                 /**< step, t0 */
    double max_overlap;        /**< blow-up bound on x = 1 - r/d (0.5) */
    size_t N;                  /**< number of disks */
    struct sd_cells *cells;    /**< Verlet list, owned */
    struct sd_forces *f1;      /**< forces at r^n (stage 1), owned */
    struct sd_forces *f2;      /**< forces at r* (stage 2), owned */
    double *k1x, *k1y;         /**< v(r^n, t^n), r0/t0 */
    double *x0, *y0;           /**< r^n kept during a Heun step */
    double fself1;             /**< self-force of stage 1 (SRF), eps/r0 */
    double fself2;             /**< self-force of stage 2 (Heun, SRF) */
    double *k2x, *k2y;         /**< v(r*, t^{n+1}) (Heun), r0/t0 */
    int have_k1;               /**< 1 after sd_integrate_forces */
    uint64_t evaluations;      /**< force evaluations so far */
    unsigned reorder_every;    /**< sort the disks in memory along the cells
                                    at the first step and then once this
                                    many list rebuilds happened since the
                                    last sort (at stage 1, with one more
                                    rebuild); 0 (default): never */
    uint64_t reorders;         /**< reorderings so far */
    uint64_t rebuilds_sorted;  /**< list rebuilds at the last reordering */
};

/** The name used in parameter files: "euler" or "heun". */
const char *sd_integrate_name(enum sd_integrator m);

/** Parse an integrator name; SD_EINVAL names the bad string. */
enum sd_status sd_integrate_parse(const char *s, enum sd_integrator *m,
                                  struct sd_error *err);

/**
 * Allocate an integrator for the disks of @p s.
 * @return NULL with err set (box too small for the skin, bad dt, memory)
 */
struct sd_integrate *sd_integrate_alloc(const struct sd_state *s,
                                        enum sd_integrator method, double dt,
                                        double skin, struct sd_error *err);

/** Free an integrator; NULL is allowed. */
void sd_integrate_free(struct sd_integrate *in);

/**
 * Stage 1 of step n: F(r^n) with the extra quantities of @p flags
 * (SD_FORCE_*), and k1 = v(r^n, t^n). Blow-up checks: every position
 * finite, no pair overlap x beyond max_overlap. When the Verlet list is
 * rebuilt and reorder_every says so, the disks of @p s are first sorted in
 * memory along the cells (sd_state_permute; the drive's directions must
 * then be the state's): the results are the same bits either way.
 * @return SD_ENONFINITE naming step and disk; SD_EBOUND for the overlap
 *         naming step, disks and a smaller dt; force errors
 */
enum sd_status sd_integrate_forces(struct sd_integrate *in, struct sd_state *s,
                                   const struct sd_drive *drive, unsigned flags,
                                   struct sd_error *err);

/**
 * Finish step n: advance the strain by gdot dt (Lees–Edwards), stage 2 for
 * Heun, r^{n+1}, wrap, step + 1. Needs sd_integrate_forces first.
 */
enum sd_status sd_integrate_advance(struct sd_integrate *in, struct sd_state *s,
                                    const struct sd_drive *drive,
                                    struct sd_error *err);

/**
 * Velocities k_i = D F_i + c_i of one force evaluation (physics.md §3), D = 1,
 * from the drive's scene (scene.h). In CPV the self-force is solved first:
 *   f = (vpar - (1/N) sum F_i.n_i) / ((1/N) sum |n_i|^2),
 * so that (1/N) sum k_i.n_i = vpar to rounding.
 * @param[out] f_used the self-force applied (SRF), else 0
 */
void sd_integrate_velocities(const struct sd_drive *drive,
                             const struct sd_state *s,
                             const struct sd_forces *f, double *kx, double *ky,
                             double *f_used);

#endif
