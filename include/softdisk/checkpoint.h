/**
 * @file checkpoint.h
 * Bit-exact restart files (docs/checkpoint.md).
 *
 * Layout (all integers and doubles in the writer's byte order, which the
 * byte-order marker lets a reader detect):
 *   8 bytes  magic "softdisk"
 *   u32      format version (SD_CHECKPOINT_VERSION)
 *   u32      byte-order marker 0x01020304
 *   u32      number of fields
 *   fields:  char name[24] (NUL-padded), u32 type (1 u64, 2 f64, 3 f64[]),
 *            u64 count, count * 8 bytes of data
 *   u64      FNV-1a 64 checksum of every byte before it (offset basis
 *            14695981039346656037; format 1: 1469598103934665603)
 * Written to a temporary name, fsync'ed and renamed (never half-written).
 */
#ifndef SOFTDISK_CHECKPOINT_H
#define SOFTDISK_CHECKPOINT_H

#include "softdisk/error.h"
#include "softdisk/state.h"

#include <stdint.h>

/** Format version of checkpoint files written (1 is still read). */
#define SD_CHECKPOINT_VERSION 2u

/** What a run needs besides the state to continue exactly. */
struct sd_checkpoint_meta {
    uint64_t params_hash;  /**< sd_params_hash of the run's parameters */
    uint64_t series_bytes; /**< length of series.csv at this step, bytes */
    double lambda_max;     /**< Hessian estimate at the run's start, so a
                                resumed run reports the same, eps/r0^2 */
    int finished;          /**< 1: written after the run's last row and
                                final.xyz, nothing is left to do */
    uint32_t version;      /**< format version of the file read (set by
                                sd_checkpoint_read; the writer writes
                                SD_CHECKPOINT_VERSION) */
};

/**
 * Write the state and meta data to @p path atomically.
 * @return SD_ENONFINITE (nothing written) or SD_EIO
 */
enum sd_status sd_checkpoint_write(const char *path, const struct sd_state *s,
                                   const struct sd_checkpoint_meta *meta,
                                   struct sd_error *err);

/**
 * Read a checkpoint. Refuses a wrong magic, version, byte order, checksum,
 * a truncated file or missing fields, naming the file and the reason.
 * @param[out] out newly allocated state (caller frees)
 * @return SD_EFORMAT or SD_EIO
 */
enum sd_status sd_checkpoint_read(const char *path, struct sd_state **out,
                                  struct sd_checkpoint_meta *meta,
                                  struct sd_error *err);

/**
 * FNV-1a 64 of @p n bytes, offset basis 14695981039346656037, prime
 * 1099511628211: the checksum of format 2 (exposed for tests).
 */
uint64_t sd_checkpoint_fnv1a(const void *data, size_t n);

/** The checksum of format 1: FNV-1a 64 from offset basis
 * 1469598103934665603 (a digit short of FNV's). */
uint64_t sd_checkpoint_fnv1a_v1(const void *data, size_t n);

struct sd_params;

/**
 * The hash of @p p by the rule of the checkpoint @p meta was read from
 * (sd_params_hash_v1 for format 1, sd_params_hash for format 2), to
 * compare with meta->params_hash.
 */
uint64_t sd_checkpoint_params_hash(const struct sd_checkpoint_meta *meta,
                                   const struct sd_params *p);

#endif
