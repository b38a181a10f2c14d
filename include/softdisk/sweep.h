/**
 * @file sweep.h
 * `softdisk fc-sweep`: the yield force f_c of SRF-CSF (physics.md §9). From a
 * packing (or the state in `init`), f is raised quasi-statically, each f
 * starting from the state that stagnated at the previous one; a run at f
 * stagnates when a sample's mean speed falls below stop_speed before the
 * time limit. f_c is the largest f that stagnates. With bracket = 1, f is
 * first doubled from f_start until a run does not stagnate within `time`;
 * the df stage then raises f by df from the last stagnating f.
 *
 * The time limit: the first f of the df stage that does not stagnate
 * within `time` is continued on the same trajectory to 4, 16, ... times
 * `time` (up to time_max); where it stagnates, the df stage goes on with
 * the longer limit. So f_c is known at each limit, each value the f_c of a
 * sweep with that limit from the start (the bracket aside); f_c is
 * converged in the time limit when the last limit, 4 times the one
 * before, changed nothing, else it is a lower bound. Several sizes and
 * seeds give f_c(N) and the fit f_c(N) = f_c^inf + a N^-b.
 */
#ifndef SOFTDISK_SWEEP_H
#define SOFTDISK_SWEEP_H

#include "softdisk/error.h"
#include "softdisk/fit.h"
#include "softdisk/params.h"
#include "softdisk/run.h"

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/** Most (N, seed) combinations of one sweep. */
#define SD_SWEEP_MAX 256

/** Most time limits time * 4^k, k = 0, 1, ... of one sweep. */
#define SD_SWEEP_LEVELS 12

/**
 * A flowing run whose mean speed over its last relaxation is below this
 * many times stop_speed creeps on the edge of stagnating: its verdict is
 * not converged. Measured at N = 256 (docs/sweep.md): creeping states that
 * arrest after 1e4 to 1e5 t0 move at 1.6 to 5 stop_speed; the flow at
 * f = 0.005, which never arrested in 1e6 t0, at about 60.
 */
#define SD_SWEEP_FLOW_MARGIN 10.0

/** Folder of the state files, inside the sweep's folder. */
#define SD_SWEEP_STATES_DIR "states"

/** What the sweep found for one size and seed. */
struct sd_sweep_case {
    size_t N;              /**< size */
    uint64_t seed;         /**< seed (directions; positions of a packing) */
    double p0;             /**< pressure of the packing, eps/r0^2 */
    double f_first;        /**< the first f of the sweep, eps/r0 */
    int found;             /**< 1 if some f stagnated within the last limit;
                                0: nothing did, f_c < f_first */
    double fc;             /**< largest f that stagnated within the last
                                limit, eps/r0 (0 when found = 0) */
    double f_flow;         /**< the f that kept flowing over the last limit */
    double flow_min_speed; /**< the smallest sampled mean speed of that
                                run, r0/t0 (near stop_speed: it almost
                                stagnated) */
    size_t levels;         /**< time limits used, 1..SD_SWEEP_LEVELS */
    double limit[SD_SWEEP_LEVELS]; /**< the limits time * 4^k, t0 */
    int found_at[SD_SWEEP_LEVELS]; /**< found, with limit[k] */
    double fc_at[SD_SWEEP_LEVELS]; /**< f_c with limit[k], eps/r0 */
    double flow_trend;           /**< d ln v / d ln t of that run's mean speed v
                                      between the first and the second half of its
                                      last relaxation (NaN if not measurable) */
    double flow_stagnation_time; /**< when the power law of flow_trend,
                                      carried on from the second half,
                                      would reach stop_speed, t0
                                      (infinite if the speed does not
                                      fall) */
    int flow_slowing;       /**< 1 if flow_stagnation_time is within the next,
                                 4 times longer, limit (or the trend is not
                                 measurable): the run may yet stagnate */
    double flow_mean_speed; /**< mean of its sampled mean speeds over its
                                 last relaxation, r0/t0 */
    int flow_creeping;      /**< 1 if flow_mean_speed < SD_SWEEP_FLOW_MARGIN
                                 stop_speed: a creep that may yet stagnate */
    double rise;            /**< what the last 4-fold longer limit added to f_c
                                 (at least df) when not converged, else 0,
                                 eps/r0 */
    double fc_upper;        /**< the stated one-sided error: f_c lies in
                                 [fc, fc_upper) with fc_upper = fc + df + rise
                                 (f_c < fc_upper when nothing stagnated), eps/r0 */
    int converged; /**< 1 if levels >= 2, the last limit, 4 times the one
                        before, left the verdict unchanged, and the first
                        flowing f is neither slowing down nor creeping */
};

