/**
 * @file mips.h
 * Phase separation in SRF runs (the paper's appendix on detection):
 * (a) the distribution P(|v|) of the mean speed over samples, Sarle's
 *     bimodality coefficient, the weight of the fast mode and f* where the
 *     two modes have equal weight across a set of runs;
 * (b) the pressure criterion: separated if p/p0 > 1.05 at any sample;
 * (c) the liquid area A_eff: disks with fewer than 3 contacts are the gas;
 *     the gas area is the area of their radical Voronoi (power) cells in
 *     the tessellation of all disks, A_eff = L^2 - gas area, on a pixel
 *     grid refined until the misclassified area is below a requested
 *     fraction of A_eff.
 */
#ifndef SOFTDISK_MIPS_H
#define SOFTDISK_MIPS_H

#include "softdisk/error.h"
#include "softdisk/state.h"

#include <stddef.h>
#include <stdint.h>

/** The liquid area of one configuration. */
struct sd_mips_area {
    double a_eff;     /**< liquid area, r0^2 */
    double fraction;  /**< a_eff / L^2 */
    double bound;     /**< bound on the pixel error, r0^2 */
    double h;         /**< pixel side used, r0 */
    size_t gas_disks; /**< disks with fewer than 3 contacts */
};

/**
 * A_eff of a state (any radii) with pixel error at most rel_error * A_eff:
 * the pixel side is halved from L/64 until (number of pixels on a
 * liquid-gas boundary) h^2 <= rel_error * A_eff, every pixel at most once
 * misclassified being within one pixel of such a boundary.
 * @return SD_EINVAL for rel_error outside (0, 1); SD_EMAXITER if 2^24
 *         pixels a side would be needed
 */
enum sd_status sd_mips_area(const struct sd_state *s, double rel_error,
                            struct sd_mips_area *out, struct sd_error *err);

/**
 * Sarle's bimodality coefficient of n samples,
 *   BC = (g^2 + 1) / (k + 3 (n-1)^2 / ((n-2)(n-3))),
 * g the sample skewness and k the sample excess kurtosis; BC > 5/9 hints
 * at two modes (uniform: 5/9, normal: 1/3). Needs n >= 4.
 */
double sd_mips_bimodality(const double *x, size_t n);

/**
 * Otsu's threshold of n positive samples on a log scale (64 bins): the
 * value splitting them into two classes of the largest between-class
 * variance of log x.
 */
double sd_mips_threshold(const double *x, size_t n);

/**
 * f* from runs sorted by f: the f where the weight w of the fast mode
 * crosses 1/2, interpolated linearly between the two runs that bracket
 * it; NaN if it does not cross.
 */
double sd_mips_fstar(const double *f, const double *w, size_t n);

/** A CSF run whose mean speed decays at least as fast as t^b with b below
 * this across the averaging window is a solid still relaxing, not a flow
 * (a stationary flow has b = 0; measured solids at phi = 0.925, N = 1024
 * have b = -0.42 to -0.74, a flowing liquid -0.025: docs/mips.md). */
#define SD_MIPS_DECAY_EXPONENT (-0.1)

/** ... and b must lie this many standard errors below 0, so that the
 * fluctuations of a flow in a short window are not taken for a decay. */
#define SD_MIPS_DECAY_SIGMAS 3.0

/** Sarle's coefficient above which a sample hints at two modes (that of a
 * uniform law, 5/9). */
#define SD_MIPS_BIMODAL (5.0 / 9.0)

/**
 * The decay of the mean speed across a window: the least-squares slope b
 * of ln v against ln t over the n samples with t > 0 and v > 0, so v ~ t^b
 * (b is independent of where the window sits for a power-law decay), and
 * its standard error b_err = s sqrt(g / Sxx), s the residual standard
 * deviation, Sxx = sum (ln t - mean)^2, g = max(1, 2 tau_int) with tau_int
 * the block-averaging correlation time of the residuals in samples.
 * @param[out] b, b_err NaN with fewer than 4 usable samples
 * @return SD_ENOMEM; errors of sd_stats_block
 */
enum sd_status sd_mips_speed_decay(const double *t, const double *v, size_t n,
                                   double *b, double *b_err,
                                   struct sd_error *err);

