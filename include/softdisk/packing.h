/**
 * @file packing.h
 * Jammed packings (physics.md §7): random positions from the seed, then FIRE to
 * max_i |F_i| < ftol, and the report of the result.
 */
#ifndef SOFTDISK_PACKING_H
#define SOFTDISK_PACKING_H

#include "softdisk/error.h"
#include "softdisk/fire.h"
#include "softdisk/state.h"

#include <stdint.h>
#include <stdio.h>

/** What to make. */
struct sd_packing_params {
    size_t N;                    /**< number of disks, even */
    double phi;                  /**< packing fraction in (0, 1) */
    enum sd_potential potential; /**< pair potential */
    uint64_t seed;               /**< run seed (stream SD_RNG_POSITIONS) */
    double ftol;                 /**< FIRE tolerance on max |F_i|, eps/r0 */
    uint64_t max_iter;           /**< FIRE iteration limit */
    struct sd_fire_params fire;  /**< FIRE parameters */
};

/** What came out. */
struct sd_packing_report {
    uint64_t iterations;    /**< FIRE iterations */
    double max_force;       /**< max_i |F_i| reached, eps/r0 */
    double energy_per_disk; /**< U / N, eps */
    double p0;              /**< contact pressure, eps/r0^2 */
    double sigma;           /**< contact shear stress -P_xy, eps/r0^2 */
    double z;               /**< mean contact number */
    double z_no_rattlers;   /**< mean contact number without rattlers */
    size_t rattlers;        /**< number of rattlers */
    size_t contacts;        /**< number of contacts */
};

/** Defaults: ftol 1e-13, max_iter 10^7, FIRE defaults. */
void sd_packing_defaults(struct sd_packing_params *par);

/**
 * Make a packing of the standard mixture.
 * @param[out] out newly allocated state (owned by the caller), with p0 set
 * @param[in] log progress lines every 10^4 iterations, or NULL
 */
enum sd_status sd_packing_make(const struct sd_packing_params *par,
                               struct sd_state **out,
                               struct sd_packing_report *rep, FILE *log,
                               struct sd_error *err);

/**
 * Measure a state: max force, energy, pressure tensor, contacts, rattlers,
 * using a fresh cell-list search of the contacts.
 */
enum sd_status sd_packing_measure(const struct sd_state *s,
                                  struct sd_packing_report *rep,
                                  struct sd_error *err);

#endif
