/*
 * qbatch-traj: resamples a camera trajectory in the TUM RGB-D format
 *     timestamp tx ty tz qx qy qz qw        (one pose a line, '#' comments, scalar-last)
 * at the timestamps of a second file or at a fixed rate, with slerp (or nlerp) for the
 * rotations and linear interpolation for the positions, or qbatch's C1 spline for both, and
 * writes the same format.
 *
 * Timestamps stay in double (TUM stamps are Unix times: ~1.3e9 s with microseconds, more than
 * a float holds); the segment of each query is found here (a walk for increasing queries, a
 * binary search otherwise), the fraction is computed in double, and the rotations go through
 * qbatch's batch qb_slerp / qb_nlerp on SoA arrays (the spline: a one-track clip with float
 * times relative to the first pose, qb_track_sample). Errors name the file and line and exit
 * with status 2; the output goes through tools/outfile.h: a regular file is replaced only by
 * a complete, synced one, a device or FIFO is written in place with every write checked.
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/mman.h>
#include <sys/stat.h>

#include "qbatch/qbatch_anim.h"
#include <unistd.h>

#include "qbatch/qbatch.h"
#include "outfile.h"

#define EXIT_DATA 2

static const char *usage_text =
    "usage: qbatch-traj [options] INPUT (--at TIMES | --rate HZ) -o OUTPUT\n"
    "\n"
    "Resamples the TUM RGB-D trajectory INPUT ('timestamp tx ty tz qx qy qz qw' lines,\n"
    "'#' comments, scalar-last quaternions) and writes OUTPUT in the same format.\n"
    "\n"
    "  --at FILE        sample at the timestamps of FILE (first column of each line; a TUM\n"
    "                   trajectory or a list of times; any order)\n"
    "  --rate HZ        sample from the first pose at HZ poses per second, up to the last\n"
    "  -o, --output F   output file ('-': standard output)\n"
    "  --interp MODE    slerp (default) or nlerp for the rotations, positions linear; or\n"
    "                   spline: qbatch's C1 cubic through the poses (QB_INTERP_SPLINE) for\n"
    "                   both, with times taken relative to the first pose in float (a\n"
    "                   resolution of 2^-24 of the span: 6 us over 100 s)\n"
    "  --clamp          query times outside the trajectory take its first or last pose\n"
    "                   (without it they are an error)\n"
    "  --backend NAME   qbatch backend (auto, scalar, sse41, avx2, avx512)\n"
    "  --progress, --no-progress\n"
    "                   force or suppress the progress bar (default: on a terminal, for\n"
    "                   files of more than 200000 lines)\n"
    "  -h, --help       this text\n"
    "  --version        the version, then exit\n"
    "\n"
    "Quaternions within 1e-3 of unit length are normalised with a warning; others, zero or\n"
    "non-finite ones, malformed lines, non-increasing timestamps and (without --clamp) query\n"
    "times outside the trajectory are errors reported as FILE:LINE: message. Exit status: 0 on\n"
    "success, 2 on any error (no output file is left behind).\n";

/* ---- the output (tools/outfile.h), removed on failure ---- */
static qb_outfile g_out;

static void cleanup(void) { qb_outfile_abort(&g_out); }

