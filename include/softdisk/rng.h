/**
 * @file rng.h
 * The one random number generator (physics.md §6): GSL's mt19937, seeded from
 * the run's seed through a fixed, documented derivation per stream.
 *
 * Derivation (docs/rng.md): for stream s and seed S,
 *   z = S + (s + 1) * 0x9E3779B97F4A7C15 (mod 2^64), then splitmix64(z),
 *   and the mt19937 seed is the upper 32 bits of the result.
 * The RNG is used only in set-up, never in step or force functions.
 */
#ifndef SOFTDISK_RNG_H
#define SOFTDISK_RNG_H

#include "softdisk/error.h"
#include "softdisk/state.h"

#include <gsl/gsl_rng.h>
#include <stdint.h>

/** Streams derived from one seed; their numbers are fixed forever. */
enum sd_rng_stream {
    SD_RNG_POSITIONS = 0,  /**< initial positions */
    SD_RNG_DIRECTIONS = 1, /**< SRF directions n_i */
    SD_RNG_BOOTSTRAP = 2   /**< bootstrap resampling in fits (sd_fit_hb) */
};

/** The splitmix64 finaliser (Steele, Lea, Flood 2014), a bijection. */
uint64_t sd_rng_splitmix64(uint64_t z);

/** The 32-bit mt19937 seed of stream @p stream for run seed @p seed. */
unsigned long sd_rng_derive(uint64_t seed, enum sd_rng_stream stream);

/**
 * A new gsl_rng_mt19937 seeded for one stream.
 * @return NULL with err set on allocation failure
 */
gsl_rng *sd_rng_alloc(uint64_t seed, enum sd_rng_stream stream,
                      struct sd_error *err);

/**
 * Uniform random positions in the box: for i = 0..N-1, x_i = L u then
 * y_i = L u with u from gsl_rng_uniform (in [0, 1)).
 */
void sd_rng_positions(gsl_rng *r, struct sd_state *s);

/**
 * Quenched directions n_i for SRF scenes (physics.md §3, §6), uniform in angle,
 * with sum_i n_i = 0 exactly and |n_i| = 1 to a few ulps:
 * 1. Marsaglia: (u, v) = 2 U - 1 from gsl_rng_uniform until
 *    0 < s = u^2 + v^2 < 1, then n = (u, v)/sqrt(s) (no cos or sin);
 * 2. damped Newton on the sum S = sum n: every n is shifted by t a and
 *    renormalised, with (N I - M) a = S, M = sum n n^T, which cancels S to
 *    first order; t = 1, 1/2, ... until |S| decreases; S falls
 *    quadratically to rounding level (N = 2: the second direction is
 *    minus the first);
 * 3. round every component to a multiple of 2^-52, and take the integer
 *    sum (a few units) off the disks one unit each, so the sum is zero in
 *    integers, then checked (an assert).
 * @param[out] nx, ny N components each
 * @return SD_EINVAL for N < 2; SD_EMAXITER if the sum does not converge
 */
enum sd_status sd_rng_directions(gsl_rng *r, size_t N, double *nx, double *ny,
                                 struct sd_error *err);

#endif
