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
 * times relative to the first pose, qb_track_sample). The files are read, and the numbers
 * written, by tools/tum.h (shared with the Python binding). Errors name the file and line and
 * exit with status 2; the output goes through tools/outfile.h: a regular file is replaced only
 * by a complete, synced one, a device or FIFO is written in place with every write checked.
 */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/stat.h>

#include "qbatch/qbatch_anim.h"
#include <unistd.h>

#include "qbatch/qbatch.h"
#include "outfile.h"
#include "cli.h"
#include "tum.h"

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
    "  -q, --quiet      no warnings (near-unit quaternions normalised: otherwise the first 5\n"
    "                   of a file, then a count)\n"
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
    b.data = qb_tum_alloc(cap + 1);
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

/* ---- the TUM files (tools/tum.h) ---- */
/* Near-unit quaternions: the first few warnings a file, then one count line; none with --quiet */
enum { MAX_WARNINGS = 5 };
static int g_quiet;
static size_t g_warnings;

static int on_warn(void *user, const char *path, size_t line, double norm)
{
    (void)user;
    if (!g_quiet && g_warnings < MAX_WARNINGS)
        fprintf(stderr, "qbatch-traj: %s:%zu: warning: quaternion norm %.7g normalised\n", path, line, norm);
    g_warnings++;
    return 0;
}

static void on_progress(void *user, size_t done, size_t total)
{
    (void)user;
    progress("reading", done, total);
}

/* b's lines into out (poses: the 8 fields; else the first, a time), or exit 2 with the
 * message: the path and at most two %.9f of doubles (up to 309 digits each) fit err */
static void read_tum(const char *path, file_buf *b, int poses, qb_tum *out)
{
    size_t errlen = strlen(path) + 1024;
    char *err = malloc(errlen);
    if (!err) die("%s: out of memory", path);
    g_warnings = 0;
    if (qb_tum_parse(b->data, b->len, poses, path, out, err, errlen, on_warn, on_progress, NULL) != 0)
        die("%s", err);
    if (!g_quiet && g_warnings > MAX_WARNINGS)
        fprintf(stderr, "qbatch-traj: %s: %zu more quaternions normalised (warnings past the first %d not "
                "shown; --quiet hides them all)\n", path, g_warnings - MAX_WARNINGS, MAX_WARNINGS);
    free(err);
}

