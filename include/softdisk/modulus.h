/**
 * @file modulus.h
 * The static shear modulus G0 of a packing (SPEC §5): affine strain steps
 * +-dgamma of a Lees–Edwards copy, each re-minimised with FIRE at fixed
 * strain, and the transverse sound speed V_s = sqrt(G0/rho).
 *
 * Conventions (SPEC §2, §4, §5): an affine step x += dgamma y with the
 * Lees–Edwards offset advanced by dgamma L (sd_box_shear); the contact
 * shear stress sigma = -P_xy, so that sigma = (1/L^2) dU/dgamma and the
 * affine modulus is (1/L^2) d^2U/dgamma^2. A periodic packing is treated as
 * a Lees–Edwards box at offset 0.
 */
#ifndef SOFTDISK_MODULUS_H
#define SOFTDISK_MODULUS_H

#include "softdisk/error.h"
#include "softdisk/fire.h"
#include "softdisk/state.h"

#include <stdint.h>

/** What to measure with; sd_modulus_defaults fills it. */
struct sd_modulus_params {
    double dgamma;     /**< strain step, dimensionless, in (0, 0.1] (1e-5) */
    double ftol;       /**< FIRE tolerance on max |F_i|, eps/r0 (1e-13) */
    double linear_tol; /**< largest accepted relative difference of G0 from
                            +-dgamma and from +-dgamma/2 (0.02) */
    uint64_t max_iter; /**< FIRE iteration limit per minimisation (10^7) */
    struct sd_fire_params fire; /**< FIRE parameters (sd_fire_defaults) */
};

/** What came out; stresses and moduli in eps/r0^2. */
struct sd_modulus {
    double dgamma;        /**< the strain step used */
    double sigma0;        /**< sigma = -P_xy of the relaxed reference, the
                               residual stress of a finite packing */
    double p;             /**< contact pressure (P_xx + P_yy)/2 of it */
    double sigma_plus;    /**< relaxed sigma at strain +dgamma */
    double sigma_minus;   /**< relaxed sigma at strain -dgamma */
    double G0;            /**< (sigma_plus - sigma_minus)/(2 dgamma) */
    double G0_half;       /**< the same from the steps +-dgamma/2 */
    double G_affine;      /**< the same without re-minimisation, +-dgamma */
    double G_affine_half; /**< the affine modulus from +-dgamma/2 */
    double linearity;     /**< |G0 - G0_half| / max(|G0|, |G0_half|) */
    int nonlinear;        /**< 1 if linearity > linear_tol: a contact change
                               or plastic event within the step */
    double rho;           /**< number density N/L^2 (unit mass), r0^-2 */
    double V_s;           /**< sqrt(G0/rho), r0/t0; NaN if G0 <= 0 */
    uint64_t iterations;  /**< FIRE iterations, all five minimisations */
    uint64_t iterations_reference; /**< of them, relaxing the input */
};

/** Defaults: dgamma 1e-5, ftol 1e-13, linear_tol 0.02, max_iter 10^7,
 * sd_fire_defaults. */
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
 * Measure G0 (SPEC §5). A Lees–Edwards copy of @p s is first relaxed with
 * FIRE to max |F_i| < ftol at its own strain (no iterations if @p s is
 * already a packing at that tolerance): the reference, with sigma0 and p.
 * From it, for h = dgamma and h = dgamma/2, affine steps +-h each followed
 * by FIRE at fixed strain to ftol give G = (sigma(+h) - sigma(-h))/(2h);
 * the same steps unrelaxed give the affine modulus. V_s = sqrt(G0/rho),
 * rho = N/L^2. @p s is not changed.
 * @return SD_EINVAL naming the bad value (dgamma, ftol, linear_tol,
 *         max_iter); SD_EMAXITER naming the strain whose minimisation did
 *         not converge; errors of the pair search and forces
 */
enum sd_status sd_modulus_measure(const struct sd_state *s,
                                  const struct sd_modulus_params *par,
                                  struct sd_modulus *out, struct sd_error *err);

#endif
