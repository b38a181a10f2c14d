/* Fixed-point accumulators (physics.md §6). */
#include "softdisk/accum.h"

#include "softdisk/error.h"

#include <float.h>
#include <math.h>

int sd_accum_force_shift(double fmax)
{
    int e = 0;
    double m;
    SD_ASSERT(fmax > 0.0 && fmax <= DBL_MAX);
    /* fmax = m * 2^e with m in [0.5, 1); 2^e >= fmax. A power of two gives
     * m = 0.5, and then 2^(e-1) = fmax already bounds it. */
    m = frexp(fmax, &e);
    if (m == 0.5)
        e -= 1;
    return 52 - e;
}

void sd_accum_wide_zero(struct sd_accum_wide *a)
{
    a->hi = 0;
    a->lo = 0;
}

double sd_accum_wide_value(const struct sd_accum_wide *a, int shift)
{
    /* hi * 2^64 is exact in double for |hi| < 2^53 (always true here); the
     * low limb is split in two 32-bit halves so each converts exactly; the
     * three exact parts are summed from the largest (two roundings, the
     * first exact while the value is below about 2^23 after scaling), the
     * same operations every time. */
    double hi = ldexp((double)a->hi, 64 - shift);
    double mid = ldexp((double)(a->lo >> 32), 32 - shift);
    double low = ldexp((double)(a->lo & 0xffffffffu), -shift);
    return (hi + mid) + low;
}