int main(int argc, char **argv)
{
    qb_traj_args args;
    char err[512];
    switch (qb_traj_parse_args(argc, argv, &args, err, sizeof err)) {
    case QB_CLI_HELP: fputs(usage_text, stdout); return 0;
    case QB_CLI_VERSION: printf("qbatch-traj %s\n", qb_version_string()); return 0;
    case QB_CLI_ERROR: die("%s", err);
    default: break;
    }
    const char *in = args.in, *at = args.at, *outp = args.out;
    double rate = args.rate;
    int clamp = args.clamp, force_progress = args.progress, be = qb_backend_from_name(args.backend);
    qb_interp interp = args.interp;
    g_quiet = args.quiet;

    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);

    file_buf fb = slurp(in);
    /* about 60 bytes a TUM line: a bar for files of more than ~200000 lines */
    g_progress = force_progress >= 0 ? force_progress : isatty(2) && fb.len > 200000 * 60;
    qb_tum tr;
    read_tum(in, &fb, 1, &tr);
    if (tr.n == 0) die("%s: no poses", in);
    /* the rotations in float SoA for qbatch: each component (float)(q / |q|), |q| in double */
    float *tq[4];
    tq[0] = qb_tum_alloc(tr.n * 4 * sizeof(float));
    if (!tq[0]) die("out of memory");
    for (int c = 1; c < 4; c++) tq[c] = tq[0] + (size_t)c * tr.n;
    for (size_t i = 0; i < tr.n; i++) {
        const double *v = tr.q + 4 * i;
        double nn = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
        for (int c = 0; c < 4; c++) tq[c][i] = (float)(v[c] / nn);
    }

    /* query times */
    qb_tum qs = {0};
    file_buf qb = {0};
    double *rt = NULL; /* --rate's times */
    const double *qt;
    size_t nq;
    if (at) {
        qb = slurp(at);
        read_tum(at, &qb, 0, &qs);
        qt = qs.t;
        nq = qs.n;
    } else {
        double span = tr.t[tr.n - 1] - tr.t[0];
        double cnt = floor(span * rate * (1 + 1e-12)) + 1;
        if (cnt > 1e9) die("--rate %g over %g s is more than 1e9 poses", rate, span);
        nq = (size_t)cnt;
        rt = qb_tum_alloc(nq * sizeof(double));
        if (!rt) die("out of memory");
        for (size_t i = 0; i < nq; i++) rt[i] = tr.t[0] + (double)i / rate;
        qt = rt;
    }

    /* segments and fractions (double), keys into SoA; for the spline, only the clamped query
     * times (relative to the first pose, in alpha): the clip finds its own segments */
    float *buf = qb_tum_alloc(nq * 9 * sizeof(float) + 64);
    double *pos = qb_tum_alloc(nq * 3 * sizeof(double) + 8);
    if (!buf || !pos) die("out of memory");
    float *q0[4], *q1[4], *alpha = buf + 8 * nq;
    for (int k = 0; k < 4; k++) q0[k] = buf + (size_t)k * nq, q1[k] = buf + (size_t)(4 + k) * nq;
    size_t k = 0;
    double prev = -INFINITY;
    const double t_first = tr.t[0], t_last = tr.t[tr.n - 1];
    for (size_t i = 0; i < nq; i++) {
        double t = qt[i];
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
        for (int c = 0; c < 4; c++) q0[c][i] = tq[c][k], q1[c][i] = tq[c][k1];
        alpha[i] = (float)a;
        for (int c = 0; c < 3; c++) pos[3 * i + c] = tr.pos[3 * k + c] + a * (tr.pos[3 * k1 + c] - tr.pos[3 * k + c]);
        if ((i & 0xffff) == 0) progress("resampling", i, nq);
    }
    progress("resampling", nq, nq);

    qb_options o = {.backend = (qb_backend)be, .threads = 1};
    qb_context *ctx;
    if (qb_context_create(&o, &ctx) != QB_OK) die("backend %s: %s", args.backend, qb_last_error_global());
    float *out = qb_tum_alloc(nq * 4 * sizeof(float) + 16);
    if (!out) die("out of memory");
    qb_quat_soa oq = {out, out + nq, out + 2 * nq, out + 3 * nq};
    (void)oq.w;
    qb_const_quat_soa a0 = {q0[0], q0[1], q0[2], q0[3]}, a1 = {q1[0], q1[1], q1[2], q1[3]};
    qb_status st;
    if (interp == QB_INTERP_SPLINE) {
        /* the trajectory as a one-track clip (times and positions relative to the first pose,
         * float), sampled at the query times; positions from its cubic, into buf's first 3 nq */
        float *kt = qb_tum_alloc(tr.n * 8 * sizeof(float) + 64), *px = buf;
        if (!kt) die("out of memory");
        float *kr = kt + tr.n, *kp = kt + 5 * tr.n;
        for (size_t i = 0; i < tr.n; i++) {
            kt[i] = (float)(tr.t[i] - t_first);
            if (i && !(kt[i] > kt[i - 1]))
                die("%s:%zu: --interp spline: time %.9f is too close to the previous pose's for float "
                    "times relative to the first pose (use slerp)", in, tr.line[i], tr.t[i]);
            for (int c = 0; c < 4; c++) kr[4 * i + (size_t)c] = tq[c][i];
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
    if (!line) die("out of memory"); /* cleanup() removes the temporary file: OUTPUT is untouched */
    size_t used = 0;
    for (size_t i = 0; i < nq; i++) {
        char *w = line + used;
        if (at) {
            size_t l = strlen(qs.stamp[i]);
            if (l > 200) l = 200;
            memcpy(w, qs.stamp[i], l), w += l;
        } else {
            w += sprintf(w, "%.6f", qt[i]);
        }
        for (int c = 0; c < 3; c++) *w++ = ' ', w = qb_tum_put_num(w, pos[3 * i + c]);
        for (int c = 0; c < 4; c++) *w++ = ' ', w = qb_tum_put_num(w, out[(size_t)c * nq + i]);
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
    free(tq[0]), free(rt);
    qb_tum_free(&tr), qb_tum_free(&qs);
    return 0;
}
