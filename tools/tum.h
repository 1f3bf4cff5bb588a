/*
 * TUM RGB-D trajectory files: one pose a line,
 *     timestamp tx ty tz qx qy qz qw        ('#' comments and blank lines skipped)
 * read and written by qbatch-traj and by the Python binding (python/), so both agree on the
 * format to the byte. Timestamps and positions stay in double (stamps are Unix times, ~1.3e9 s
 * with microseconds); quaternions are scalar-last and kept as written (their norms checked),
 * so that a file read and written again is the same file.
 */
#ifndef QBATCH_TOOLS_TUM_H
#define QBATCH_TOOLS_TUM_H

#include <stddef.h>

typedef struct {
    size_t n;
    double *t;     /* n timestamps (strictly increasing for poses) */
    double *pos;   /* 3n, x y z interleaved (poses only, else NULL) */
    double *q;     /* 4n, x y z w interleaved, as written: | |q| - 1 | <= 1e-3 (poses only) */
    size_t *line;  /* n line numbers, 1-based */
    char **stamp;  /* n: the timestamp's text, NUL-terminated inside the parsed buffer */
} qb_tum;

/* Called once per accepted quaternion whose norm is off 1 by more than 1e-6 (and at most
 * 1e-3: qbatch-traj warns that it normalises it); return non-zero to stop parsing
 * (qb_tum_parse then fails with err set). */
typedef int (*qb_tum_warn_fn)(void *user, const char *path, size_t line, double norm);
/* Called now and then while parsing: bytes done of the buffer's total. */
typedef void (*qb_tum_progress_fn)(void *user, size_t done, size_t total);

/*
 * Parses data[0, len) (data[len] must be 0; the buffer is modified: each stamp's text is
 * NUL-terminated in place, so out->stamp points into it). poses != 0: lines of exactly the 8
 * pose fields, finite, timestamps strictly increasing, quaternion norms within 1e-3 of 1;
 * poses == 0: lines whose first field is a finite timestamp (the rest ignored). Returns 0, or
 * -1 with a message "PATH:LINE: ..." in err (and out freed); warn and progress may be NULL.
 */
int qb_tum_parse(char *data, size_t len, int poses, const char *path, qb_tum *out, char *err,
                 size_t errlen, qb_tum_warn_fn warn, qb_tum_progress_fn progress, void *user);
void qb_tum_free(qb_tum *t);

/* Large arrays: 2 MiB-aligned, with transparent huge pages asked for (Debian's default THP
 * mode is madvise): in a VM the 4 KiB page faults of a million poses' arrays cost as much as
 * the parsing itself. Elsewhere plain malloc. Freed with free(). */
void *qb_tum_alloc(size_t bytes);

/* Writes v with 9 significant digits (what a float holds) in fixed notation for
 * 1e-4 <= |v| < 1e9, trailing zeros dropped, else %.9g; returns the end. At most 24 bytes. */
char *qb_tum_put_num(char *o, double v);
/* Writes a timestamp with the fewest decimals, at least 6 and at most 9, that read back as
 * the same double, else %.17g; returns the end. At most 32 bytes. */
char *qb_tum_put_time(char *o, double t);

#endif /* QBATCH_TOOLS_TUM_H */
