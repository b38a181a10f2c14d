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

/** The phase-separation measures of one SRF run folder. */
struct sd_mips_run {
    double f;            /**< mean self-force after the transient, eps/r0 */
    double f_over_p0;    /**< its ratio to p0 (NaN if p0 unknown) */
    size_t samples;      /**< samples after the transient */
    double mean_speed;   /**< mean of the mean speed, r0/t0 */
    double bimodality;   /**< Sarle's coefficient of the mean speeds */
    double fast_weight;  /**< fraction of samples above the pooled
                              threshold: the weight of the fast mode */
    double max_p_over_p0; /**< largest p/p0 of any sample (NaN if unknown) */
    int separated;       /**< 1 if max p/p0 > 1.05 (the pressure test) */
    struct sd_mips_area area; /**< A_eff of final.xyz */
};

/**
 * Measure SRF run folders (series.csv after the transient of params.ini,
 * final.xyz): each run's P(|v|) statistics, the pooled Otsu threshold of
 * all mean speeds, the fast-mode weights, f* across the runs (by mean f),
 * the pressure test and A_eff within rel_error.
 * @param[out] runs n results; @param[out] threshold, fstar (NaN if the
 *             weights never cross 1/2)
 */
enum sd_status sd_mips_runs(const char *const *dirs, size_t n,
                            double rel_error, struct sd_mips_run *runs,
                            double *threshold, double *fstar,
                            struct sd_error *err);

#endif
