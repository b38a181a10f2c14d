/**
 * @file sweep.h
 * `softdisk fc-sweep`: the yield force f_c of SRF-CSF (SPEC §9). From a
 * packing, f is raised quasi-statically, each f starting from the state
 * that stagnated at the previous one; a run at f stagnates when a sample's
 * mean speed falls below stop_speed before the time limit `time`. f_c is
 * the largest f that stagnates. With bracket = 1, f is first doubled from
 * f_start until the flow persists, then raised by df from the last
 * stagnating f. Several sizes and seeds give f_c(N) and the fit
 * f_c(N) = f_c^inf + a N^-b.
 */
#ifndef SOFTDISK_SWEEP_H
#define SOFTDISK_SWEEP_H

#include "softdisk/error.h"
#include "softdisk/fit.h"
#include "softdisk/params.h"
#include "softdisk/run.h"

#include <stddef.h>
#include <stdint.h>

/** Most (N, seed) combinations of one sweep. */
#define SD_SWEEP_MAX 64

/** What a sweep found. */
struct sd_sweep_result {
    size_t n;                      /**< (N, seed) combinations */
    size_t N[SD_SWEEP_MAX];        /**< size */
    uint64_t seed[SD_SWEEP_MAX];   /**< seed */
    double p0[SD_SWEEP_MAX];       /**< pressure of the packing, eps/r0^2 */
    double fc[SD_SWEEP_MAX];       /**< largest stagnating f, eps/r0 */
    double f_flow[SD_SWEEP_MAX];   /**< the first f that kept flowing */
    size_t runs;                   /**< relaxation runs in all */
    int fit_ok;                    /**< 1 if f_c(N) was fitted */
    struct sd_fit_power fit;       /**< xc = f_c^inf, A = a, beta = b */
};

/**
 * Run the sweep of parameters @p p (scene srf-csf, stop_speed > 0) into
 * the folder p->out: sweep.csv (every relaxation) and summary.txt.
 */
enum sd_status sd_sweep_run(const struct sd_params *p,
                            const struct sd_run_control *ctl,
                            struct sd_sweep_result *res, struct sd_error *err);

#endif
