/**
 * @file rng.h
 * The one random number generator (SPEC §6): GSL's mt19937, seeded from the
 * run's seed through a fixed, documented derivation per stream.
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
    SD_RNG_DIRECTIONS = 1  /**< SRF directions n_i */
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

#endif
