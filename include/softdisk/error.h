/**
 * @file error.h
 * Reported errors and asserts: the two kinds of failure (STYLE §4).
 *
 * A reported error is caused by input or by the physics going wrong; the
 * function returns an `enum sd_status` and fills a `struct sd_error` owned by
 * the caller. An assert is a broken invariant that only a bug can cause; it is
 * always compiled in and aborts (under UNIT_TESTING it goes to cmocka's
 * mock_assert so tests can expect it).
 */
#ifndef SOFTDISK_ERROR_H
#define SOFTDISK_ERROR_H

#include <stddef.h>

/** Status of a library call. SD_OK is zero; every other value is a failure. */
enum sd_status {
    SD_CONTINUE = -2, /**< an iteration has not converged yet (not an error) */
    SD_OK = 0,        /**< success */
    SD_EINVAL = 1,    /**< a bad value given by the caller or a file */
    SD_EFORMAT = 2,   /**< a malformed or truncated file */
    SD_EIO = 3,       /**< the operating system refused a read or write */
    SD_ENOMEM = 4,    /**< an allocation failed */
    SD_EBOX = 5,      /**< the box is too small for the cut-off */
    SD_ECOINCIDENT = 6, /**< two disk centres coincide: r_ij = 0 */
    SD_EBOUND = 7,     /**< a fixed-point accumulator bound would be exceeded */
    SD_ENONFINITE = 8, /**< a non-finite value appeared */
    SD_EMAXITER = 9    /**< an iteration limit was reached */
};

/**
 * Room for a path, a file or folder name with its NUL, in bytes: every
 * path buffer of softdisk has this size, and a longer path is refused
 * where it is made.
 */
#define SD_PATH_MAX 4200

/** Room for a path joined with a name inside it (DIR/NAME). */
#define SD_PATH_JOIN_MAX (SD_PATH_MAX + 400)

/** Length of the message buffer in struct sd_error, including the NUL. */
#define SD_ERROR_MSG_LEN 640

/** One reported error: code, message, and the source place that raised it. */
struct sd_error {
    enum sd_status code;        /**< SD_OK when no error is held */
    char msg[SD_ERROR_MSG_LEN]; /**< one line, no trailing newline */
    const char *file;           /**< source file that raised it */
    int line;                   /**< source line that raised it */
};

/**
 * Fill @p err with a formatted message and return @p code.
 * @param[out] err may be NULL, then nothing is stored
 * @return code, so that `return sd_error_set(...)` reads naturally
 */
enum sd_status sd_error_set(struct sd_error *err, enum sd_status code,
                            const char *file, int line, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 5, 6)))
#endif
    ;

/**
 * Put context in front of the message already held in @p err
 * ("context: old message"); the CLASS chain of errors on the way up.
 * @return err->code (or SD_OK if err is NULL)
 */
enum sd_status sd_error_prefix(struct sd_error *err, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/** Reset @p err to "no error". */
void sd_error_clear(struct sd_error *err);

/** A short fixed name of a status code, e.g. "invalid value". */
const char *sd_error_name(enum sd_status code);

/**
 * Print "softdisk: assertion failed: EXPR (FILE:LINE)" to stderr and abort.
 * Called by SD_ASSERT; never returns. The attribute says so to the compiler
 * and to clang's static analyzer (make lint), which then know that the code
 * after an SD_ASSERT runs only where its condition holds (C99 has no
 * _Noreturn).
 */
void sd_error_abort(const char *expr, const char *file, int line)
#if defined(__GNUC__)
    __attribute__((noreturn))
#endif
    ;

/**
 * Compute a*b + c as a product rounded to double followed by a sum. Built
 * with the library's flags; if the compiler fused it into one fma, the result
 * differs from the two-step value for suitable inputs (STYLE §5 probe).
 */
double sd_error_fp_contract_probe(double a, double b, double c);

#ifdef __clang_analyzer__
/* clang's static analyzer (make lint) reads one source file at a time and
 * cannot see that sd_error_set returns its code. This model of the call
 * says so, so that after `st = sd_error_set(err, SD_ENOMEM, ...)` it knows
 * st != SD_OK. Compilers never see it; error.c, which defines the
 * function, undefines it. */
#define sd_error_set(err, code, ...)                                           \
    ((void)(sd_error_set)((err), (code), __VA_ARGS__), (code))
#endif

/** The single control-flow macro: set the error and return its code. */
#define SD_RETURN_ERROR(err, code, ...)                                        \
    return sd_error_set((err), (code), __FILE__, __LINE__, __VA_ARGS__)

#ifdef UNIT_TESTING
void mock_assert(const int result, const char *const expression,
                 const char *const file, const int line);
#define SD_ASSERT(expr)                                                        \
    mock_assert((int)((expr) != 0), #expr, __FILE__, __LINE__)
#else
#define SD_ASSERT(expr)                                                        \
    ((expr) ? (void)0 : sd_error_abort(#expr, __FILE__, __LINE__))
#endif

#endif
