/**
 * @file stats.h
 * Mean and standard error of a correlated time series by block averaging
 * (Flyvbjerg and Petersen, J. Chem. Phys. 91, 461 (1989)).
 *
 * At level k the series is cut into n_k = n / 2^k blocks; the error
 * estimate of the mean is e_k = sqrt(var_k / (n_k - 1)), var_k the variance
 * of the block means. e_k grows with k until the blocks are longer than the
 * correlation time, then stays flat within its own error
 * e_k / sqrt(2 (n_k - 1)). The plateau is taken at the first level whose
 * block length B = 2^k satisfies B^3 > 2 n (e_k / e_0)^4 (the optimal
 * block criterion used by the pyblock package), among levels with at least
 * SD_STATS_MIN_BLOCKS blocks; if none does, the series is too short for its
 * correlation time, the last such level is used and `plateau` is 0.
 */
#ifndef SOFTDISK_STATS_H
#define SOFTDISK_STATS_H

#include "softdisk/error.h"

#include <stddef.h>

/** Fewest blocks a level may have to enter the error estimate. */
#define SD_STATS_MIN_BLOCKS 16

/** Mean and error of a series. */
struct sd_stats_block {
    size_t n;         /**< samples */
    double mean;      /**< sample mean */
    double err;       /**< block-averaging standard error of the mean */
    double err_naive; /**< the error if samples were independent */
    size_t level;     /**< level k where err was taken */
    size_t blocks;    /**< blocks at that level */
    double tau_int;   /**< integrated correlation time in samples,
                           (err / err_naive)^2 / 2 */
    int plateau;      /**< 1 if the optimal-block criterion was met */
};

/**
 * Block-average @p n samples.
 * @return SD_EINVAL for fewer than 2 samples or a non-finite sample
 */
enum sd_status sd_stats_block(const double *x, size_t n,
                              struct sd_stats_block *out, struct sd_error *err);

/**
 * The mean of @p n independent samples and its standard error from their
 * scatter, sqrt(sum (x - mean)^2 / (n - 1) / n): NaN for the mean when n
 * is 0, for the error when n < 2.
 */
void sd_stats_mean_se(const double *x, size_t n, double *mean, double *se);

#endif
