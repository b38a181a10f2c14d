/**
 * @file reversal.h
 * Shear reversal (physics.md §9, the paper's Supplemental Material): after
 * steady shear at gdot the rate flips, gdot -> -gdot, at t_i; t_f is the first
 * time sigma reaches -sigma_bar, and t* = t_f - t_i (docs/reversal.md).
 *
 * The reversal steps are a function of the parameters alone, so a resumed
 * run recomputes the current sign from its step; the lifetimes are
 * measured from the rows of series.csv, so a resumed run writes the same.
 */
#ifndef SOFTDISK_REVERSAL_H
#define SOFTDISK_REVERSAL_H

#include "softdisk/error.h"

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

/** One reversal and its lifetime. */
struct sd_reversal {
    uint64_t step;    /**< n_k, the first step run at the flipped rate */
    double strain;    /**< accumulated strain n_k |gdot| dt at it, - */
    double t_i;       /**< n_k dt, t0 (input of sd_reversal_measure) */
    double sigma_bar; /**< mean sigma of the window before t_i, eps/r0^2 */
    size_t window;    /**< rows in that mean */
    double t_f;       /**< first time sigma reaches -sigma_bar, t0 */
    double t_star;    /**< t_f - t_i, t0 */
    int reached;      /**< 1 if -sigma_bar was reached before the next
                           reversal or the end; else t_f, t_star are 0 */
};

/**
 * The step of reversal k: the first step n whose accumulated strain
 * n |gdot| dt is >= k * every, where a target within 1e-9 (relative) of a
 * whole number of steps counts as that step (the rounding of run lengths,
 * so k * every = 0.5 at |gdot| dt = 1e-4 is step 5000, not 5001).
 * @param every strain between reversals (> 0)
 * @param gdot shear rate, 1/t0 (!= 0; only |gdot| is used)
 * @param dt time step, t0 (> 0)
 * @param k reversal number, >= 1
 * @return n_k, or UINT64_MAX if it exceeds 1e15 steps
 */
uint64_t sd_reversal_step(double every, double gdot, double dt, uint64_t k);

/**
 * The sign of the rate at step n relative to the parameter gdot:
 * (-1)^(number of k >= 1 with n_k <= n).
 * @return +1 or -1
 */
int sd_reversal_sign(double every, double gdot, double dt, uint64_t n);

/**
 * Lifetimes t* of the reversals @p rev[0..m) (t_i filled in, increasing)
 * from a stress series sigma(t) sampled at increasing times t[0..n).
 *
 * sigma_bar_k is the mean of sigma over the rows with
 * t_i,k - (t_i,k - t_i,k-1)/2 <= t < t_i,k, the second half of the
 * interval before the reversal (t_i,0 = @p t_start), which leaves the
 * response to the previous reversal out. With s = sign(sigma_bar_k), t_f
 * is the first time t >= t_i,k and before t_i,k+1 (or the series' end)
 * at which s sigma(t) <= -|sigma_bar_k|, found by linear interpolation
 * between the last row above and the first row at or below the target
 * (not earlier than t_i,k); t* = t_f - t_i,k.
 * @param[in,out] rev reversals: t_i in; sigma_bar, window, t_f, t_star,
 *                reached out
 * @return SD_EINVAL if t or t_i do not increase, if t_i,0 < t_start, or
 *         if a window holds no row (named by k)
 */
enum sd_status sd_reversal_measure(const double *t, const double *sigma,
                                   size_t n, double t_start,
                                   struct sd_reversal *rev, size_t m,
                                   struct sd_error *err);

/**
 * Write reversal.csv: a header with units, then one row per reversal:
 * index, step, accumulated strain, t_i, sigma_bar, t_f, t_star, reached
 * (t_f and t_star empty when not reached); doubles %.17g.
 */
void sd_reversal_write_csv(FILE *fp, const struct sd_reversal *rev, size_t m);

/**
 * Mean of t* over the reached reversals and its standard error
 * sqrt(sum (t* - mean)^2 / (R (R - 1))), treating the reversals as
 * independent.
 * @param[out] mean, stderr_ (0 when R < 2), reached R
 */
void sd_reversal_mean(const struct sd_reversal *rev, size_t m, double *mean,
                      double *stderr_, size_t *reached);

#endif
