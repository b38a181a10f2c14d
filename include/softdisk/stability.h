/**
 * @file stability.h
 * Step-size stability (physics.md §8): explicit Euler and Heun on
 * dr/dt = -D grad U are stable while dt D lambda_max < 2, with lambda_max
 * the largest eigenvalue of the Hessian of U. lambda_max comes from
 * Lanczos iteration on Hessian-vector products built from the contacts.
 *
 * Per contact, with n = r_ij/r and u = v_i - v_j, the pair Hessian acts as
 *   H u = U''(r) (n.u) n + (U'(r)/r) (u - (n.u) n),
 * U''(r) = 1/d^2 (harmonic), (3/2) sqrt(x)/d^2 (Hertzian); U'(r) = -|f|.
 */
#ifndef SOFTDISK_STABILITY_H
#define SOFTDISK_STABILITY_H

#include "softdisk/cells.h"
#include "softdisk/error.h"
#include "softdisk/state.h"

/** Result of the estimate. */
struct sd_stability {
    double lambda_max; /**< largest Hessian eigenvalue, eps/r0^2 */
    size_t iterations; /**< Lanczos steps (Hessian-vector products) used */
    double margin;     /**< dt lambda_max / 2: stable below 1 */
};

/**
 * Estimate lambda_max by Lanczos iteration from a fixed start vector (at
 * most @p max_iter steps; it stops when the largest Ritz value changes by
 * less than 1e-10 of itself in a step, after at least 10 steps, or on an
 * invariant subspace) and the margin dt lambda_max / 2. The estimate is
 * the largest eigenvalue of the Lanczos tridiagonal matrix (bisection on
 * its Sturm sequence): a lower bound on lambda_max, whatever negative
 * eigenvalues the Hessian has (docs/integrate.md gives its measured
 * accuracy against a dense eigensolver).
 * @param[in] pairs a list containing every contact
 */
enum sd_status sd_stability_estimate(const struct sd_state *s,
                                     const struct sd_pairs *pairs, double dt,
                                     size_t max_iter, struct sd_stability *out,
                                     struct sd_error *err);

/**
 * One Hessian-vector product w = H v (2N components, x then y per disk).
 * Exposed for tests.
 */
void sd_stability_hessian_apply(const struct sd_state *s,
                                const struct sd_pairs *pairs, const double *vx,
                                const double *vy, double *wx, double *wy);

#endif