/** What a sweep found. */
struct sd_sweep_result {
    size_t n;                             /**< (N, seed) combinations */
    struct sd_sweep_case c[SD_SWEEP_MAX]; /**< one per combination */
    size_t runs;             /**< relaxations (rows of sweep.csv) */
    int fit_ok;              /**< 1 if f_c(N) was fitted */
    size_t fit_sizes;        /**< sizes in the fit */
    size_t fit_unconverged;  /**< of their f_c, not converged in
                                  the time limit (lower bounds) */
    struct sd_fit_power fit; /**< xc = f_c^inf, A = a, beta = b */
};

/**
 * Run the sweep of parameters @p p (scene srf-csf, stop_speed > 0,
 * time > 0) into the folder p->out: sweep.csv (every relaxation),
 * summary.txt, and states/ with the last state of every f (file names
 * N<N>-seed<S>-f<f>.xyz for the df stage, N<N>-seed<S>-bracket-f<f>.xyz
 * for the doubling; f with %.10g).
 * @return SD_EINVAL for meaningless keys (named) before any work, else
 *         the first error of a relaxation or a file
 */
enum sd_status sd_sweep_run(const struct sd_params *p,
                            const struct sd_run_control *ctl,
                            struct sd_sweep_result *res, struct sd_error *err);

/**
 * Everything about the parameters of a sweep that can be refused before
 * any work: the scene (one that stagnates, srf-csf), stop_speed > 0,
 * time > 0, keys a sweep would ignore, df and f_start above stop_speed.
 * @return SD_EINVAL naming the key
 */
enum sd_status sd_sweep_check(const struct sd_params *p, struct sd_error *err);

/**
 * The mean f_c of cases c[idx[0]], ..., c[idx[m - 1]] (each found, m >= 1)
 * and its standard error over them (n - 1); with one case, or all equal,
 * the resolution df/2 stands for the error.
 * @return 1 if the error is the scatter's, 0 if it is df/2
 */
int sd_sweep_fc_mean(const struct sd_sweep_case *c, const size_t *idx, size_t m,
                     double df, double *mean, double *se);

/**
 * summary.txt of a sweep into p->out (atomically): the header, the lines
 * of each case of @p res, f_c per size of @p ns (mean and standard error
 * over seeds) and the f_c(N) fit into res (fit_ok, fit, ...). @p phi and
 * @p potential are the packings' (for the header).
 * @return SD_EIO; SD_EINVAL if the time limits of p are bad
 */
enum sd_status sd_sweep_summarize(const struct sd_params *p, const uint64_t *ns,
                                  size_t nn, double phi, const char *potential,
                                  struct sd_sweep_result *res,
                                  struct sd_error *err);

/**
 * One case with the exact value of every field ("name value" lines,
 * %.17g), for softdisk ensemble: its members' cases are reduced in
 * another process. sd_sweep_case_read gives back the same bits.
 */
void sd_sweep_case_write(FILE *fp, const struct sd_sweep_case *c);

/**
 * Read a file of sd_sweep_case_write into @p c.
 * @return SD_EIO; SD_EFORMAT naming the file for a missing field or a
 *         malformed line
 */
enum sd_status sd_sweep_case_read(const char *path, struct sd_sweep_case *c,
                                  struct sd_error *err);

/**
 * The number of time limits of a sweep: time * 4^k for k = 0, 1, ...
 * while the limit in steps stays within time_max (0: 16 time).
 * @return 0 with err set if time_max is below time or asks for more than
 *         SD_SWEEP_LEVELS limits
 */
size_t sd_sweep_levels(const struct sd_params *p, struct sd_error *err);

#endif
