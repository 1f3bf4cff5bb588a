/* TUM RGB-D trajectory files, read and written (tum.h). */
#if defined(__linux__) && !defined(_GNU_SOURCE) && !defined(_POSIX_C_SOURCE)
#define _POSIX_C_SOURCE 200112L /* posix_memalign under a strict -std=c17 */
#endif
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "tum.h"

void *qb_tum_alloc(size_t bytes)
{
#if defined(__linux__)
    const size_t huge = (size_t)2 << 20;
    void *p = NULL;
    if (bytes < huge) return malloc(bytes);
    if (posix_memalign(&p, huge, bytes)) return NULL;
#ifdef MADV_HUGEPAGE
    madvise(p, bytes / huge * huge, MADV_HUGEPAGE); /* advice only: failure is harmless */
#endif
    return p;
#else
    return malloc(bytes);
#endif
}

/*
 * A decimal number at *p (skipping spaces and tabs). Up to 19 significant digits are read
 * into an integer and scaled by one exact power of ten when both fit (a correctly rounded
 * result for the usual TUM fields); anything else goes to strtod. Returns 0 if no number.
 */
static int parse_num(const char **pp, double *out)
{
    static const double p10[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
                                 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    const char *p = *pp;
    while (*p == ' ' || *p == '\t') p++;
    const char *start = p;
    int neg = 0;
    if (*p == '-' || *p == '+') neg = *p++ == '-';
    uint64_t m = 0;
    int digits = 0, frac = 0, any = 0;
    while (*p >= '0' && *p <= '9') {
        if (digits < 19) m = m * 10 + (uint64_t)(*p - '0'), digits += m != 0;
        else frac--; /* dropped integer digits: let strtod handle it */
        p++, any = 1;
    }
    if (*p == '.') {
        p++;
        while (*p >= '0' && *p <= '9') {
            if (digits < 19) m = m * 10 + (uint64_t)(*p - '0'), digits += m != 0, frac++;
            p++, any = 1;
        }
    }
    if (!any) return 0;
    int fast = frac >= 0 && frac <= 22 && m <= (1ull << 53) && *p != 'e' && *p != 'E';
    if (fast) {
        double v = (double)m / p10[frac];
        *out = neg ? -v : v;
    } else {
        char *end;
        *out = strtod(start, &end);
        if (end == start) return 0;
        p = end;
    }
    if (*p && *p != ' ' && *p != '\t' && *p != '\n' && *p != '\r') return 0; /* junk */
    *pp = p;
    return 1;
}

void qb_tum_free(qb_tum *t)
{
    free(t->t), free(t->pos), free(t->q), free(t->line), free(t->stamp);
    memset(t, 0, sizeof *t);
}

/* err = the message, out freed; returns -1 (the parser's one way out) */
static int fail(qb_tum *out, char *err, size_t errlen, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int fail(qb_tum *out, char *err, size_t errlen, const char *fmt, ...)
{
    if (err && errlen) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err, errlen, fmt, ap);
        va_end(ap);
    }
    qb_tum_free(out);
    return -1;
}

