/**
 * @file flowcurve.h
 * `softdisk flowcurve`: one run per rate from one packing, the flow curve
 * of mean stress against rate, and its Herschel-Bulkley fit
 * rate = A (s - s_c)^beta (physics.md §9, §10; docs/flowcurve.md).
 *
 * The rate key is gdot (scene ss), vpar (srf-cpv) or f (srf-csf). Every
 * rate runs from the same state (OUT/packing.xyz, made once, or `init`)
 * into OUT/rate-<r>/, a normal run folder (run.h). Runs are independent
 * processes, at most `jobs` at a time, each with one OpenMP thread; a run
 * changes no bit with the number of threads or processes, so the output
 * does not depend on `jobs`. Finished rates are skipped on a second
 * invocation and unfinished ones resumed from their checkpoints.
 */
#ifndef SOFTDISK_FLOWCURVE_H
#define SOFTDISK_FLOWCURVE_H

#include "softdisk/error.h"
#include "softdisk/fit.h"
#include "softdisk/io.h"
#include "softdisk/params.h"

#include <signal.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/** Most rates of one flow curve. */
#define SD_FLOWCURVE_MAX 64

/** Seconds between the progress lines of each run (verbose only). */
#define SD_FLOWCURVE_PROGRESS_EVERY 60.0

/** Bootstrap resamples of the Herschel-Bulkley fit. */
#define SD_FLOWCURVE_NBOOT 200

/** Seed of the bootstrap (fixed, so fit.txt is reproducible). */
#define SD_FLOWCURVE_BOOT_SEED 20240613u

/** How a flow curve is driven from outside. */
struct sd_flowcurve_control {
    int force;          /**< remake the packing and rerun every rate */
    int verbose;        /**< a progress line per rate on log */
    FILE *log;          /**< where messages go (stderr) or NULL */
    size_t jobs;        /**< runs at a time; 0: the online CPUs */
    int plot;           /**< 1: write flowcurve.gp (flowcurve.png and
                             hb.png) for the caller's gnuplot */
    const char *source; /**< the parameter file, for messages (or NULL) */
    volatile sig_atomic_t *stop; /**< set by a signal handler: the runs
                                     checkpoint and stop; may be NULL */
    int dry_run;                 /**< 1: plan without making or writing
                                      anything (an existing folder is
                                      still checked) */
};

/** One point of the flow curve, from OUT/rate-<r>/summary.txt. */
struct sd_flowcurve_point {
    double rate;               /**< value of the rate key (gdot, vpar or f) */
    double s, s_err;           /**< mean sigma (ss) [eps/r0^2], f (srf-cpv)
                                    [eps/r0] or vpar (srf-csf) [r0/t0], and its
                                    block-averaging error */
    size_t samples;            /**< rows in the averages */
    double gdot_R, gdot_R_err; /**< SRF: mean gdot_R [1/t0]; ss: NaN */
    double dv, dv_err;         /**< mean rms non-affine speed [r0/t0] */
    int status;                /**< 0 ran, 1 resumed, 2 finished already */
};

/** What a flow curve produced. */
struct sd_flowcurve_result {
    size_t n;                                       /**< rates */
    struct sd_flowcurve_point pt[SD_FLOWCURVE_MAX]; /**< in given order */
    size_t ran, resumed, skipped;                   /**< runs by status */
    int hb_ok;                     /**< 1 if the HB fit succeeded */
    struct sd_fit_hb hb;           /**< rate = A (s - s_c)^beta */
    int hb_fixed_ok;               /**< 1 if the fixed-s_c fit was asked and
                                        succeeded */
    struct sd_fit_hb hb_fixed;     /**< with s_c = sigma_c or f_c */
    int dv_ok;                     /**< 1 if the rms-speed fit succeeded */
    struct sd_fit_pow dv_fit;      /**< rms dv = A rate^b (rate gdot or
                                        gdot_R) */
    char hb_msg[SD_ERROR_MSG_LEN]; /**< why the HB fit failed */
    double p0;                     /**< pressure of the packing, eps/r0^2, or
                                        NaN if its file does not give it */
    double G0;                     /**< ss: static shear modulus of the packing
                                        (sd_modulus_measure), eps/r0^2; NaN if
                                        not measured or not > 0 */
    double V_s;                    /**< ss: sqrt(G0/rho), r0/t0, or NaN */
    struct sd_io_plot plot;        /**< flowcurve.gp and its PNGs, for the
                                        caller to run gnuplot on (ready = 0:
                                        no script) */
    int plots;                     /**< 1 if the caller's gnuplot wrote both
                                        PNGs (the library leaves 0) */
};

