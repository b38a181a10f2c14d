/**
 * @file ensemble_sweep.h
 * `softdisk ensemble` with member = fc-sweep (docs/ensemble.md, "f_c over
 * packings"): each (N, seed) member is one fc-sweep (sweep.h) of one size
 * and one seed into OUT/n-N/seed-S, with its exact result in
 * OUT/n-N/seed-S/case.txt (sd_ensemble_sweep_case_write), the mark of a
 * finished member. The reductions read only those files: OUT/summary.txt is the
 * summary.txt of `softdisk fc-sweep` with the same ns and seeds (the same
 * bytes when every member finished), ensemble.csv holds f_c, f_c/p0 and p0
 * per N over the seeds, members.csv every member's, fit.txt the f_c(N)
 * fit f_inf + a N^-b with a bootstrap that resamples seeds within each
 * size, and ensemble.gp draws f_c against N.
 *
 * A member has no checkpoint: one stopped or killed is run again from
 * its start by the next command (its packing and its f values are those
 * of the first time, so the result is the same bytes).
 */
#ifndef SOFTDISK_ENSEMBLE_SWEEP_H
#define SOFTDISK_ENSEMBLE_SWEEP_H

#include "softdisk/ensemble.h"

/** A finished member's case file, inside its folder. */
#define SD_ENSEMBLE_SWEEP_CASE "case.txt"

/**
 * Refuse what no member of an fc-sweep ensemble could run, before any
 * work: sd_sweep_check (scene, stop_speed, time, df, f_start), the time
 * limits, more than SD_SWEEP_MAX members. @p plan has its lists parsed.
 * @return SD_EINVAL naming the key
 */
enum sd_status sd_ensemble_sweep_check(const struct sd_params *p,
                                       const struct sd_ensemble_plan *plan,
                                       struct sd_error *err);

/**
 * The tasks of an fc-sweep ensemble (plan->sweep set, lists parsed,
 * sd_ensemble_sweep_check passed), into @p plan: one folder and parameter set
 * per (N, seed); a task per member without a case file (every member with
 * ctl->force), costed as N times the steps of one relaxation at the first time
 * limit (a sweep makes many; their number is known only after). Unsorted.
 * @return SD_EINVAL for too long a path; SD_EIO; SD_ENOMEM
 */
enum sd_status sd_ensemble_sweep_plan(const struct sd_params *p,
                                      const struct sd_ensemble_control *ctl,
                                      struct sd_ensemble_plan *plan,
                                      struct sd_error *err);

/**
 * A member's case file: a first line with the key of its parameters @p q
 * (a hash of the keys its runs and its sweep read), then
 * sd_sweep_case_write. A case file whose key is not that of the plan's
 * parameters is not a finished member.
 */
void sd_ensemble_sweep_case_write(FILE *fp, const struct sd_params *q,
                                  const struct sd_sweep_case *c);

/**
 * Run member task @p i: its sweep (sd_sweep_run, replacing what a stopped
 * run left), then its case file, atomically.
 * @return SD_CONTINUE if stopped on ctl->stop; the sweep's error
 */
enum sd_status sd_ensemble_sweep_task_do(const struct sd_ensemble_plan *plan,
                                         size_t i,
                                         const struct sd_ensemble_control *ctl,
                                         struct sd_error *err);

/**
 * The reductions (see the file comment) from the members' case files;
 * members without one go to failures.txt with @p why[k] of their task k
 * when given. Fills res->sweep and res->fc_boot.
 * @return SD_EIO; SD_EFORMAT for a damaged case file
 */
enum sd_status sd_ensemble_sweep_finish(const struct sd_params *p,
                                        const struct sd_ensemble_plan *plan,
                                        const char *const *why,
                                        struct sd_ensemble_result *res,
                                        struct sd_error *err);

/**
 * The lines of `softdisk ensemble` after the reductions of an fc-sweep
 * ensemble: members used and failed, f_c per N over the seeds (with its
 * standing: converged, lower bound, or no mean), the f_c(N) fit with
 * covariance and bootstrap errors, or why there is none.
 */
void sd_ensemble_sweep_print(FILE *fp, const struct sd_params *p,
                             const struct sd_ensemble_plan *plan,
                             const struct sd_ensemble_result *res);

#endif
