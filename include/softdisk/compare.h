/**
 * @file compare.h
 * softdisk compare A B (docs/crossval.md): two results of softdisk, or of
 * another code written in its formats, side by side, quantity by quantity,
 * with a verdict.
 *
 * - Two state files (extended XYZ): the box side, the Lees–Edwards offset
 *   and every disk's radius and position, in file order; positions by the
 *   minimum-image distance, against tol_pos × L; the directions of SRF
 *   states against tol_rel (both or neither must have them). The strain
 *   is not compared (a state made from a LAMMPS dump knows only the
 *   offset).
 * - Two forces files (softdisk eval --forces: i,fx,fy): the largest
 *   |F_B - F_A| over the disks relative to the largest |F_A|, against
 *   tol_rel.
 * - Two run folders (their summary.txt), two summary.txt files, two
 *   ensemble folders (ensemble.csv, rows matched by size and rate) or two
 *   series.csv files (each column's mean and block-averaging error over
 *   its rows; the columns both hold, matched by name, the others listed
 *   in sd_compare_result.only; a column whose spread is rounding on both
 *   sides, SD_COMPARE_ROUNDING, compared exactly): per quantity the difference,
 * the joint standard error e = sqrt(e_A² + e_B²) and z = difference / e; the
 * quantity agrees when |z| <= z_max. A quantity the scene holds fixed (`fixed
 * 1` in a summary, whose spread is rounding) agrees when the relative
 *   difference is at most tol_rel (or the difference at most the sum of
 *   their spreads, for a target of 0). A quantity NaN in both (p/p0
 *   without a p0) agrees as "n/a". An error that is a lower bound (no
 *   blocking plateau) makes z an upper bound: it is flagged.
 */
#ifndef SOFTDISK_COMPARE_H
#define SOFTDISK_COMPARE_H

#include "softdisk/error.h"

#include <stddef.h>

/** The tolerances; sd_compare_defaults fills them. */
struct sd_compare_options {
    double z_max;   /**< largest |z| that agrees (3) */
    double tol_pos; /**< largest position difference, in units of L (1e-12) */
    double tol_rel; /**< largest relative difference of exact quantities
                         (1e-12) */
};

/** How a row was compared. */
enum sd_compare_kind {
    SD_COMPARE_STATISTICAL = 0, /**< z against z_max */
    SD_COMPARE_EXACT,           /**< relative difference against tol_rel */
    SD_COMPARE_CONFIG           /**< a configuration's largest difference */
};

/** One compared quantity. */
struct sd_compare_row {
    char name[96];             /**< its name (and the row key of a table) */
    enum sd_compare_kind kind; /**< how it was compared */
    double a, ea;              /**< A's value and error (0: none) */
    double b, eb;              /**< B's */
    double diff;               /**< b - a (CONFIG: the largest difference) */
    double z;  /**< diff / sqrt(ea² + eb²), or the relative difference, or
                    diff over its tolerance */
    int agree; /**< 1 if within the tolerance (or NaN in both: na) */
    int na;    /**< 1 if both values are NaN (undefined in both) */
    int lower; /**< 1 if an error was a lower bound (z an upper bound) */
};

/** A series column whose block error is at most this fraction of its
 * mean on both sides has a spread of rounding (a quantity the scene holds
 * fixed): it is compared exactly, against tol_rel. */
#define SD_COMPARE_ROUNDING 1e-12

/** The most rows one comparison holds. */
#define SD_COMPARE_MAX_ROWS 4096

/** What came out. */
struct sd_compare_result {
    const char *what; /**< "state files", "summaries", ... */
    size_t n;         /**< rows */
    struct sd_compare_row row[SD_COMPARE_MAX_ROWS];
    size_t disagree; /**< rows that do not agree */
    char only[1024]; /**< series: the columns only one side holds, not
                          compared ("A: x, y; B: z"), or empty */
};

/** The default tolerances (docs/crossval.md). */
void sd_compare_defaults(struct sd_compare_options *o);

/**
 * Compare @p a with @p b (paths of the same kind, see above).
 * @return SD_EINVAL naming both when they are of different kinds or
 *         cannot be matched (other N, other columns, other rows), or
 *         hold more than SD_COMPARE_MAX_ROWS quantities; errors of
 *         reading them
 */
enum sd_status sd_compare_paths(const char *a, const char *b,
                                const struct sd_compare_options *o,
                                struct sd_compare_result *r,
                                struct sd_error *err);

#endif
