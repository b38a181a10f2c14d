/**
 * @file run.h
 * `softdisk run`: a scene from a parameter file into a run folder
 * (docs/run.md): params.ini, initial.xyz, series.csv, checkpoint.bin,
 * final.xyz, summary.txt. Restart from the checkpoint reproduces the
 * uninterrupted run bit for bit.
 */
#ifndef SOFTDISK_RUN_H
#define SOFTDISK_RUN_H

#include "softdisk/error.h"
#include "softdisk/force.h"
#include "softdisk/params.h"
#include "softdisk/state.h"

#include <signal.h>
#include <stdint.h>
#include <stdio.h>

/** How a run is driven from outside. */
struct sd_run_control {
    int force;                   /**< replace an existing run folder */
    int verbose;                 /**< information lines on log */
    int progress;                /**< a progress line on log (a terminal) */
    double progress_every;       /**< > 0: every this many seconds a whole
                                      line "DIR: P% (step k/n), ETA" on log,
                                      for logs and runs side by side */
    FILE *log;                   /**< where messages go (stderr) or NULL */
    volatile sig_atomic_t *stop; /**< set by a signal handler: checkpoint
                                     and return SD_CONTINUE; may be NULL */
    uint64_t stop_at;            /**< stop at this step as if signalled
                                      (tests); 0: never */
};

/**
 * A quantity whose mean over the first half of the averaging window and
 * over the second half differ by more than this many standard errors of
 * the difference (sd_run_result.avg_drift) is reported as drifting: the
 * transient may end inside the stress overshoot, or the series has not
 * reached a steady state. 4 rather than 3 because the error is itself a
 * lower bound when blocking finds no plateau: the demo scene, stationary
 * by a run four times as long, scores up to 3.6 (docs/run.md).
 */
#define SD_RUN_DRIFT_Z 4.0

/** What a run produced. */
struct sd_run_result {
    uint64_t step;            /**< last step reached */
    uint64_t steps;           /**< steps the run asks for */
    double lambda_max;        /**< Hessian estimate at the start, eps/r0^2 */
    double margin;            /**< dt lambda_max / 2 */
    int navg;                 /**< averaged quantities */
    const char *avg_name[16]; /**< their series.csv names, with units */
    double avg_mean[16];      /**< means after the transient */
    double avg_err[16];       /**< block-averaging standard errors */
    int avg_plateau[16];      /**< 0: no blocking plateau, the error is
                                   a lower bound */
    int avg_fixed[16];        /**< 1: the scene holds it (vpar in
                                   srf-cpv, f in srf-csf): its spread
                                   is rounding, not statistics */
    double avg_drift[16];     /**< |mean of the first half of the
                                   window - mean of the second half| /
                                   (2 e), the standard error of that
                                   difference, e the blocking error of
                                   the series less its straight-line
                                   fit (NaN with fewer than 4 samples) */
    int avg_drifts;           /**< 1 if avg_drift > SD_RUN_DRIFT_Z */
    size_t samples;           /**< rows in the averages */
    size_t N;                 /**< disks */
    double L;                 /**< box side, r0 */
    double phi;               /**< packing fraction sum pi a_i^2 / L^2 */
    double p0;                /**< pressure of the jammed packing, eps/r0^2
                                   (NaN if the state does not carry it) */
    enum sd_force_kernel force_kernel; /**< the pair loop of the run */
    int stagnated;            /**< 1 if a CSF run stagnated (stop_speed) */
    double stagnation_time;   /**< when, t0 */
    size_t reversals;         /**< shear reversals made (reverse_every) */
    size_t reversals_reached; /**< of them, reaching -sigma_bar */
    double t_star;            /**< mean t* over those, t0 (docs/reversal.md) */
    double t_star_err;        /**< its standard error (0 with fewer than 2) */
    char dir[SD_PATH_MAX];    /**< the run folder */
};

/**
 * Start a run from validated parameters.
 * @return SD_OK when finished; SD_CONTINUE when stopped (checkpoint
 *         written, resumable); SD_EINVAL if the folder exists without
 *         force; other errors
 */
enum sd_status sd_run_start(const struct sd_params *p,
                            const struct sd_run_control *ctl,
                            struct sd_run_result *res, struct sd_error *err);

/**
 * Take what the init state file decides before a run: with init = FILE
 * whose header names a potential, @p p gets that potential when it sets
 * none (origin SD_PARAMS_FROM_STATE); a different potential in @p p is
 * refused, naming both and where each came from (@p source: the scene
 * file, for messages). Without init, or without potential= in the
 * header, @p p is unchanged. sd_run_start refuses a mismatch too, so a
 * caller that skips this gets an error, never the wrong potential.
 * @return SD_EINVAL for a mismatch; SD_EIO if the file cannot be opened
 */
enum sd_status sd_run_resolve_init(struct sd_params *p, const char *source,
                                   struct sd_error *err);

/**
 * The state a run of @p p starts from, as sd_run_start makes it: the init
 * file (its potential checked against @p p), or a fresh FIRE packing; a
 * Lees–Edwards box for a sheared scene, the quenched directions of an SRF
 * scene (the file's, else drawn from the seed). A line on @p log (or NULL)
 * for a fresh packing. Nothing is left allocated on failure.
 */
enum sd_status sd_run_initial_state(const struct sd_params *p,
                                    struct sd_state **out, FILE *log,
                                    struct sd_error *err);

/** The monotonic clock, in seconds (for progress and wall times). */
double sd_run_seconds(void);

/**
 * The progress of a loop of @p total steps on ctl->log, at most every 0.5 s
 * (a terminal line rewritten with a carriage return, when ctl->progress) or
 * every ctl->progress_every s (whole lines "DIR: P% (step k/n), R steps/s, ETA
 * T s"); the rate counts the steps since @p start, done at time @p t0;
 * *last is the time of the last line (updated).
 */
void sd_run_progress(const struct sd_run_control *ctl, const char *dir,
                     uint64_t done, uint64_t total, uint64_t start, double t0,
                     double *last);

/** Continue the run in folder @p dir from its checkpoint. */
enum sd_status sd_run_resume(const char *dir, const struct sd_run_control *ctl,
                             struct sd_run_result *res, struct sd_error *err);

#endif