int qb_tum_parse(char *data, size_t len, int poses, const char *path, qb_tum *out, char *err,
                 size_t errlen, qb_tum_warn_fn warn, qb_tum_progress_fn progress, void *user)
{
    memset(out, 0, sizeof *out);
    /* at most one entry a line: count the lines first (memchr is fast), allocate once */
    size_t cap = 1, lineno = 0;
    for (const char *c = data, *e = data + len; (c = memchr(c, '\n', (size_t)(e - c))); c++) cap++;
    if (cap > SIZE_MAX / (4 * sizeof(double))) return fail(out, err, errlen, "%s: out of memory", path);
    out->t = qb_tum_alloc(cap * sizeof(double));
    out->line = qb_tum_alloc(cap * sizeof(size_t));
    out->stamp = qb_tum_alloc(cap * sizeof(char *));
    if (poses) {
        out->pos = qb_tum_alloc(cap * 3 * sizeof(double));
        out->q = qb_tum_alloc(cap * 4 * sizeof(double));
    }
    if (!out->t || !out->line || !out->stamp || (poses && (!out->pos || !out->q)))
        return fail(out, err, errlen, "%s: out of memory", path);
    char *p = data, *end = data + len;
    while (p < end) {
        lineno++;
        char *eol = memchr(p, '\n', (size_t)(end - p));
        if (!eol) eol = end;
        if (progress && (lineno & 0xffff) == 0) progress(user, (size_t)(p - data), len);
        char *s = p;
        while (s < eol && (*s == ' ' || *s == '\t' || *s == '\r')) s++;
        if (s == eol || *s == '#') {
            p = eol + 1;
            continue;
        }
        char save = *eol;
        *eol = 0;
        const char *c = s;
        double v[8];
        int need = poses ? 8 : 1, got = 0;
        while (got < need && parse_num(&c, &v[got])) got++;
        if (got < need)
            return fail(out, err, errlen, "%s:%zu: malformed line: expected %s, found \"%.60s\"", path,
                        lineno, poses ? "'timestamp tx ty tz qx qy qz qw'" : "a timestamp", s);
        while (*c == ' ' || *c == '\t' || *c == '\r') c++;
        if (poses && *c)
            return fail(out, err, errlen, "%s:%zu: malformed line: unexpected \"%.40s\" after the 8 fields",
                        path, lineno, c);
        for (int k = 0; k < need; k++)
            if (!isfinite(v[k]))
                return fail(out, err, errlen, "%s:%zu: field %d is not a finite number", path, lineno, k + 1);
        size_t i = out->n;
        if (poses && i && !(v[0] > out->t[i - 1]))
            return fail(out, err, errlen, "%s:%zu: timestamp %.9f is not after the previous pose's %.9f (line %zu)",
                        path, lineno, v[0], out->t[i - 1], out->line[i - 1]);
        out->t[i] = v[0];
        out->line[i] = lineno;
        out->stamp[i] = s; /* NUL-terminated below */
        if (poses) {
            for (int k = 0; k < 3; k++) out->pos[3 * i + (size_t)k] = v[1 + k];
            /* |q| in double, then q / |q|: a float of each is the nearest to the true unit q */
            double nn = sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
            if (!(nn > 0)) return fail(out, err, errlen, "%s:%zu: zero quaternion", path, lineno);
            if (fabs(nn - 1) > 1e-3)
                return fail(out, err, errlen, "%s:%zu: quaternion norm %.6g is not 1 (within 1e-3)", path,
                            lineno, nn);
            if (fabs(nn - 1) > 1e-6 && warn && warn(user, path, lineno, nn))
                return fail(out, err, errlen, "%s:%zu: quaternion norm %.7g is not 1 (within 1e-6)", path,
                            lineno, nn);
            for (int k = 0; k < 4; k++) out->q[4 * i + (size_t)k] = v[4 + k]; /* as written */
        }
        out->n++;
        *eol = save;
        /* the timestamp token, terminated in place */
        char *te = s;
        while (te < eol && *te != ' ' && *te != '\t' && *te != '\r') te++;
        *te = 0;
        p = eol + 1;
    }
    if (progress) progress(user, len, len);
    return 0;
}

static char *put_u64(char *o, uint64_t v)
{
    char b[24];
    int n = 0;
    do b[n++] = (char)('0' + v % 10), v /= 10;
    while (v);
    while (n) *o++ = b[--n];
    return o;
}

/* Fixed notation from the digits of round(|v| 10^(8-e)), e = floor(log10 |v|), found by
 * comparisons with exact powers of ten (it runs a million times: no printf, no libm). */
char *qb_tum_put_num(char *o, double v)
{
    static const double p10[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12};
    double a = fabs(v);
    if (v == 0) {
        *o++ = '0';
        return o;
    }
    if (!(a >= 1e-4 && a < 1e9)) return o + sprintf(o, "%.9g", v);
    int e = 0; /* floor(log10(a)) */
    if (a >= 1) {
        while (e < 8 && a >= p10[e + 1]) e++;
    } else {
        e = -1;
        while (e > -4 && a * p10[-e] < 1) e--;
    }
    int dec = 8 - e;
    uint64_t scale = (uint64_t)p10[dec];
    uint64_t m = (uint64_t)(a * p10[dec] + 0.5);
    uint64_t ipart = m / scale, fpart = m % scale;
    if (v < 0) *o++ = '-';
    o = put_u64(o, ipart);
    if (fpart) {
        char f[16];
        for (int k = dec - 1; k >= 0; k--) f[k] = (char)('0' + fpart % 10), fpart /= 10;
        int len = dec;
        while (len > 0 && f[len - 1] == '0') len--;
        *o++ = '.';
        memcpy(o, f, (size_t)len);
        o += len;
    }
    return o;
}

/* printf's %.Nf is exact and strtod correctly rounded, so the first N that reads back is the
 * shortest such fixed form. Fixed only below 1e21 (at most 29 bytes; at 2^53 and above every
 * double is an integer, so 6 decimals read back); beyond, and for inf and nan, %.17g. */
char *qb_tum_put_time(char *o, double t)
{
    if (fabs(t) < 1e21) {
        for (int dec = 6; dec <= 9; dec++) {
            int n = snprintf(o, 32, "%.*f", dec, t);
            if (strtod(o, NULL) == t) return o + n;
        }
    }
    return o + snprintf(o, 32, "%.17g", t);
}
