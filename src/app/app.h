/* The application layer of softdisk: what the library leaves to its
 * caller. It starts processes (gnuplot, the runs of a flow curve), waits
 * for them, sets their environment, parses argv and prints. Nothing here
 * is part of libsoftdisk (docs/architecture.md). */
#ifndef SOFTDISK_APP_H
#define SOFTDISK_APP_H

#include "softdisk/ensemble.h"
#include "softdisk/error.h"
#include "softdisk/flowcurve.h"
#include "softdisk/io.h"

#include <signal.h>
#include <stddef.h>
#include <stdio.h>

/**
 * Run gnuplot on the script of @p job (`gnuplot -e "suffix='.tmp'"
 * SCRIPT`), then put its PNGs in place (sd_io_plot_finish). A missing or
 * failing gnuplot is not an error: the data files stand, and a line on
 * @p log says so, naming job->who and job->kept and how to install
 * gnuplot. A job that is not ready does nothing.
 * @param[out] plotted 1 if the PNGs were written
 * @return SD_EIO if gnuplot cannot be started or a rename fails
 */
enum sd_status app_gnuplot(const struct sd_io_plot *job, FILE *log,
                           int *plotted, struct sd_error *err);

/** Seconds on the monotonic clock. */
double app_now(void);

/** The online CPUs (at least 1). */
size_t app_cores(void);

/**
 * Tasks 0..n-1 of some plan, each done in a process of its own with one
 * OpenMP thread by work(ctx, i, err), at most `jobs` at a time (0: the
 * online CPUs), in index order. started and ended (either may be NULL)
 * are called in this process as each task starts and ends (status SD_OK,
 * SD_CONTINUE when it stopped on a signal, or its failure with the
 * message). A stop request (*stop) makes the running ones checkpoint and
 * stop (SIGTERM). With keep_going a failure does not stop the others.
 */
struct app_pool {
    size_t jobs;
    int keep_going;
    volatile sig_atomic_t *stop;
    FILE *log;
    void *ctx;
    enum sd_status (*work)(void *ctx, size_t i, struct sd_error *err);
    void (*started)(void *ctx, size_t i);
    void (*ended)(void *ctx, size_t i, enum sd_status st, const char *msg,
                  double seconds);
};

/**
 * Run tasks [first, last) of @p pool.
 * @return SD_CONTINUE when stopped (resumable); without keep_going the
 *         first failure's status and message; SD_EIO if a process cannot
 *         be started or waited for
 */
enum sd_status app_pool_run(const struct app_pool *pool, size_t first,
                            size_t last, struct sd_error *err);

/** softdisk ensemble (src/app/cmd_ensemble.c). */
int app_cmd_ensemble(int argc, char **argv);

/** The usage text of softdisk ensemble. */
extern const char *const app_usage_ensemble;

/**
 * The jobs of a flow curve's plan (the packing, then each rate's run),
 * each in a process of its own with one OpenMP thread, at most ctl->jobs
 * (0: the online CPUs) at a time, with a line on ctl->log as each starts
 * and ends. A stop request (*ctl->stop) makes the running ones
 * checkpoint and stop.
 * @return SD_CONTINUE when stopped (resumable); the first failure, named
 *         by its folder; SD_EIO if a process cannot be started
 */
enum sd_status app_flowcurve_jobs(const struct sd_flowcurve_plan *plan,
                                  const struct sd_params *p,
                                  const struct sd_flowcurve_control *ctl,
                                  struct sd_error *err);

#endif