/** Whether a run flows; only flowing runs enter P(|v|) across runs. */
enum sd_mips_state {
    SD_MIPS_FLOWING = 0,  /**< CPV (driven at a fixed rate), or CSF whose
                               mean speed does not decay */
    SD_MIPS_RELAXING = 1, /**< CSF, mean speed ~ t^b with b <
                               SD_MIPS_DECAY_EXPONENT, SD_MIPS_DECAY_SIGMAS
                               standard errors below 0: a solid relaxing */
    SD_MIPS_STAGNATED = 2 /**< CSF stopped by stop_speed: a solid */
};

/** The phase-separation measures of one SRF run folder. */
struct sd_mips_run {
    double f;                 /**< mean self-force after the transient (f of
                                   params.ini if no sample), eps/r0 */
    double f_over_p0;         /**< its ratio to p0 (NaN if p0 unknown) */
    size_t samples;           /**< samples after the transient */
    double mean_speed;        /**< mean of the mean speed, r0/t0 (NaN if no
                                   sample) */
    enum sd_mips_state state; /**< flowing, relaxing or stagnated */
    double decay;             /**< CSF: b of sd_mips_speed_decay (NaN for CPV
                                   or fewer than 4 samples) */
    double decay_err;         /**< its standard error */
    uint64_t stagnated_step;  /**< the step of the sample below stop_speed
                                   (stagnated) */
    double last_speed;        /**< mean speed of the last sample, r0/t0 */
    double stop_speed;        /**< stop_speed of params.ini, r0/t0 */
    double bimodality;        /**< Sarle's coefficient of the mean speeds; NaN
                                   unless flowing (a relaxing solid's decay is
                                   no distribution of a steady state) */
    double fast_weight;       /**< fraction of samples above the pooled
                                   threshold: the weight of the fast mode; NaN
                                   unless flowing and a threshold exists */
    double max_p_over_p0; /**< largest p/p0 of any sample (NaN if unknown) */
    int separated;        /**< 1 if max p/p0 > 1.05 (the pressure test) */
    struct sd_mips_area area; /**< A_eff of final.xyz */
};

/** Why there is no speed threshold (and so no fast weight or f*). */
enum sd_mips_pool_verdict {
    SD_MIPS_POOL_SPLIT = 0,      /**< threshold and weights computed */
    SD_MIPS_POOL_NO_FLOWING = 1, /**< no flowing run */
    SD_MIPS_POOL_ONE_RUN = 2,    /**< one flowing run: Otsu's method splits
                                      any sample in two, so its split of
                                      one run is no evidence of two modes,
                                      and f* needs runs at several f */
    SD_MIPS_POOL_UNIMODAL = 3    /**< the pooled ln speeds are not bimodal
                                      (coefficient <= SD_MIPS_BIMODAL) */
};

/** P(|v|) pooled over the flowing runs. */
struct sd_mips_pool {
    size_t flowing;    /**< runs pooled */
    size_t samples;    /**< samples pooled */
    double bimodality; /**< Sarle's coefficient of the pooled ln |v| (NaN
                            with fewer than 2 runs or 4 samples) */
    enum sd_mips_pool_verdict verdict; /**< whether a threshold exists */
    double threshold; /**< Otsu's threshold of the pooled speeds, r0/t0;
                           NaN unless verdict is SD_MIPS_POOL_SPLIT */
    double fstar;     /**< f where the fast weight crosses 1/2 across
                           the flowing runs, eps/r0; NaN if there is no
                           threshold or the weights do not cross */
};

/**
 * Measure SRF run folders (series.csv after the transient of params.ini,
 * final.xyz): each run's state (sd_mips_state: a CSF run stopped by
 * stop_speed, or whose mean speed decays across the window, is a solid),
 * its P(|v|) statistics when it flows, the pressure test and A_eff within
 * rel_error. Across the flowing runs only (a solid's speeds are no mode of
 * a flow and would drag the threshold down): the pooled Otsu threshold and
 * the fast-mode weights, if two or more runs flow and their pooled ln
 * speeds are bimodal, and then f* across the runs (by mean f).
 * @param[out] runs n results; @param[out] pool the pooled verdict
 * @return SD_EINVAL for a non-SRF run or a flowing run with fewer than 4
 *         samples after the transient; errors reading the folders
 */
enum sd_status sd_mips_runs(const char *const *dirs, size_t n, double rel_error,
                            struct sd_mips_run *runs, struct sd_mips_pool *pool,
                            struct sd_error *err);

#endif
