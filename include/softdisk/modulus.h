/**
 * @file modulus.h
 * The static shear modulus G0 of a packing (physics.md §5): affine strain steps
 * +-dgamma of a Lees–Edwards copy, each re-minimised with FIRE at fixed
 * strain, and the transverse sound speed V_s = sqrt(G0/rho).
 *
 * Conventions (physics.md §2, §4, §5): an affine step x += dgamma y with the
 * Lees–Edwards offset advanced by dgamma L (sd_box_shear); the contact
 * shear stress sigma = -P_xy, so that sigma = (1/L^2) dU/dgamma and the
 * affine modulus is (1/L^2) d^2U/dgamma^2. A periodic packing is treated as
 * a Lees–Edwards box at offset 0.
 *
 * A step that is not linear (the +-dgamma and +-dgamma/2 moduli disagree:
 * a contact changed or a plastic event happened within the step) is
 * halved and measured again, down to dgamma_min; the result says which
 * step was used and what every tried step gave.
 */
#ifndef SOFTDISK_MODULUS_H
#define SOFTDISK_MODULUS_H

#include "softdisk/error.h"
#include "softdisk/fire.h"
#include "softdisk/state.h"

#include <stddef.h>
#include <stdint.h>

/** At most this many strain steps are tried, whatever dgamma_min: from
 * the largest allowed dgamma, 0.1, the default dgamma_min 1e-8 is reached
 * in 24. */
#define SD_MODULUS_TRIES_MAX 32

/** What to measure with; sd_modulus_defaults fills it. */
struct sd_modulus_params {
    double dgamma;     /**< strain step, dimensionless, in (0, 0.1] (1e-5) */
    double ftol;       /**< FIRE tolerance on max |F_i|, eps/r0 (1e-13) */
    double linear_tol; /**< largest accepted relative difference of G0 from
                            +-dgamma and from +-dgamma/2 (0.02) */
    double dgamma_min; /**< smallest strain step tried: a nonlinear step h
                            is retried as h/2 while h/2 >= dgamma_min
                            (1e-8; from the default dgamma 1e-5 that is
                            at most 9 halvings, down to 1.95e-8) */
    uint64_t max_iter; /**< FIRE iteration limit per minimisation (10^7) */
    struct sd_fire_params fire; /**< FIRE parameters (sd_fire_defaults) */
};

/** One strain step tried. */
struct sd_modulus_try {
    double dgamma;    /**< the step h, dimensionless */
    double G0;        /**< (sigma(+h) - sigma(-h))/(2h), relaxed, eps/r0^2 */
    double G0_half;   /**< the same from +-h/2, eps/r0^2 */
    double linearity; /**< |G0 - G0_half| / max(|G0|, |G0_half|) */
    double affine_linearity; /**< the same of G_affine and G_affine_half */
};

/** What came out; stresses and moduli in eps/r0^2. */
struct sd_modulus {
    double dgamma;           /**< the strain step used: the first linear one,
                                  else the smallest tried */
    double dgamma_requested; /**< the step asked for (params dgamma) */
    size_t retries;          /**< halvings after a nonlinear step (0: the
                                  requested step was used) */
    size_t tries;            /**< steps tried, retries + 1 */
    struct sd_modulus_try tried[SD_MODULUS_TRIES_MAX]; /**< each step tried,
                               largest first; the last is the one used */
    double sigma0;           /**< sigma = -P_xy of the relaxed reference, the
                                  residual stress of a finite packing */
    double p;                /**< contact pressure (P_xx + P_yy)/2 of it */
    double sigma_plus;       /**< relaxed sigma at strain +dgamma */
    double sigma_minus;      /**< relaxed sigma at strain -dgamma */
    double G0;               /**< (sigma_plus - sigma_minus)/(2 dgamma) */
    double G0_half;          /**< the same from the steps +-dgamma/2 */
    double G_affine;         /**< the same without re-minimisation, +-dgamma */
    double G_affine_half;    /**< the affine modulus from +-dgamma/2 */
    double linearity;        /**< |G0 - G0_half| / max(|G0|, |G0_half|) */
    double affine_linearity; /**< the same of G_affine and G_affine_half:
                                  contacts opening or closing under the
                                  affine step itself */
    int nonlinear;           /**< 1 if linearity or affine_linearity >
                                  linear_tol at every step tried: a contact
                                  change or plastic event within even the
                                  smallest step, so G0 (and V_s) is not the
                                  linear response */
    double rho;              /**< number density N/L^2 (unit mass), r0^-2 */
    double V_s;              /**< sqrt(G0/rho), r0/t0; NaN if G0 <= 0; from
                                  a nonlinear G0 if nonlinear */
    uint64_t iterations;     /**< FIRE iterations, all minimisations */
    uint64_t iterations_reference; /**< of them, relaxing the input */
};

/** Defaults: dgamma 1e-5, ftol 1e-13, linear_tol 0.02, dgamma_min 1e-8,
 * max_iter 10^7, sd_fire_defaults. */
void sd_modulus_defaults(struct sd_modulus_params *par);

/**
 * The affine (unrelaxed) shear modulus of @p s:
 * G_aff = (sigma(+dgamma) - sigma(-dgamma)) / (2 dgamma), sigma = -P_xy of
 * affinely strained copies (x += dgamma y, offset += dgamma L), without
 * any relaxation. Equals (1/L^2) d^2U/dgamma^2 to O(dgamma^2) while no
 * contact opens or closes within the step. Pairs by a fresh cell search.
 * @param[out] G_aff eps/r0^2
 * @param[out] sigma0 optional (NULL allowed): sigma of @p s itself
 * @return SD_EINVAL naming dgamma (not finite, <= 0 or > 0.1); errors of the
 *         pair search and forces
 */
enum sd_status sd_modulus_affine(const struct sd_state *s, double dgamma,
                                 double *G_aff, double *sigma0,
                                 struct sd_error *err);

/**
 * Measure G0 (physics.md §5). A Lees–Edwards copy of @p s is first relaxed with
 * FIRE to max |F_i| < ftol at its own strain (no iterations if @p s is
 * already a packing at that tolerance): the reference, with sigma0 and p.
 * From it, for a step h and h/2, affine steps +-h each followed by FIRE at
 * fixed strain to ftol give G = (sigma(+h) - sigma(-h))/(2h), and the same
 * steps unrelaxed the affine modulus. The first h is dgamma; while the
 * relaxed or the affine moduli from h and h/2 differ by more than
 * linear_tol (relative) and h/2 >= dgamma_min, h is halved (the +-h/2
 * relaxations become the new +-h ones, so each retry costs two new
 * minimisations). G0, G0_half and the affine moduli are those of the step
 * used; nonlinear says that no step was linear. (Both checks are needed:
 * deep in the plastic range the relaxed moduli of h and h/2 can agree by
 * chance, e.g. to 2.0% at h = 0.05 in an N = 128 Hertzian packing whose
 * linear G0 is 4.4 times larger, while the affine ones differ by 3.6%.)
 * V_s = sqrt(G0/rho), rho = N/L^2. @p s is not changed.
 * @return SD_EINVAL naming the bad value (dgamma, ftol, linear_tol,
 *         dgamma_min, max_iter); SD_EMAXITER naming the strain whose
 *         minimisation did not converge; errors of the pair search and
 *         forces
 */
enum sd_status sd_modulus_measure(const struct sd_state *s,
                                  const struct sd_modulus_params *par,
                                  struct sd_modulus *out, struct sd_error *err);

#endif
