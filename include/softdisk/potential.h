/**
 * @file potential.h
 * The two pair potentials (physics.md §2), one specialised kernel each.
 *
 * U_ij = (eps/alpha) x^alpha with x = 1 - r/d_ij > 0, alpha = 2 (harmonic)
 * or 5/2 (Hertzian); the force on i from j has magnitude
 * (eps/d_ij) x^(alpha-1) along r_ij = r_i - r_j. Code units: eps = 1.
 * Only + - * / and sqrt are used (no pow), so results are bitwise portable.
 */
#ifndef SOFTDISK_POTENTIAL_H
#define SOFTDISK_POTENTIAL_H

#include "softdisk/error.h"

#include <math.h>

/** Which pair potential. */
enum sd_potential {
    SD_POTENTIAL_HARMONIC = 0, /**< alpha = 2 */
    SD_POTENTIAL_HERTZIAN = 1  /**< alpha = 5/2 */
};

/**
 * Harmonic kernel for an overlapping pair (0 < x <= 1).
 * @param[in] x overlap 1 - r/d
 * @param[in] inv_d 1/d_ij
 * @param[out] u pair energy x^2 / 2
 * @return force magnitude x / d
 */
static inline double sd_potential_harmonic(double x, double inv_d, double *u)
{
    *u = 0.5 * x * x;
    return x * inv_d;
}

/**
 * Hertzian kernel for an overlapping pair (0 < x <= 1).
 * @param[out] u pair energy (2/5) x^2 sqrt(x)
 * @return force magnitude x sqrt(x) / d
 */
static inline double sd_potential_hertzian(double x, double inv_d, double *u)
{
    const double xs = x * sqrt(x);
    *u = 0.4 * x * xs;
    return xs * inv_d;
}

/** The name used in files and on the command line: "harmonic", "hertzian". */
const char *sd_potential_name(enum sd_potential p);

/**
 * Parse a potential name.
 * @return SD_EINVAL naming the bad string and the allowed ones
 */
enum sd_status sd_potential_parse(const char *s, enum sd_potential *p,
                                  struct sd_error *err);

/** The exponent alpha (2 or 2.5). */
double sd_potential_alpha(enum sd_potential p);

#endif