/** What a flow curve does with one folder. */
enum sd_flowcurve_mode {
    SD_FLOWCURVE_START,   /**< a new run */
    SD_FLOWCURVE_RESTART, /**< a run again (--force, or stopped before its
                               first checkpoint) */
    SD_FLOWCURVE_RESUME,  /**< continue from its checkpoint */
    SD_FLOWCURVE_SKIP,    /**< finished already */
    SD_FLOWCURVE_PACK     /**< make the packing */
};

/** One job of a flow curve: the packing, or one rate's run. */
struct sd_flowcurve_job {
    size_t k;                    /**< rate index; SIZE_MAX: the packing */
    enum sd_flowcurve_mode mode; /**< what to do */
    char dir[SD_PATH_MAX];       /**< the rate's folder (the packing: its
                                      file) */
};

/**
 * The work of a flow curve, planned before any of it is done: the rates,
 * each rate's parameters and folder and what to do with it, and the jobs
 * in order (the packing first when it is to be made). Large: allocate it
 * with sd_flowcurve_plan_alloc. The parameters are shallow copies of the
 * ones planned from, which must outlive the plan.
 */
struct sd_flowcurve_plan {
    size_t n;                                 /**< rates */
    double rates[SD_FLOWCURVE_MAX];           /**< values of the rate key */
    const char *key;                          /**< the rate key's name */
    struct sd_params def;                     /**< the defaults (owned) */
    struct sd_params base;                    /**< the parameters without
                                                   what differs by rate */
    struct sd_params qs[SD_FLOWCURVE_MAX];    /**< each rate's run */
    char dirs[SD_FLOWCURVE_MAX][SD_PATH_MAX]; /**< OUT/rate-<r> */
    enum sd_flowcurve_mode mode[SD_FLOWCURVE_MAX]; /**< per rate */
    char packing[SD_PATH_MAX];                     /**< the state every rate
                                                        starts from */
    int make_packing;                              /**< 1: jobs[0] makes it */
    struct sd_flowcurve_job jobs[SD_FLOWCURVE_MAX + 1]; /**< to do, in
                                                 order */
    size_t njobs;                                       /**< of them */
};

/**
 * Parse a comma-separated list of rates, each a finite number > 0, no
 * two equal. @p where names the source for messages ("scene.ini:7",
 * "command line").
 * @return SD_EINVAL naming the offending token
 */
enum sd_status sd_flowcurve_parse_rates(const char *text, const char *where,
                                        double *rates, size_t max, size_t *n,
                                        struct sd_error *err);

/** The rate key of a scene: "gdot", "vpar" or "f"; NULL if unknown. */
const char *sd_flowcurve_rate_key(const char *scene);

/** A plan with its defaults, or NULL (no memory). */
struct sd_flowcurve_plan *sd_flowcurve_plan_alloc(void);

/** Free a plan; NULL is allowed. */
void sd_flowcurve_plan_free(struct sd_flowcurve_plan *plan);

/**
 * Plan the flow curve of validated parameters @p p (keys of `softdisk
 * run` plus rates, sigma_c, f_c) into p->out, before any run: parse and
 * check the rates and keys, make p->out with params.ini (refusing a
 * folder of other parameters without ctl->force), decide whether the
 * packing is to be made, and for each rate its parameters and whether it
 * is started, resumed or skipped (res: n, ran, resumed, skipped, status).
 * @return SD_EINVAL for bad parameters or a folder of other parameters;
 *         SD_EIO
 */