static void die(const char *fmt, ...) __attribute__((format(printf, 1, 2), noreturn));
static void die(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("qbatch-traj: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    cleanup();
    exit(EXIT_DATA);
}

static void on_signal(int sig)
{
    if (g_out.tmp[0]) unlink(g_out.tmp);
    signal(sig, SIG_DFL);
    raise(sig);
}

/* ---- progress bar ---- */
static int g_progress;

static void progress(const char *stage, size_t done, size_t total)
{
    static int last = -1;
    static const char *last_stage;
    if (!g_progress || total == 0) return;
    int pct = (int)(100.0 * (double)done / (double)total);
    if (pct == last && stage == last_stage) return;
    last = pct, last_stage = stage;
    char bar[41];
    int fill = pct * 40 / 100;
    for (int i = 0; i < 40; i++) bar[i] = i < fill ? '#' : '.';
    bar[40] = 0;
    fprintf(stderr, "\r%-10s [%s] %3d%%", stage, bar, pct);
    if (done >= total) fputc('\n', stderr);
    fflush(stderr);
}

/* ---- reading ---- */
/* Large arrays: 2 MiB-aligned, with transparent huge pages asked for (Debian's default THP
 * mode is madvise). A million-pose file touches ~350 MB of arrays, and in a VM the 4 KiB page
 * faults of that cost as much as the parsing itself. Freed with free(). */
static void *big_alloc(size_t bytes)
{
    const size_t huge = (size_t)2 << 20;
    void *p = NULL;
    if (bytes < huge) return malloc(bytes);
    if (posix_memalign(&p, huge, bytes)) return NULL;
#ifdef MADV_HUGEPAGE
    madvise(p, bytes / huge * huge, MADV_HUGEPAGE); /* advice only: failure is harmless */
#endif
    return p;
}

typedef struct {
    char *data;
    size_t len;
} file_buf;

static file_buf slurp(const char *path)
{
    FILE *f = strcmp(path, "-") ? fopen(path, "rb") : stdin;
    if (!f) die("%s: %s", path, strerror(errno));
    file_buf b = {NULL, 0};
    size_t cap = 1 << 20;
    struct stat sb;
    if (fstat(fileno(f), &sb) == 0 && S_ISREG(sb.st_mode) && (size_t)sb.st_size + 1 > cap)
        cap = (size_t)sb.st_size + 1; /* one read of a regular file */
    b.data = big_alloc(cap + 1);
    for (;;) {
        if (!b.data) die("%s: out of memory", path);
        size_t r = fread(b.data + b.len, 1, cap - b.len, f);
        b.len += r;
        if (b.len < cap) break;
        cap *= 2;
        b.data = realloc(b.data, cap + 1);
    }
    if (ferror(f)) die("%s: read error: %s", path, strerror(errno));
    if (f != stdin) fclose(f);
    b.data[b.len] = 0;
    return b;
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

typedef struct {
    size_t n;
    double *t;
    double *pos;   /* 3n */
    float *q[4];   /* SoA */
    size_t *line;  /* line numbers */
    char **stamp;  /* the timestamp's text (for --at queries) */
} traj;

/* Parses lines of `need` numbers (8: a pose; 1: a time, extra fields ignored). */
static traj parse(const char *path, file_buf *b, int poses)
{
    traj tr = {0};
    size_t cap = 1, lineno = 0;
    /* one allocation of the right size: count the lines first (memchr is fast) */
    for (const char *c = b->data, *e = b->data + b->len; c && c < e; cap++) {
        c = memchr(c, '\n', (size_t)(e - c));
        if (c) c++;
    }
    tr.t = big_alloc(cap * sizeof(double));
    tr.line = big_alloc(cap * sizeof(size_t));
    tr.stamp = big_alloc(cap * sizeof(char *));
    if (poses) {
        tr.pos = big_alloc(cap * 3 * sizeof(double));
        for (int k = 0; k < 4; k++) tr.q[k] = big_alloc(cap * sizeof(float));
    }
    char *p = b->data, *end = b->data + b->len;
    while (p < end) {
        lineno++;
        char *eol = memchr(p, '\n', (size_t)(end - p));
        if (!eol) eol = end;
        if ((lineno & 0xffff) == 0) progress("reading", (size_t)(p - b->data), b->len);
        char *s = p;
        while (s < eol && (*s == ' ' || *s == '\t' || *s == '\r')) s++;
        if (s == eol || *s == '#') {
            p = eol + 1;
            continue;
        }
        char save = *eol;
        *eol = 0;
        if (tr.n == cap) {
            cap *= 2;
            tr.t = realloc(tr.t, cap * sizeof(double));
            tr.line = realloc(tr.line, cap * sizeof(size_t));
            tr.stamp = realloc(tr.stamp, cap * sizeof(char *));
            if (poses) {
                tr.pos = realloc(tr.pos, cap * 3 * sizeof(double));
                for (int k = 0; k < 4; k++) tr.q[k] = realloc(tr.q[k], cap * sizeof(float));
            }
            if (!tr.t || !tr.line || !tr.stamp || (poses && (!tr.pos || !tr.q[0] || !tr.q[1] || !tr.q[2] || !tr.q[3])))
                die("%s: out of memory", path);
        }
        const char *c = s;
        double v[8];
        int need = poses ? 8 : 1, got = 0;
        while (got < need && parse_num(&c, &v[got])) got++;
        if (got < need)
            die("%s:%zu: malformed line: expected %s, found \"%.60s\"", path, lineno,
                poses ? "'timestamp tx ty tz qx qy qz qw'" : "a timestamp", s);
        while (*c == ' ' || *c == '\t' || *c == '\r') c++;
        if (poses && *c)
            die("%s:%zu: malformed line: unexpected \"%.40s\" after the 8 fields", path, lineno, c);
        for (int k = 0; k < need; k++)
            if (!isfinite(v[k])) die("%s:%zu: field %d is not a finite number", path, lineno, k + 1);
        size_t i = tr.n;
        if (poses && i && !(v[0] > tr.t[i - 1]))
            die("%s:%zu: timestamp %.9f is not after the previous pose's %.9f (line %zu)", path, lineno, v[0],
                tr.t[i - 1], tr.line[i - 1]);
        tr.t[i] = v[0];
        tr.line[i] = lineno;
        tr.stamp[i] = s; /* NUL-terminated below */
        if (poses) {
            for (int k = 0; k < 3; k++) tr.pos[3 * i + k] = v[1 + k];
            double nn = sqrt(v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7]);
            if (!(nn > 0)) die("%s:%zu: zero quaternion", path, lineno);
            if (fabs(nn - 1) > 1e-3)
                die("%s:%zu: quaternion norm %.6g is not 1 (within 1e-3)", path, lineno, nn);
            if (fabs(nn - 1) > 1e-6)
                fprintf(stderr, "qbatch-traj: %s:%zu: warning: quaternion norm %.7g normalised\n", path, lineno, nn);
            for (int k = 0; k < 4; k++) tr.q[k][i] = (float)(v[4 + k] / nn);
        }
        tr.n++;
        *eol = save;
        /* the timestamp token, terminated in place (the buffer is ours) */
        char *te = s;
        while (te < eol && *te != ' ' && *te != '\t' && *te != '\r') te++;
        *te = 0;
        p = eol + 1;
    }
    progress("reading", b->len, b->len);
    return tr;
}

static void traj_free(traj *t)
{
    free(t->t), free(t->pos), free(t->line), free(t->stamp);
    for (int k = 0; k < 4; k++) free(t->q[k]);
}

/* ---- writing ---- */

static char *put_u64(char *o, uint64_t v)
{
    char b[24];
    int n = 0;
    do b[n++] = (char)('0' + v % 10), v /= 10;
    while (v);
    while (n) *o++ = b[--n];
    return o;
}

/* v with 9 significant digits (what a float holds), in fixed notation for 1e-4 <= |v| < 1e9,
 * trailing zeros dropped; %.9g otherwise (this runs a million times: no printf, no libm) */
static char *put_num(char *o, double v)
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

int main(int argc, char **argv)
{
    const char *in = NULL, *at = NULL, *outp = NULL, *backend = "auto";
    double rate = 0;
    int clamp = 0, force_progress = -1;
    qb_interp interp = QB_INTERP_SLERP;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
#define ARG() (i + 1 < argc ? argv[++i] : (die("%s needs a value (see --help)", a), (char *)0))
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            fputs(usage_text, stdout);
            return 0;
        } else if (!strcmp(a, "--version")) {
            printf("qbatch-traj %s\n", qb_version_string());
            return 0;
        } else if (!strcmp(a, "--at")) at = ARG();
        else if (!strcmp(a, "--rate")) {
            char *e;
            const char *v = ARG();
            rate = strtod(v, &e);
            if (*e || !(rate > 0) || !isfinite(rate)) die("--rate %s: not a positive number of poses per second", v);
        } else if (!strcmp(a, "-o") || !strcmp(a, "--output")) outp = ARG();
        else if (!strcmp(a, "--interp")) {
            const char *v = ARG();
            if (!strcmp(v, "slerp")) interp = QB_INTERP_SLERP;
            else if (!strcmp(v, "nlerp")) interp = QB_INTERP_NLERP;
            else if (!strcmp(v, "spline")) interp = QB_INTERP_SPLINE;
            else die("--interp %s: expected slerp, nlerp or spline", v);
        } else if (!strcmp(a, "--clamp")) clamp = 1;
        else if (!strcmp(a, "--backend")) backend = ARG();
        else if (!strcmp(a, "--progress")) force_progress = 1;
        else if (!strcmp(a, "--no-progress")) force_progress = 0;
        else if (a[0] == '-' && a[1]) die("unknown option %s (see --help)", a);
        else if (!in) in = a;
        else die("more than one input file (%s, %s)", in, a);
#undef ARG
    }
    if (!in) die("no input file (see --help)");
    if (!outp) die("no output file: give -o FILE (or -o - for standard output)");
    if (!at == !(rate > 0)) die("give exactly one of --at FILE and --rate HZ");
    int be = qb_backend_from_name(backend);
    if (be < 0 || be == QB_BACKEND_OPENCL) die("--backend %s: expected auto, scalar, sse41, avx2 or avx512", backend);

    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);

    file_buf fb = slurp(in);
    /* about 60 bytes a TUM line: a bar for files of more than ~200000 lines */
    g_progress = force_progress >= 0 ? force_progress : isatty(2) && fb.len > 200000 * 60;
    traj tr = parse(in, &fb, 1);
    if (tr.n == 0) die("%s: no poses", in);

    /* query times */
    traj qs = {0};
    file_buf qb = {0};
    size_t nq;
    if (at) {
        qb = slurp(at);
        qs = parse(at, &qb, 0);
        nq = qs.n;
    } else {
        double span = tr.t[tr.n - 1] - tr.t[0];
        double cnt = floor(span * rate * (1 + 1e-12)) + 1;
        if (cnt > 1e9) die("--rate %g over %g s is more than 1e9 poses", rate, span);
        nq = (size_t)cnt;
        qs.t = big_alloc(nq * sizeof(double));
        if (!qs.t) die("out of memory");
        for (size_t i = 0; i < nq; i++) qs.t[i] = tr.t[0] + (double)i / rate;
    }

    /* segments and fractions (double), keys into SoA; for the spline, only the clamped query
     * times (relative to the first pose, in alpha): the clip finds its own segments */
    float *buf = big_alloc(nq * 9 * sizeof(float) + 64);
    double *pos = big_alloc(nq * 3 * sizeof(double) + 8);
    if (!buf || !pos) die("out of memory");
    float *q0[4], *q1[4], *alpha = buf + 8 * nq;
    for (int k = 0; k < 4; k++) q0[k] = buf + (size_t)k * nq, q1[k] = buf + (size_t)(4 + k) * nq;
    size_t k = 0;
    double prev = -INFINITY;
    const double t_first = tr.t[0], t_last = tr.t[tr.n - 1];
    for (size_t i = 0; i < nq; i++) {
        double t = qs.t[i];
        if (t < t_first || t > t_last) {
            if (!clamp) {
                if (at)
                    die("%s:%zu: time %.9f is outside the trajectory [%.9f, %.9f] of %s (use --clamp)", at,
                        qs.line[i], t, t_first, t_last, in);
                die("time %.9f is outside the trajectory (internal)", t);
            }
            t = t < t_first ? t_first : t_last;
        }
        if (interp == QB_INTERP_SPLINE) {
            alpha[i] = (float)(t - t_first);
            continue;
        }
        if (t >= prev) {
            while (k + 1 < tr.n && tr.t[k + 1] <= t) k++;
        } else {
            size_t lo = 0, hi = tr.n - 1;
            while (lo < hi) {
                size_t mid = lo + (hi - lo + 1) / 2;
                if (tr.t[mid] <= t) lo = mid;
                else hi = mid - 1;
            }
            k = lo;
        }
        prev = t;
        size_t k1 = k + 1 < tr.n ? k + 1 : k;
        double a = k1 > k ? (t - tr.t[k]) / (tr.t[k1] - tr.t[k]) : 0.0;
        for (int c = 0; c < 4; c++) q0[c][i] = tr.q[c][k], q1[c][i] = tr.q[c][k1];
        alpha[i] = (float)a;
        for (int c = 0; c < 3; c++) pos[3 * i + c] = tr.pos[3 * k + c] + a * (tr.pos[3 * k1 + c] - tr.pos[3 * k + c]);
        if ((i & 0xffff) == 0) progress("resampling", i, nq);
    }
    progress("resampling", nq, nq);

    qb_options o = {.backend = (qb_backend)be, .threads = 1};
    qb_context *ctx;
    if (qb_context_create(&o, &ctx) != QB_OK) die("backend %s: %s", backend, qb_last_error_global());
    float *out = big_alloc(nq * 4 * sizeof(float) + 16);
    if (!out) die("out of memory");
    qb_quat_soa oq = {out, out + nq, out + 2 * nq, out + 3 * nq};
    (void)oq.w;
    qb_const_quat_soa a0 = {q0[0], q0[1], q0[2], q0[3]}, a1 = {q1[0], q1[1], q1[2], q1[3]};
    qb_status st;
    if (interp == QB_INTERP_SPLINE) {
        /* the trajectory as a one-track clip (times and positions relative to the first pose,
         * float), sampled at the query times; positions from its cubic, into buf's first 3 nq */
        float *kt = big_alloc(tr.n * 8 * sizeof(float) + 64), *px = buf;
        if (!kt) die("out of memory");
        float *kr = kt + tr.n, *kp = kt + 5 * tr.n;
        for (size_t i = 0; i < tr.n; i++) {
            kt[i] = (float)(tr.t[i] - t_first);
            if (i && !(kt[i] > kt[i - 1]))
                die("%s:%zu: --interp spline: time %.9f is too close to the previous pose's for float "
                    "times relative to the first pose (use slerp)", in, tr.line[i], tr.t[i]);
            for (int c = 0; c < 4; c++) kr[4 * i + (size_t)c] = tr.q[c][i];
            for (int c = 0; c < 3; c++) kp[3 * i + (size_t)c] = (float)(tr.pos[3 * i + (size_t)c] - tr.pos[c]);
        }
        qb_track_desc d = {tr.n, kt, kr, kp, NULL, NULL};
        qb_clip *clip;
        st = qb_clip_create(ctx, &d, 1, 0, &clip);
        if (st == QB_OK) {
            qb_pose_soa po = {oq, {px, px + nq, px + 2 * nq}, NULL};
            st = qb_track_sample(ctx, clip, 0, alpha, nq, (qb_sample_mode){QB_INTERP_SPLINE, QB_WRAP_CLAMP}, po);
            qb_clip_destroy(clip);
            for (size_t i = 0; i < nq && st == QB_OK; i++)
                for (int c = 0; c < 3; c++) pos[3 * i + (size_t)c] = tr.pos[c] + px[(size_t)c * nq + i];
        }
        free(kt);
    } else {
        st = interp == QB_INTERP_NLERP ? qb_nlerp(ctx, a0, a1, alpha, oq, nq)
                                       : qb_slerp(ctx, a0, a1, alpha, oq, nq);
    }
    if (st != QB_OK) die("qbatch: %s: %s", qb_status_string(st), qb_context_last_error(ctx));
    qb_context_destroy(ctx);

    /* a regular file through OUTPUT.tmp.PID renamed on success; a device or FIFO directly */
    char oerr[4400];
    if (qb_outfile_open(&g_out, outp, oerr, sizeof oerr) != 0) die("%s", oerr);
    FILE *f = g_out.f;
    const char *shown = f == stdout ? "standard output" : outp;
    fprintf(f, "# timestamp tx ty tz qx qy qz qw (qbatch-traj %s, %s of %s)\n", qb_version_string(),
            interp == QB_INTERP_SPLINE ? "spline" : interp == QB_INTERP_NLERP ? "nlerp" : "slerp", in);
    char *line = malloc(1 << 16);
    size_t used = 0;
    for (size_t i = 0; i < nq; i++) {
        char *w = line + used;
        if (at) {
            size_t l = strlen(qs.stamp[i]);
            if (l > 200) l = 200;
            memcpy(w, qs.stamp[i], l), w += l;
        } else {
            w += sprintf(w, "%.6f", qs.t[i]);
        }
        for (int c = 0; c < 3; c++) *w++ = ' ', w = put_num(w, pos[3 * i + c]);
        for (int c = 0; c < 4; c++) *w++ = ' ', w = put_num(w, out[(size_t)c * nq + i]);
        *w++ = '\n';
        used = (size_t)(w - line);
        if (used > (1 << 16) - 600) {
            if (fwrite(line, 1, used, f) != used) die("%s: %s", shown, strerror(errno));
            used = 0;
        }
        if ((i & 0xffff) == 0) progress("writing", i, nq);
    }
    if (used && fwrite(line, 1, used, f) != used) die("%s: %s", shown, strerror(errno));
    progress("writing", nq, nq);
    if (qb_outfile_commit(&g_out, oerr, sizeof oerr) != 0) die("%s", oerr);
    free(line), free(out), free(buf), free(pos), free(fb.data), free(qb.data);
    traj_free(&tr), traj_free(&qs);
    return 0;
}
