/**
 * @file observe.h
 * Measured quantities (physics.md §5): pressure, shear stress, contact numbers
 * and rattlers, and every column of series.csv and every velocity of a
 * snapshot, from the state, its forces, the velocities and the scene.
 */
#ifndef SOFTDISK_OBSERVE_H
#define SOFTDISK_OBSERVE_H

#include "softdisk/cells.h"
#include "softdisk/error.h"
#include "softdisk/force.h"
#include "softdisk/scene.h"
#include "softdisk/state.h"

#include <stdint.h>

/** Contact statistics of a configuration. */
struct sd_contacts {
    size_t contacts;      /**< pairs with x > 0 */
    double z;             /**< mean contact number 2 contacts / N */
    size_t rattlers;      /**< disks removed as rattlers */
    double z_no_rattlers; /**< 2 contacts among the rest / (N - rattlers);
                               0 if every disk is a rattler */
};

/** Pressure p = (P_xx + P_yy)/2 of the contact part, eps/r0^2. */
double sd_observe_pressure(const struct sd_forces *f);

/** Shear stress sigma = -P_xy of the contact part, eps/r0^2. */
double sd_observe_shear_stress(const struct sd_forces *f);

/**
 * Contacts (pairs with r < d_ij) and rattlers: disks with fewer than 3
 * contacts are removed, their contacts taken from their neighbours, until
 * none is left with fewer than 3 (physics.md §5).
 * @param[in] pairs any list containing every overlapping pair
 * @param[out] rattler optional (may be NULL): 1 for a rattler, else 0
 * @return SD_ENOMEM
 */
enum sd_status sd_observe_contacts(const struct sd_state *s,
                                   const struct sd_pairs *pairs,
                                   unsigned char *rattler,
                                   struct sd_contacts *out,
                                   struct sd_error *err);

/**
 * The quantities of step n measured from F(r^n) and k1 = v(r^n) (physics.md
 * §5). Sums run in label order (disk k sits in slot[k]), so they do not
 * depend on where the disks sit in memory; each is a plain double sum.
 */
struct sd_observed {
    const struct sd_state *s;   /**< the configuration r^n */
    const struct sd_forces *f;  /**< its forces, energy, virial, contacts */
    const struct sd_drive *d;   /**< the driving */
    double fself;               /**< the self-force applied (SRF), eps/r0 */
    int show_rate;              /**< 1: the row shows the rate of step n
                                     (ss with reversals) */
    double vpar;                /**< (1/N) sum v_i.n_i, r0/t0 (0 without n_i) */
    double fn;                  /**< sum F_i.n_i, eps/r0 (0 without n_i) */
    double pxx_v, pyy_v, pxy_v; /**< the velocity part of the pressure
                                     tensor, (1/L^2) sum dv_a dv_b */
    double mean_speed;          /**< (1/N) sum |v_i|, r0/t0 */
    double rms_dv;              /**< sqrt((1/N) sum |dv_i|^2), r0/t0 */
    double mean_vx;             /**< (1/N) sum v_x,i, r0/t0 */
    double mean_y;              /**< (1/N) sum y_i, r0 */
};

/** The most columns a series row has. */
#define SD_OBSERVE_MAX_COLUMNS 24

/** One row of series.csv: names with units, and values. */
struct sd_observe_row {
    int n;                                    /**< columns used */
    const char *name[SD_OBSERVE_MAX_COLUMNS]; /**< "name[unit]" */
    double v[SD_OBSERVE_MAX_COLUMNS];         /**< values */
    double mean_speed;                        /**< (1/N) sum |v_i|, r0/t0 */
};

/** Append a column to @p r (an assert beyond SD_OBSERVE_MAX_COLUMNS). */
void sd_observe_row_add(struct sd_observe_row *r, const char *name, double v);

/**
 * (1/N) sum_k v_k.n_k over labels k (slot[k] holds disk k; NULL: the
 * identity), r0/t0. The v_par of physics.md §5 for a scene with
 * directions.
 */
double sd_observe_vpar(const struct sd_state *s, const struct sd_drive *d,
                       const double *kx, const double *ky,
                       const uint32_t *slot);

/**
 * The non-affine velocity dv of the disk in slot i: without directions
 * dv_i = v_i - gdot y_i x = D F_i exactly (ss); with directions
 * dv_i = v_i - vpar n_i.
 */
void sd_observe_nonaffine(const struct sd_drive *d, const struct sd_forces *f,
                          const double *kx, const double *ky, double vpar,
                          size_t i, double *dvx, double *dvy);

/**
 * Measure step n: every member of @p o from the configuration @p s, its
 * forces @p f, the velocities (kx, ky) and the self-force @p fself.
 */
void sd_observe_step(const struct sd_state *s, const struct sd_forces *f,
                     const struct sd_drive *d, const double *kx,
                     const double *ky, double fself, const uint32_t *slot,
                     int show_rate, struct sd_observed *o);

/**
 * The series row of a measured step (docs/run.md): step, t, the scene's
 * head columns, the stress, pressure and pressure tensor, energy, z, the
 * speeds, then the scene's tail columns.
 */
void sd_observe_series(const struct sd_observed *o, struct sd_observe_row *r);

/** The head columns of the scenes with directions: f, vpar, gdot_R =
 * 2 sqrt(N) vpar / L and sigma_R = -(1/(2 L sqrt(N))) sum F_i.n_i. */
void sd_observe_srf_head(const struct sd_observed *o, struct sd_observe_row *r);

/** Their tail columns: p/p0 and f/p0 when p0 is known. */
void sd_observe_srf_tail(const struct sd_observed *o, struct sd_observe_row *r);

/** The total pressure (P_xx + P_yy)/2, contact and velocity parts. */
double sd_observe_total_pressure(const struct sd_observed *o);

#endif
