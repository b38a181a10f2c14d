/* The application layer of softdisk: what the library leaves to its
 * caller. It starts processes (gnuplot, the runs of a flow curve), waits
 * for them, sets their environment, parses argv and prints. Nothing here
 * is part of libsoftdisk (docs/architecture.md). */
#ifndef SOFTDISK_APP_H
#define SOFTDISK_APP_H

#include "softdisk/error.h"
#include "softdisk/flowcurve.h"
#include "softdisk/io.h"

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
