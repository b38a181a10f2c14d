/**
 * @file par.h
 * Threads (OpenMP) that change no bit.
 *
 * Work is split into contiguous chunks, one per thread; every quantity that
 * crosses chunks is an integer sum (fixed point, physics.md §6) or a maximum,
 * both independent of how the work was split. So the results are the same
 * for any number of threads. Without OpenMP (built with OPENMP=) everything
 * runs in one thread.
 */
#ifndef SOFTDISK_PAR_H
#define SOFTDISK_PAR_H

#include <stddef.h>

#ifdef _OPENMP
#include <omp.h>
#endif

/** Most threads one reduction uses (more are not helpful on 2D pair work). */
#define SD_PAR_MAX_THREADS 64

/** Threads a parallel region will use: OMP_NUM_THREADS, capped. */
static inline int sd_par_threads(void)
{
#ifdef _OPENMP
    int t = omp_get_max_threads();
    return t < 1 ? 1 : (t > SD_PAR_MAX_THREADS ? SD_PAR_MAX_THREADS : t);
#else
    return 1;
#endif
}

/** This thread's number in the current region (0 outside one). */
static inline int sd_par_thread(void)
{
#ifdef _OPENMP
    return omp_get_thread_num();
#else
    return 0;
#endif
}

/** Threads in the current region (1 outside one). */
static inline int sd_par_team(void)
{
#ifdef _OPENMP
    return omp_get_num_threads();
#else
    return 1;
#endif
}

/**
 * Work items per thread below which a region uses fewer threads (default
 * 2048): threads then cost more than they save. Changes no result, so the
 * tests set it to 1 to run every parallel path on small systems.
 */
extern size_t sd_par_grain;

/** Threads for @p work items: sd_par_threads(), at most 1 + work / grain. */
int sd_par_threads_for(size_t work);

/** Chunk @p t of @p T of the range [0, n): [*lo, *hi). */
static inline void sd_par_chunk(size_t n, int t, int T, size_t *lo, size_t *hi)
{
    *lo = n / (size_t)T * (size_t)t +
          (n % (size_t)T < (size_t)t ? n % (size_t)T : (size_t)t);
    *hi = *lo + n / (size_t)T + ((size_t)t < n % (size_t)T ? 1u : 0u);
}

#endif