enum sd_status sd_flowcurve_plan_make(const struct sd_params *p,
                                      const struct sd_flowcurve_control *ctl,
                                      struct sd_flowcurve_plan *plan,
                                      struct sd_flowcurve_result *res,
                                      struct sd_error *err);

/**
 * Do one job of @p plan in this process: make the packing, or start or
 * resume one rate's run (sd_run_start, sd_run_resume). The runs are
 * independent, so the jobs may be done in separate processes at once
 * (softdisk flowcurve does); nothing they write depends on it.
 * @return SD_CONTINUE if the run stopped on ctl->stop (resumable); the
 *         run's error, prefixed with its folder
 */
enum sd_status sd_flowcurve_job_do(const struct sd_flowcurve_plan *plan,
                                   const struct sd_flowcurve_job *job,
                                   const struct sd_flowcurve_control *ctl,
                                   struct sd_error *err);

/** The line of a job as it starts ("[k/n] gdot = r: running in DIR", or
 * the packing's), on @p log (NULL: none). */
void sd_flowcurve_job_note(const struct sd_flowcurve_plan *plan,
                           const struct sd_flowcurve_job *job,
                           const struct sd_params *p, FILE *log);

/** The lines of the rates finished already, on @p log (NULL: none). */
void sd_flowcurve_skip_notes(const struct sd_flowcurve_plan *plan, FILE *log);

/**
 * After every job: read each rate's summary, the packing's scales, and
 * write flowcurve.csv, fit.txt and flowcurve.gp (res->plot, for the
 * caller to run gnuplot on). A failing fit is reported in @p res and on
 * the log, not as an error.
 * @return SD_EIO, SD_EFORMAT (a summary without the averages)
 */
enum sd_status sd_flowcurve_finish(const struct sd_params *p,
                                   const struct sd_flowcurve_plan *plan,
                                   const struct sd_flowcurve_control *ctl,
                                   struct sd_flowcurve_result *res,
                                   struct sd_error *err);

/**
 * The whole flow curve in this process, one job after the other:
 * sd_flowcurve_plan_make, sd_flowcurve_job_do for each job,
 * sd_flowcurve_finish. packing.xyz, rate-<r>/, params.ini,
 * flowcurve.csv, fit.txt and flowcurve.gp (no PNG: the library starts no
 * program; res->plot says how).
 * @return SD_OK; SD_CONTINUE if stopped by a signal (resumable);
 *         SD_EINVAL for bad parameters or a folder of other parameters
 *         without force; the first failing run's error
 */
enum sd_status sd_flowcurve_run(const struct sd_params *p,
                                const struct sd_flowcurve_control *ctl,
                                struct sd_flowcurve_result *res,
                                struct sd_error *err);

/**
 * The points of the Herschel-Bulkley fit rate = A (s - s_c)^beta from
 * the res->n points of @p res, as the flow curve fits them: rate = gdot
 * (ss) or the mean gdot_R (srf); s = the mean sigma (ss), the mean f
 * (srf-cpv) or the control f (srf-csf); s_err = the error of s, in
 * srf-csf the error of gdot_R carried over by the slope between the
 * neighbouring points.
 * @return SD_EINVAL in srf-csf if a point has no neighbours or gdot_R
 *         does not grow with f
 */
enum sd_status sd_flowcurve_hb_data(const char *scene,
                                    const struct sd_flowcurve_result *res,
                                    double *rate, double *s, double *s_err,
                                    struct sd_error *err);

/**
 * Write the summary of a flow curve @p res made from @p p, the lines of
 * `softdisk flowcurve` on stdout (docs/flowcurve.md): the rate count,
 * beta and the threshold with their errors in the convention of
 * docs/fit.md (cov, cov*sqrt(chi2/dof), bootstrap or n/a), chi2/dof with
 * its p-value, the bootstrap count, the rms-speed exponent, and a
 * "warning ..." line after each number that cannot be trusted.
 */
void sd_flowcurve_print(FILE *fp, const struct sd_params *p,
                        const struct sd_flowcurve_result *res);

#endif
