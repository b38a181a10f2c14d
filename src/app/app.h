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

/* Exit status of a command line that cannot run (bad arguments). compare
 * also gives it for a result it cannot read, as diff(1) and cmp(1) do, so
 * that 1 always means "ran and disagrees". */
#define EXIT_USAGE 2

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

/** softdisk compare (cmd_compare.c), and its usage text. */
int app_cmd_compare(int argc, char **argv);
extern const char *const app_usage_compare;

/** softdisk export-lammps and import-lammps (cmd_lammps.c), and their
 * usage texts. */
int app_cmd_export_lammps(int argc, char **argv);
int app_cmd_import_lammps(int argc, char **argv);
extern const char *const app_usage_export_lammps;
extern const char *const app_usage_import_lammps;

/** softdisk verify (cmd_verify.c), and its usage text. */
int app_cmd_verify(int argc, char **argv);
extern const char *const app_usage_verify;

/** softdisk render (cmd_render.c). */
int app_cmd_render(int argc, char **argv);

/** Its usage text. */
extern const char *const app_usage_render;

/** softdisk animate (cmd_render.c), and its usage text. */
int app_cmd_animate(int argc, char **argv);
extern const char *const app_usage_animate;

/** The usage text of softdisk ensemble. */
extern const char *const app_usage_ensemble;

/** The command line of softdisk ensemble: the file, then key=value words
 * and the flags. */
struct app_ensemble_args {
    const char *file; /**< the parameter file */
    size_t jobs;      /**< --jobs J (0: not given) */
    size_t ranks;     /**< --ranks K (0: not given) */
    int force;        /**< --force */
    int quiet;        /**< --quiet */
    int dry;          /**< --dry-run */
};

/**
 * Read softdisk ensemble's command line into @p p (the parameter file,
 * then key=value words) and @p a (the flags), and validate @p p. A bad
 * word is named on stderr.
 * @return the exit status: EXIT_SUCCESS, 1 (the file cannot be read) or
 *         2 (bad usage or parameters)
 */
int app_ensemble_args(int argc, char **argv, struct sd_params *p,
                      struct app_ensemble_args *a);

/** The control of an ensemble run from its flags: messages on stderr,
 * the stop flag that app_ensemble_catch_signals sets. */
void app_ensemble_control(const struct app_ensemble_args *a,
                          struct sd_ensemble_control *ctl);

/** From now on signal @p sig (SIGINT, SIGTERM) sets the stop flag of
 * app_ensemble_control: the running members checkpoint and stop. */
void app_ensemble_catch_signal(int sig);

/** The line on ctl->log (verbose only) as task @p i starts; @p who is
 * appended (it names the rank under MPI; "" for none). */
void app_ensemble_started(const struct sd_ensemble_plan *plan,
                          const struct sd_ensemble_control *ctl, size_t i,
                          const char *who);

/**
 * Task @p i ended with @p st: a failure's @p msg is kept in why[i]
 * (allocated; left NULL without memory) and named on ctl->log; a success
 * is (verbose only), with its @p seconds. @p who as for
 * app_ensemble_started.
 */
void app_ensemble_ended(const struct sd_ensemble_plan *plan,
                        const struct sd_ensemble_control *ctl, size_t i,
                        enum sd_status st, const char *msg, double seconds,
                        char **why, const char *who);

/**
 * softdisk ensemble --dry-run: the tasks with their cost from a measured
 * speed, the total core-hours and the wall time on @p ranks processes or
 * ranks, on stdout.
 * @return the exit status (1 if the speed cannot be measured)
 */
int app_ensemble_dry_run(const struct sd_params *p,
                         const struct sd_ensemble_plan *plan, size_t ranks);

/**
 * Do task @p i of @p plan here: a member whose curve's packing failed
 * (why[j] of that packing's task j) fails with the packing's reason;
 * anything else is sd_ensemble_task_do.
 * @return as sd_ensemble_task_do; SD_EIO for a member without packing
 */
enum sd_status app_ensemble_task(const struct sd_ensemble_plan *plan,
                                 const struct sd_ensemble_control *ctl,
                                 char *const *why, size_t i,
                                 struct sd_error *err);

/**
 * After an ensemble's tasks, whoever ran them: @p st is SD_OK (reduce
 * with the failures' messages @p why, per task, may hold NULLs; plot
 * with gnuplot, a line on ctl->log if it cannot), or SD_CONTINUE
 * (stopped by a signal: say so), or a failure that stopped the tasks
 * (@p err says which). Prints the reductions on stdout and any error on
 * stderr.
 * @return the exit status: 0, 1 (a failure; members failed), 3 (stopped)
 */
int app_ensemble_report(const struct sd_params *p,
                        const struct sd_ensemble_plan *plan,
                        const struct sd_ensemble_control *ctl,
                        enum sd_status st, const char *const *why,
                        struct sd_error *err);

/**
 * softdisk ensemble under MPI (src/app/mpi_ensemble.c, built into
 * softdisk-mpi only): every rank of MPI_COMM_WORLD plans the same
 * ensemble and takes tasks from a counter on rank 0 until none is left;
 * rank 0 reduces and prints what app_cmd_ensemble prints.
 * @return the exit status, the same on every rank
 */
int app_mpi_ensemble(int argc, char **argv);

/** The usage text of softdisk ensemble under MPI. */
extern const char *const app_usage_ensemble_mpi;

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
