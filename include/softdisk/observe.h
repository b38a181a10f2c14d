/**
 * @file observe.h
 * Measured quantities (physics.md §5): pressure, shear stress, contact numbers
 * and rattlers.
 */
#ifndef SOFTDISK_OBSERVE_H
#define SOFTDISK_OBSERVE_H

#include "softdisk/cells.h"
#include "softdisk/error.h"
#include "softdisk/force.h"
#include "softdisk/state.h"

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

#endif
