/* Shear reversal: the steps of the flips and the lifetimes t*
 * (docs/reversal.md). */
#include "softdisk/reversal.h"

#include <math.h>

/* Reversals beyond this many steps are never reached (runs are shorter). */
#define MAX_STEPS 1e15

uint64_t sd_reversal_step(double every, double gdot, double dt, uint64_t k)
{
    double q, r;
    SD_ASSERT(every > 0.0 && gdot != 0.0 && dt > 0.0 && k >= 1);
    /* n_k = ceil(k every / (|gdot| dt)), a near-whole quotient rounded. */
    q = ((double)k * every) / (fabs(gdot) * dt);
    if (!(q <= MAX_STEPS))
        return UINT64_MAX;
    r = floor(q + 0.5);
    if (fabs(q - r) <= 1e-9 * (q > 1.0 ? q : 1.0))
        return (uint64_t)r;
    return (uint64_t)ceil(q);
}

int sd_reversal_sign(double every, double gdot, double dt, uint64_t n)
{
    int sign = 1;
    uint64_t k, nk, prev = 0;
    for (k = 1;; k++) {
        nk = sd_reversal_step(every, gdot, dt, k);
        if (nk > n)
            break;
        /* Validated parameters put at least one step between reversals. */
        SD_ASSERT(k == 1 || nk > prev);
        prev = nk;
        sign = -sign;
    }
    return sign;
}

enum sd_status sd_reversal_measure(const double *t, const double *sigma,
                                   size_t n, double t_start,
                                   struct sd_reversal *rev, size_t m,
                                   struct sd_error *err)
{
    size_t j, k;
    SD_ASSERT(m == 0 || rev != NULL);
    SD_ASSERT(n == 0 || (t != NULL && sigma != NULL));
    for (j = 1; j < n; j++)
        if (!(t[j] > t[j - 1]))
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "reversal: sample times do not increase at row "
                            "%zu (%.17g after %.17g)",
                            j, t[j], t[j - 1]);
    for (k = 0; k < m; k++) {
        const double prev = k == 0 ? t_start : rev[k - 1].t_i;
        const double t_i = rev[k].t_i;
        const double t_next = k + 1 < m ? rev[k + 1].t_i : HUGE_VAL;
        const double lo = t_i - 0.5 * (t_i - prev);
        double sum = 0.0, s, target, u_prev = 0.0, t_prev = 0.0;
        size_t w = 0;
        int have_prev = 0;
        if (!(t_i > prev))
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "reversal %zu: t_i = %.17g is not after %.17g",
                            k + 1, t_i, prev);
        /* sigma_bar: the second half of the interval before t_i. */
        for (j = 0; j < n && t[j] < t_i; j++)
            if (t[j] >= lo) {
                sum += sigma[j];
                w++;
            }
        if (w == 0)
            SD_RETURN_ERROR(err, SD_EINVAL,
                            "reversal %zu: no sample in [%.17g, %.17g) for "
                            "the mean stress before t_i = %.17g",
                            k + 1, lo, t_i, t_i);
        rev[k].sigma_bar = sum / (double)w;
        rev[k].window = w;
        rev[k].reached = 0;
        rev[k].t_f = 0.0;
        rev[k].t_star = 0.0;
        if (rev[k].sigma_bar == 0.0)
            continue;
        /* u = s sigma + |sigma_bar| is > 0 before the crossing and <= 0
         * at it; t_f interpolates u linearly to 0. */
        s = rev[k].sigma_bar > 0.0 ? 1.0 : -1.0;
        target = fabs(rev[k].sigma_bar);
        for (j = 0; j < n && t[j] < t_next; j++) {
            const double u = s * sigma[j] + target;
            if (t[j] >= t_i && u <= 0.0) {
                double tf = t[j];
                if (have_prev && u_prev > 0.0)
                    tf = t_prev + (t[j] - t_prev) * u_prev / (u_prev - u);
                if (tf < t_i)
                    tf = t_i;
                SD_ASSERT(tf <= t[j]);
                rev[k].t_f = tf;
                rev[k].t_star = tf - t_i;
                rev[k].reached = 1;
                break;
            }
            u_prev = u;
            t_prev = t[j];
            have_prev = 1;
        }
    }
    return SD_OK;
}

void sd_reversal_write_csv(FILE *fp, const struct sd_reversal *rev, size_t m)
{
    size_t k;
    fputs("index,step,strain_at_reversal,t_i[t0],sigma_bar[eps/r0^2],"
          "window_rows,t_f[t0],t_star[t0],reached\n",
          fp);
    for (k = 0; k < m; k++) {
        SD_ASSERT(isfinite(rev[k].sigma_bar) && isfinite(rev[k].t_i));
        fprintf(fp, "%zu,%llu,%.17g,%.17g,%.17g,%zu,", k + 1,
                (unsigned long long)rev[k].step, rev[k].strain, rev[k].t_i,
                rev[k].sigma_bar, rev[k].window);
        if (rev[k].reached)
            fprintf(fp, "%.17g,%.17g,1\n", rev[k].t_f, rev[k].t_star);
        else
            fputs(",,0\n", fp);
    }
}

void sd_reversal_mean(const struct sd_reversal *rev, size_t m, double *mean,
                      double *stderr_, size_t *reached)
{
    double sum = 0.0, ss = 0.0;
    size_t k, r = 0;
    for (k = 0; k < m; k++)
        if (rev[k].reached) {
            sum += rev[k].t_star;
            r++;
        }
    *mean = r > 0 ? sum / (double)r : 0.0;
    for (k = 0; k < m; k++)
        if (rev[k].reached)
            ss += (rev[k].t_star - *mean) * (rev[k].t_star - *mean);
    *stderr_ = r > 1 ? sqrt(ss / ((double)r * (double)(r - 1))) : 0.0;
    *reached = r;
}
