/*
 * `qbatch-bench --suite skinning`: the engine-backend rows on this machine, one thread, every
 * CPU backend available: clip sampling (playback at 60 Hz with a cursor, random seeks
 * without), local to model (single instance, and batched over 16 instances), LBS and DQS
 * skinning of 100,000 vertices with 4 influences (SoA and AoS), palettes, pose blending (one
 * character and a crowd), and a whole crowd frame on all cores. Prints the median
 * and the minimum of repeated runs in ns per joint or per vertex, beside ozz-animation 0.16's
 * figures and the project's targets for the rows (docs/skinning.md).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <regex.h>
#include <sched.h>
#include <stdarg.h>
#include <time.h>

#include "bench.h"
#include "qbatch/qbatch_anim.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#ifdef _OPENMP
#include <omp.h>
#else
static int omp_get_thread_num(void) { return 0; }
#endif

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static uint64_t rng = 88172645463325252ull;
static double uni(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

static void rquat(float *q)
{
    double v[4], n = 0;
    for (int k = 0; k < 4; k++) v[k] = uni() * 2 - 1, n += v[k] * v[k];
    for (int k = 0; k < 4; k++) q[k] = (float)(v[k] / sqrt(n));
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

typedef void (*bench_fn)(void *arg);

/* The suite's run: what the command line selected, and what was measured. */
#define SK_MAX_RESULTS 512
typedef struct {
    const char *row, *unit;
    const char *backend;
    int threads;
    double med, mn;
} sk_result;

typedef struct {
    int reps;
    double min_time; /* seconds of timed calls a row, over all samples */
    regex_t re;
    int has_re;
    FILE *txt;       /* the human-readable report (NULL with --format csv or json) */
    qb_backend best; /* the all-cores sections' backend: the best CPU backend selected */
    int watch;       /* one-thread rows: samples during which another core was busy are redone */
    int redone, kept;
    int n;
    sk_result res[SK_MAX_RESULTS];
} sk_run;

/* the row is selected: --benchmark_filter's regex matches "ROW" or "ROW/BACKEND" */
static int want(const sk_run *s, const char *row, const char *backend)
{
    if (!s->has_re) return 1;
    char name[160];
    snprintf(name, sizeof name, "%s/%s", row, backend);
    return regexec(&s->re, row, 0, NULL, 0) == 0 || regexec(&s->re, name, 0, NULL, 0) == 0;
}

static void record(sk_run *s, const char *row, const char *unit, const char *backend, int threads, double med,
                   double mn)
{
    if (s->n < SK_MAX_RESULTS) s->res[s->n++] = (sk_result){row, unit, backend, threads, med, mn};
}

static void say(const sk_run *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void say(const sk_run *s, const char *fmt, ...)
{
    if (!s->txt) return;
    va_list ap;
    va_start(ap, fmt);
    vfprintf(s->txt, fmt, ap);
    va_end(ap);
}

/* Median and minimum per unit of `reps` samples of f. The calls a sample come from the median
 * of five warm calls (one slow warm call cannot spoil the row), so that the samples fill
 * min_time together, with timer.c's floor (TIMER_CALLS_FLOOR calls, unless they would last
 * over TIMER_FLOOR_SAMPLE_S) and at most `cap` (the rows whose calls change state, e.g.
 * sampling's playback time, stay in a sensible range). On one-thread rows (s->watch), a sample
 * during which another core was over TIMER_BUSY_SHARE busy is taken again, as timer.c does:
 * up to 3 tries a sample and half of the row's samples, counted in s->redone and s->kept. */
static void timeit_reps(sk_run *s, int reps, bench_fn f, void *arg, long cap, double units, double *med, double *mn)
{
    double *v = malloc(sizeof(double) * (size_t)(reps > 5 ? reps : 5));
    if (!v) {
        *med = *mn = NAN;
        return;
    }
    f(arg); /* warm */
    for (int k = 0; k < 5; k++) {
        double t0 = now();
        f(arg);
        v[k] = now() - t0;
    }
    qsort(v, 5, sizeof *v, cmp);
    const double one = v[2] > 1e-9 ? v[2] : 1e-9, calls = s->min_time / reps / one;
    const long floor = TIMER_CALLS_FLOOR * one > TIMER_FLOOR_SAMPLE_S ? 1 : TIMER_CALLS_FLOOR;
    long inner = calls < (double)floor ? floor : calls > (double)cap ? cap : (long)calls;
    if (inner > cap) inner = cap;
    static unsigned char watch[CPUSTAT_MAX];
    cpustat before, after;
    int watched = s->watch && cpustat_read(&before) == 0, redone = 0;
    if (watched) {
        const int cpu = sched_getcpu();
        memcpy(watch, before.present, sizeof watch);
        if (cpu >= 0 && cpu < CPUSTAT_MAX) watch[cpu] = 0;
    }
    for (int r = 0; r < reps; r++)
        for (int tries = 0;; tries++) {
            const int have = watched && cpustat_read(&before) == 0;
            double t0 = now();
            for (long i = 0; i < inner; i++) f(arg);
            v[r] = (now() - t0) / (double)inner / units * 1e9;
            if (!have || cpustat_read(&after) || cpustat_busiest(&before, &after, watch, NULL) <= TIMER_BUSY_SHARE)
                break;
            if (tries == 2 || redone >= reps / 2) { /* kept busy: retries ran out */
                s->kept++;
                break;
            }
            redone++, s->redone++;
        }
    qsort(v, (size_t)reps, sizeof *v, cmp);
    *med = v[reps / 2], *mn = v[0];
    free(v);
}

static void timeit(sk_run *s, bench_fn f, void *arg, long cap, double units, double *med, double *mn)
{
    timeit_reps(s, s->reps, f, arg, cap, units, med, mn);
}

/* ---- sampling ---- */
typedef struct {
    qb_context *ctx;
    qb_clip *clip;
    qb_sample_cursor *cur;
    qb_pose_soa out;
    float t, dt, *seeks;
    int seek_i, playback;
    size_t J;
    qb_interp interp;
} sample_arg;

static void run_sample(void *p)
{
    sample_arg *a = p;
    float t;
    if (a->playback) {
        t = a->t;
        a->t += a->dt;
        if (a->t > 1.0f) a->t -= 1.0f;
    } else {
        t = a->seeks[a->seek_i++ & 1023];
    }
    qb_sample_clip(a->ctx, a->clip, t, (qb_sample_mode){a->interp, QB_WRAP_LOOP},
                   a->playback ? a->cur : NULL, a->out);
}

static float *falloc(size_t n) { return qb_aligned_alloc((n ? n : 1) * sizeof(float)); }

static qb_pose_soa pose(size_t n)
{
    qb_pose_soa p = {{falloc(n), falloc(n), falloc(n), falloc(n)}, {falloc(n), falloc(n), falloc(n)}, falloc(n)};
    for (size_t i = 0; i < n; i++) {
        float q[4];
        rquat(q);
        p.rotation.x[i] = q[0], p.rotation.y[i] = q[1], p.rotation.z[i] = q[2], p.rotation.w[i] = q[3];
        p.translation.x[i] = (float)uni(), p.translation.y[i] = (float)uni(), p.translation.z[i] = (float)uni();
        p.scale[i] = 1.0f;
    }
    return p;
}

static qb_const_pose_soa cpose(qb_pose_soa p)
{
    return (qb_const_pose_soa){{p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w},
                               {p.translation.x, p.translation.y, p.translation.z}, p.scale};
}

/* a crowd of one clip, nlerp, rotations only */
typedef struct {
    qb_context *ctx;
    qb_clip *clip;
    const float *times;
    size_t n;
    qb_pose_soa out;
} crowd_arg;

static void run_crowd(void *p)
{
    crowd_arg *a = p;
    qb_pose_soa o = a->out;
    o.translation.x = o.translation.y = o.translation.z = NULL, o.scale = NULL;
    qb_sample_clip_instances(a->ctx, a->clip, a->times, a->n, (qb_sample_mode){QB_INTERP_NLERP, QB_WRAP_LOOP}, o);
}

/* ---- local to model ---- */
typedef struct {
    qb_context *ctx;
    const int16_t *par;
    size_t J, N;
    qb_const_pose_soa l;
    qb_pose_soa m;
} l2m_arg;

static void run_l2m(void *p)
{
    l2m_arg *a = p;
    if (a->N == 1) qb_local_to_model(a->ctx, a->par, a->J, a->l, a->m);
    else qb_local_to_model_batch(a->ctx, a->par, a->J, a->N, a->l, a->m);
}

/* ---- blending ---- */
typedef struct {
    qb_context *ctx;
    size_t J, N, nl, na;
    qb_const_pose_soa rest;
    qb_blend_layer L[5];
    qb_blend_crowd_layer C[2];
    qb_pose_soa out;
} blend_arg;

static void run_blend(void *p)
{
    blend_arg *a = p;
    if (a->N) qb_blend_poses_instances(a->ctx, a->J, a->N, a->rest, a->C, a->nl, NULL, 0, 0.1f, a->out);
    else qb_blend_poses(a->ctx, a->J, a->rest, a->L, a->nl, a->L + a->nl, a->na, 0.1f, a->out);
}

/* ---- palettes: matrices and dual quaternions of one skeleton ---- */
typedef struct {
    qb_context *ctx;
    qb_pose_soa model, bind;
    size_t J;
    float *mat, *dq;
} palette_arg;

static void run_palette(void *p)
{
    palette_arg *a = p;
    qb_palette_matrices(a->ctx, cpose(a->model), cpose(a->bind), a->J, a->mat);
    qb_palette_dual_quats(a->ctx, cpose(a->model), cpose(a->bind), a->J, a->dq);
}

/* ---- skinning ---- */
typedef struct {
    qb_context *ctx;
    const float *pal;
    size_t J;
    qb_skin_desc d;
    int dqs;
} skin_arg;

static void run_skin(void *p)
{
    skin_arg *a = p;
    if (a->dqs) qb_skin_dqs(a->ctx, a->pal, a->J, &a->d);
    else qb_skin_lbs(a->ctx, a->pal, a->J, &a->d);
}

/* The skinning rows' own roof: their fourteen streams (positions and normals, three arrays
 * each, indices and weights read; six output arrays written with streaming stores, as the
 * kernels write them at this size) moved by a loop with no arithmetic to speak of, on all
 * cores; the best of `passes`. STREAM's three streams are more than the memory system
 * sustains with fourteen, so this says how much of what is reachable the kernels reach.
 * GB/s as STREAM counts them (72 bytes a vertex). */
static double skin_streams_gbps(const float *in, const uint16_t *jx, float *out, size_t NV, int threads, int passes)
{
    double best = 1e30;
    const long long nb = (long long)(NV / 4);
    for (int r = 0; r < passes; r++) {
        double t0 = now();
#pragma omp parallel for schedule(static) num_threads(threads)
        for (long long b = 0; b < nb; b++) {
            const size_t v = (size_t)b * 4;
#if defined(__SSE2__)
            __m128 s = _mm_load_ps(in + v);
            for (int c = 1; c < 6; c++) s = _mm_add_ps(s, _mm_load_ps(in + c * NV + v));
            const __m128i j0 = _mm_load_si128((const __m128i *)(jx + 4 * v)), j1 = _mm_load_si128((const __m128i *)(jx + 4 * v + 8));
            s = _mm_add_ps(s, _mm_castsi128_ps(_mm_xor_si128(j0, j1)));
            for (int k = 0; k < 4; k++) s = _mm_add_ps(s, _mm_load_ps(in + 6 * NV + 4 * v + 4 * (size_t)k));
            for (int c = 0; c < 6; c++) _mm_stream_ps(out + c * NV + v, s);
#else
            for (size_t e = v; e < v + 4; e++) {
                float s = (float)jx[4 * e];
                for (int c = 0; c < 6; c++) s += in[c * NV + e];
                for (int k = 0; k < 4; k++) s += in[6 * NV + 4 * e + (size_t)k];
                for (int c = 0; c < 6; c++) out[c * NV + e] = s;
            }
#endif
        }
#if defined(__SSE2__)
        _mm_sfence();
#endif
        double t = now() - t0;
        if (t < best) best = t;
    }
    return 72.0 * (double)(nb * 4) / best * 1e-9;
}

/* The kernels' own ceiling on all cores, memory aside: each thread skins its own slice of
 * SKIN_SLICE vertices (72 bytes each, about 590 KB: it stays in that core's L2 from call to call)
 * with a context of its own (one thread, backend be), all threads at once, `calls` calls a
 * pass between two barriers; the best of `passes`. Nanoseconds a vertex over all threads, as
 * the DRAM rows count them: what they would take if the memory system were free. */
#define SKIN_SLICE 8192
static double skin_cached_ns(const skin_arg *t, qb_backend be, int threads, int calls, int passes)
{
    double best = 1e30;
    int ok = 1;
#ifndef _OPENMP
    threads = 1; /* no OpenMP: the one thread alone */
#endif
#pragma omp parallel num_threads(threads) reduction(min : ok)
    {
        const int id = omp_get_thread_num();
        const size_t o = (size_t)id * SKIN_SLICE;
        qb_options op = {.backend = be, .threads = 1};
        skin_arg a = *t;
        ok = qb_context_create(&op, &a.ctx) == QB_OK;
        a.d.vertex_count = SKIN_SLICE;
        a.d.joints = t->d.joints + o * 4, a.d.weights = t->d.weights + o * 4;
        a.d.positions = (qb_attr3){t->d.positions.x + o, t->d.positions.y + o, t->d.positions.z + o, 4};
        a.d.normals = (qb_attr3){t->d.normals.x + o, t->d.normals.y + o, t->d.normals.z + o, 4};
        a.d.out_positions = (qb_attr3_out){t->d.out_positions.x + o, t->d.out_positions.y + o, t->d.out_positions.z + o, 4};
        a.d.out_normals = (qb_attr3_out){t->d.out_normals.x + o, t->d.out_normals.y + o, t->d.out_normals.z + o, 4};
        for (int pass = -1; pass < passes; pass++) { /* pass -1 warms the caches */
            double t0 = 0;
#pragma omp barrier
#pragma omp master
            t0 = now();
            for (int c = 0; ok && c < calls; c++) run_skin(&a);
#pragma omp barrier
#pragma omp master
            {
                double dt = now() - t0;
                if (pass >= 0 && dt < best) best = dt;
            }
        }
        if (ok) qb_context_destroy(a.ctx);
    }
    return ok ? best * 1e9 / ((double)SKIN_SLICE * calls * threads) : 0.0;
}

/* DRAM-sized batches on all cores with the best CPU backend, against the STREAM roof measured
 * just before, with the suite's palettes (PJ joints): LBS and DQS with 4 influences, positions and normals, SoA. Bytes per vertex as
 * STREAM counts them: 12 + 12 (position, normal) + 8 (indices) + 16 (weights) read, 24 written. */
static const char *const dram_rows[2] = {"DRAM LBS 4 infl, positions + normals, SoA, all cores",
                                          "DRAM DQS 4 infl, positions + normals, SoA, all cores"};

static void skin_dram(sk_run *s, const float *mat, const float *dq, size_t PJ)
{
    const size_t NV = 4000000;
    const qb_backend be = s->best;
    if (!want(s, dram_rows[0], qb_backend_name(be)) && !want(s, dram_rows[1], qb_backend_name(be))) return;
    qb_options o = {.backend = be, .threads = QB_THREADS_ALL};
    qb_context *ctx;
    if (qb_context_create(&o, &ctx) != QB_OK) return;
    float *in = falloc(NV * 14), *out = falloc(NV * 6);
    uint16_t *jx = qb_aligned_alloc(NV * 4 * sizeof(uint16_t));
    if (!in || !out || !jx) {
        say(s, "\nDRAM row: out of memory\n");
        goto done;
    }
    for (size_t v = 0; v < NV; v++) {
        size_t base = (size_t)(uni() * (PJ - 4));
        for (int c = 0; c < 3; c++) in[c * NV + v] = (float)uni(), in[(3 + c) * NV + v] = c == 2 ? 1.0f : 0.0f;
        for (int k = 0; k < 4; k++) jx[4 * v + k] = (uint16_t)(base + (size_t)k), in[6 * NV + 4 * v + k] = 0.25f;
    }
    bench_roof roof = {0};
    roof_measure(&roof, 512u << 20, 0.3);
    int th = qb_context_threads(ctx);
    double cached[2] = {0, 0}, cached1[2] = {0, 0}, dram[2] = {1, 1};
    double gb = roof_gbps(&roof, th);
    double sg = skin_streams_gbps(in, jx, out, NV, th, 5);
    say(s, "\nDRAM-sized batches, all cores (%d threads, %s), %zu vertices, 4 influences, positions +\n"
           "normals, SoA, 72 bytes a vertex; STREAM roof in the same run %.1f GB/s; the same fourteen\n"
           "streams moved without arithmetic (8 read, 6 written with streaming stores) %.1f GB/s:\n", th,
           qb_backend_name(be), NV, gb, sg);
    for (int dqs = 0; dqs < 2; dqs++) {
        skin_arg a = {ctx, dqs ? dq : mat, PJ, {.vertex_count = NV, .influences = 4}, dqs};
        a.d.joints = jx, a.d.joint_stride = 8, a.d.weights = in + 6 * NV, a.d.weight_stride = 16;
        a.d.positions = (qb_attr3){in, in + NV, in + 2 * NV, 4};
        a.d.normals = (qb_attr3){in + 3 * NV, in + 4 * NV, in + 5 * NV, 4};
        a.d.out_positions = (qb_attr3_out){out, out + NV, out + 2 * NV, 4};
        a.d.out_normals = (qb_attr3_out){out + 3 * NV, out + 4 * NV, out + 5 * NV, 4};
        double med, mn;
        /* a few samples: each call moves 288 MB */
        timeit_reps(s, s->reps < 5 ? s->reps : 5, run_skin, &a, 1, (double)NV, &med, &mn);
        record(s, dram_rows[dqs], "ns/vertex", qb_backend_name(be), th, med, mn);
        double gbps = 72.0 / med;
        say(s, "  %s  %6.2f ns a vertex (min %.2f)  %6.1f GB/s  %3.0f %% of the roof, %3.0f %% of the fourteen streams\n",
               dqs ? "DQS" : "LBS", med, mn, gbps, gb > 0 ? 100.0 * gbps / gb : 0.0, sg > 0 ? 100.0 * gbps / sg : 0.0);
        cached[dqs] = skin_cached_ns(&a, be, th, 40, 7);
        cached1[dqs] = skin_cached_ns(&a, be, 1, 40, 7);
        dram[dqs] = med;
    }
    /* the roofline's other roof: at 72 bytes a vertex, the kernels' cache-resident rate says how
     * much of the bandwidth they could use at most; a share of STREAM above it cannot be had */
    say(s, "The same kernels on cache-resident slices (%d vertices a thread, all %d threads at once), the\n"
           "most they could move were memory free, and how close the DRAM rows come to that:\n", SKIN_SLICE, th);
    for (int dqs = 0; dqs < 2; dqs++) {
        if (cached[dqs] <= 0) continue;
        double gbps = 72.0 / cached[dqs];
        say(s, "  %s  %6.2f ns a vertex  %6.1f GB/s  %3.0f %% of the roof (one thread alone %.2f ns, %.2fx); the DRAM row at %3.0f %% of this rate\n",
               dqs ? "DQS" : "LBS", cached[dqs], gbps, gb > 0 ? 100.0 * gbps / gb : 0.0, cached1[dqs],
               cached1[dqs] / cached[dqs], 100.0 * cached[dqs] / dram[dqs]);
    }
done:
    qb_aligned_free(in), qb_aligned_free(out), qb_aligned_free(jx);
    qb_context_destroy(ctx);
}


typedef struct {
    float pos[3], nrm[3];
    uint16_t j[4];
    float w[4];
} vertex; /* 48 bytes */

typedef struct {
    size_t nv;
    float *px, *py, *pz, *nx, *ny, *nz, *ox, *oy, *oz, *onx, *ony, *onz;
    uint16_t *jx;
    float *wt;
    vertex *va, *vo;
    float *pn, *pno; /* ozz's interleaving: 24-byte position + normal vertices, in and out */
} skin_bufs;

/* the skinning rows of the table, in its order */
static const int skin_rows[] = {6, 7, 8, 23, 9, 10, 24};
enum { SKIN_ROWS = sizeof skin_rows / sizeof skin_rows[0] };

/* the job of skinning row r (6..10, 23, 24 of the table): LBS positions, LBS + normals, LBS
 * AoS, DQS, DQS AoS, LBS and DQS on 24-byte position + normal vertices with the joints and
 * weights in their own streams */
static skin_arg skin_row(qb_context *ctx, int r, const skin_bufs *B, const float *mat, const float *dq, size_t PJ)
{
    int aos = r == 8 || r == 10, pn = r == 23 || r == 24, normals = r != 6, dqs = r == 9 || r == 10 || r == 24;
    skin_arg a = {ctx, dqs ? dq : mat, PJ, {.vertex_count = B->nv, .influences = 4}, dqs};
    if (pn) {
        a.d.joints = B->jx, a.d.joint_stride = 8, a.d.weights = B->wt, a.d.weight_stride = 16;
        a.d.positions = (qb_attr3){B->pn, B->pn + 1, B->pn + 2, 24};
        a.d.normals = (qb_attr3){B->pn + 3, B->pn + 4, B->pn + 5, 24};
        a.d.out_positions = (qb_attr3_out){B->pno, B->pno + 1, B->pno + 2, 24};
        a.d.out_normals = (qb_attr3_out){B->pno + 3, B->pno + 4, B->pno + 5, 24};
    } else if (aos) {
        const vertex *va = B->va, *vo = B->vo;
        a.d.joints = va->j, a.d.joint_stride = sizeof *va, a.d.weights = va->w, a.d.weight_stride = sizeof *va;
        a.d.positions = (qb_attr3){&va->pos[0], &va->pos[1], &va->pos[2], sizeof *va};
        a.d.normals = (qb_attr3){&va->nrm[0], &va->nrm[1], &va->nrm[2], sizeof *va};
        a.d.out_positions = (qb_attr3_out){(float *)&vo->pos[0], (float *)&vo->pos[1], (float *)&vo->pos[2], sizeof *vo};
        a.d.out_normals = (qb_attr3_out){(float *)&vo->nrm[0], (float *)&vo->nrm[1], (float *)&vo->nrm[2], sizeof *vo};
    } else {
        a.d.joints = B->jx, a.d.joint_stride = 8, a.d.weights = B->wt, a.d.weight_stride = 16;
        a.d.positions = (qb_attr3){B->px, B->py, B->pz, 4};
        if (normals) a.d.normals = (qb_attr3){B->nx, B->ny, B->nz, 4};
        a.d.out_positions = (qb_attr3_out){B->ox, B->oy, B->oz, 4};
        a.d.out_normals = (qb_attr3_out){B->onx, B->ony, B->onz, 4};
    }
    return a;
}

/* The skinning rows and batched local to model on the OpenCL device, whole device (its own
 * threads): end to end (host arrays, zero-copy or staged), and the kernel's own time of the
 * last call (the pose arrays of the l2m row are not freed: a bench run ends soon after) */
static const char cl_crowd_row[] = "sample a crowd, 128 joints, 1024 instances";
static const char cl_l2m_row[] = "local to model, 128 joints, 1024 instances";

static void skin_opencl(sk_run *s, const char *const *rows, const skin_bufs *B, const float *mat, const float *dq,
                        size_t PJ, const int16_t *par)
{
    if (!qb_backend_available(QB_BACKEND_OPENCL)) return;
    qb_options o = {.backend = QB_BACKEND_OPENCL};
    qb_context *ctx;
    if (qb_context_create(&o, &ctx) != QB_OK) return;
    qb_opencl_stats st;
    qb_context_opencl_stats(ctx, &st);
    say(s, "\nOpenCL (kernels/skin.cl, sample.cl, l2m.cl) on %s, whole device, %zu vertices a call: median (min)\n"
           "ns per vertex end to end, and the kernel's own time in the last call:\n", st.device_name, B->nv);
    for (int k = 0; k < SKIN_ROWS; k++) {
        const int r = skin_rows[k];
        if (!want(s, rows[r], "opencl")) continue;
        skin_arg a = skin_row(ctx, r, B, mat, dq, PJ);
        double med, mn;
        timeit(s, run_skin, &a, 1000, (double)B->nv, &med, &mn);
        record(s, rows[r], "ns/vertex", "opencl", 0, med, mn);
        qb_context_opencl_stats(ctx, &st);
        say(s, "  %-40s %6.2f (%.2f)   kernel %.2f\n", rows[r], med, mn, st.last_kernel_seconds * 1e9 / (double)B->nv);
    }
    /* a crowd sampled: ns per joint and instance */
    const size_t N = 1024;
    {
        enum { KEYS = 30 };
        static float times[KEYS], rot[128][4 * KEYS];
        for (int k = 0; k < KEYS; k++) times[k] = (float)k / (KEYS - 1);
        for (int j = 0; j < 128; j++)
            for (int k = 0; k < KEYS; k++) rquat(&rot[j][4 * k]);
        qb_track_desc d[128];
        for (size_t j = 0; j < 128; j++) d[j] = (qb_track_desc){KEYS, times, rot[j], NULL, NULL, NULL};
        qb_clip *clip;
        float *when = falloc(N);
        for (size_t i = 0; i < N; i++) when[i] = (float)uni();
        if (want(s, cl_crowd_row, "opencl") && qb_clip_create(ctx, d, 128, 1.0f, &clip) == QB_OK) {
            crowd_arg c = {ctx, clip, when, N, pose(128 * N)};
            double med, mn;
            timeit(s, run_crowd, &c, 1000, 128.0 * (double)N, &med, &mn);
            record(s, cl_crowd_row, "ns/joint", "opencl", 0, med, mn);
            qb_context_opencl_stats(ctx, &st);
            say(s, "  %-40s %6.2f (%.2f)   kernel %.2f   (per joint)\n", cl_crowd_row,
                   med, mn, st.last_kernel_seconds * 1e9 / (128.0 * (double)N));
            qb_clip_destroy(clip);
        }
        qb_aligned_free(when);
    }
    /* batched local to model: ns per joint and instance */
    if (!want(s, cl_l2m_row, "opencl")) {
        qb_context_destroy(ctx);
        return;
    }
    l2m_arg a = {ctx, par, 128, N, cpose(pose(128 * N)), pose(128 * N)};
    double med, mn;
    timeit(s, run_l2m, &a, 1000, 128.0 * (double)N, &med, &mn);
    record(s, cl_l2m_row, "ns/joint", "opencl", 0, med, mn);
    qb_context_opencl_stats(ctx, &st);
    say(s, "  %-40s %6.2f (%.2f)   kernel %.2f   (per joint)\n", cl_l2m_row, med,
           mn, st.last_kernel_seconds * 1e9 / (128.0 * (double)N));
    qb_context_destroy(ctx);
}

/* A crowd's whole frame on all cores with the best CPU backend: 16 characters of 128 joints,
 * each sampling 2 clips (qb_sample_clip_instances), blending them (qb_blend_poses_instances),
 * local to model (batched), then per character its palette and LBS of FRAME_VERTS vertices
 * (4 influences, positions + normals); character-frames per second. */
#define FRAME_VERTS 10000
typedef struct {
    qb_context *ctx;
    qb_clip *clip[2];
    float *times[2];
    qb_pose_soa smp[2], local, model, one;
    qb_blend_crowd_layer C[2];
    qb_const_pose_soa rest, bind;
    const int16_t *par;
    float *pal;
    qb_skin_desc d;
} frame_arg;

enum { FRAME_N = 16, FRAME_J = 128 };

static void run_frame(void *p)
{
    frame_arg *a = p;
    const qb_sample_mode m = {QB_INTERP_NLERP, QB_WRAP_LOOP};
    for (int c = 0; c < 2; c++) {
        for (size_t i = 0; i < FRAME_N; i++) a->times[c][i] += 1.0f / 60.0f;
        qb_sample_clip_instances(a->ctx, a->clip[c], a->times[c], FRAME_N, m, a->smp[c]);
    }
    qb_blend_poses_instances(a->ctx, FRAME_J, FRAME_N, a->rest, a->C, 2, NULL, 0, 0.1f, a->local);
    qb_local_to_model_batch(a->ctx, a->par, FRAME_J, FRAME_N, cpose(a->local), a->model);
    for (size_t i = 0; i < FRAME_N; i++) { /* instance i's joints, contiguous, for its palette */
        for (size_t j = 0; j < FRAME_J; j++) {
            size_t e = j * FRAME_N + i;
            a->one.rotation.x[j] = a->model.rotation.x[e], a->one.rotation.y[j] = a->model.rotation.y[e];
            a->one.rotation.z[j] = a->model.rotation.z[e], a->one.rotation.w[j] = a->model.rotation.w[e];
            a->one.translation.x[j] = a->model.translation.x[e], a->one.translation.y[j] = a->model.translation.y[e];
            a->one.translation.z[j] = a->model.translation.z[e], a->one.scale[j] = a->model.scale[e];
        }
        qb_palette_matrices(a->ctx, cpose(a->one), a->bind, FRAME_J, a->pal);
        qb_skin_lbs(a->ctx, a->pal, FRAME_J, &a->d);
    }
}

static const char frame_row[] = "crowd frame, 16 characters x 128 joints, all cores";

static void crowd_frame(sk_run *s, const skin_bufs *B, const int16_t *par, float (*rot)[4 * 30], const float *keyt)
{
    const qb_backend be = s->best;
    if (!want(s, frame_row, qb_backend_name(be))) return;
    qb_options o = {.backend = be, .threads = QB_THREADS_ALL};
    frame_arg a = {0};
    if (qb_context_create(&o, &a.ctx) != QB_OK) return;
    qb_track_desc d[FRAME_J];
    for (int c = 0; c < 2; c++) {
        for (size_t j = 0; j < FRAME_J; j++) d[j] = (qb_track_desc){30, keyt, rot[(j + 17 * (size_t)c) % 128], NULL, NULL, NULL};
        qb_clip_create(a.ctx, d, FRAME_J, 1.0f, &a.clip[c]);
        a.times[c] = falloc(FRAME_N);
        for (size_t i = 0; i < FRAME_N; i++) a.times[c][i] = (float)uni();
        a.smp[c] = pose(FRAME_J * FRAME_N);
        a.C[c] = (qb_blend_crowd_layer){cpose(a.smp[c]), a.times[c], NULL}; /* weights: any of [0, 1) */
    }
    a.local = pose(FRAME_J * FRAME_N), a.model = pose(FRAME_J * FRAME_N), a.one = pose(FRAME_J);
    a.rest = cpose(pose(FRAME_J)), a.bind = cpose(pose(FRAME_J)), a.par = par;
    a.pal = falloc(12 * FRAME_J);
    a.d = (qb_skin_desc){.vertex_count = FRAME_VERTS, .influences = 4, .joints = B->jx, .joint_stride = 8,
                         .weights = B->wt, .weight_stride = 16};
    a.d.positions = (qb_attr3){B->px, B->py, B->pz, 4};
    a.d.normals = (qb_attr3){B->nx, B->ny, B->nz, 4};
    a.d.out_positions = (qb_attr3_out){B->ox, B->oy, B->oz, 4};
    a.d.out_normals = (qb_attr3_out){B->onx, B->ony, B->onz, 4};
    double med, mn;
    timeit(s, run_frame, &a, 1000, (double)FRAME_N, &med, &mn);
    record(s, frame_row, "character-frames/s", qb_backend_name(be), qb_context_threads(a.ctx), 1e9 / med, 1e9 / mn);
    say(s, "\nA crowd frame, all cores (%d threads, %s): %d characters of %d joints each sample 2 clips,\n"
           "blend them, local to model, palette and LBS of %d vertices (4 influences, positions + normals):\n"
           "  %.0f character-frames per second (best sample %.0f); %.2f us a character\n",
           qb_context_threads(a.ctx), qb_backend_name(be), FRAME_N, FRAME_J, FRAME_VERTS, 1e9 / med, 1e9 / mn,
           med * 1e-3);
    for (int c = 0; c < 2; c++) qb_clip_destroy(a.clip[c]);
    qb_context_destroy(a.ctx);
}

/* the CSV and JSON forms of the results (the table is printed as the rows finish) */
static void write_results(const sk_run *s, FILE *f, bench_format fmt)
{
    if (fmt == FMT_CSV) {
        fprintf(f, "row,backend,unit,median,min,threads\n");
        for (int i = 0; i < s->n; i++) {
            const sk_result *r = &s->res[i];
            bench_csv_field(f, r->row);
            fprintf(f, ",%s,%s,%.6g,%.6g,%d\n", r->backend, r->unit, r->med, r->mn, r->threads);
        }
        return;
    }
    /* Google Benchmark's schema: one entry a row and backend, real_time the median */
    fprintf(f, "{\n  \"context\": {\"executable\": \"qbatch-bench\", \"suite\": \"skinning\", \"library\": \"%s\", "
               "\"repetitions\": %d, \"min_time\": %g},\n  \"benchmarks\": [", qb_version_string(), s->reps, s->min_time);
    for (int i = 0; i < s->n; i++) {
        const sk_result *r = &s->res[i];
        const int rate = !strcmp(r->unit, "character-frames/s");
        fprintf(f, "%s\n    {\"name\": \"%s/%s/threads:%d\", \"run_name\": \"%s\", \"run_type\": \"iteration\", "
                   "\"backend\": \"%s\", \"threads\": %d, \"unit\": \"%s\", ",
                i ? "," : "", r->row, r->backend, r->threads, r->row, r->backend, r->threads, r->unit);
        if (rate) fprintf(f, "\"items_per_second\": %.6g, \"best_items_per_second\": %.6g, ", r->med, r->mn);
        fprintf(f, "\"real_time\": %.6g, \"min_time\": %.6g, \"time_unit\": \"ns\"}", rate ? 1e9 / r->med : r->med,
                rate ? 1e9 / r->mn : r->mn);
    }
    fprintf(f, "\n  ]\n}\n");
}

int bench_skinning_suite(const bench_config *c)
{
    static sk_run run; /* its results are large for a stack */
    sk_run *s = &run;
    memset(s, 0, sizeof *s);
    s->reps = c->repeat_given ? c->repeat : 31;
    s->min_time = c->min_time;
    if (c->filter) s->has_re = regcomp(&s->re, c->filter, REG_EXTENDED | REG_NOSUB) == 0;
    const bench_format fmt = c->format; /* --format, or --out's extension */
    /* the output is opened before the first timed row: a bad path costs nothing */
    qb_outfile of;
    FILE *out = bench_out_open(c->out_path, &of);
    if (!out) return EXIT_BENCH_OUTPUT;
    if (fmt == FMT_TABLE) s->txt = out;
    const qb_backend bes[] = {QB_BACKEND_SCALAR, QB_BACKEND_SSE41, QB_BACKEND_AVX2, QB_BACKEND_AVX512};
    int use[4], any = 0;
    s->best = QB_BACKEND_SCALAR;
    for (int b = 0; b < 4; b++) {
        use[b] = suite_backend_picked(c, bes[b]);
        any |= use[b];
        if (use[b]) s->best = bes[b];
    }
    const int use_cl = suite_backend_picked(c, QB_BACKEND_OPENCL);
    if (!c->backends_given) s->best = qb_backend_best();
    int nth = c->n_threads ? c->n_threads : 1;
    const int *ths = c->n_threads ? c->threads : (const int[]){1};
    const int reps = s->reps;

    /* clips: 64 and 128 tracks, 30 keys each over 1 s, rotations, translations, scales */
    enum { KEYS = 30 };
    const size_t Js[2] = {64, 128};
    static float times[KEYS], rot[128][4 * KEYS], tr[128][3 * KEYS], sc[128][KEYS];
    for (int k = 0; k < KEYS; k++) times[k] = (float)k / (KEYS - 1);
    for (int j = 0; j < 128; j++)
        for (int k = 0; k < KEYS; k++) {
            rquat(&rot[j][4 * k]);
            for (int e = 0; e < 3; e++) tr[j][3 * k + e] = (float)uni();
            sc[j][k] = 1.0f + 0.1f * (float)uni();
        }
    float seeks[1024];
    for (int i = 0; i < 1024; i++) seeks[i] = (float)uni();

    /* skeleton of 128 joints: chains of 1..6 joints off earlier joints */
    int16_t par[128];
    for (int j = 0; j < 128; j++) par[j] = j == 0 ? -1 : (j % 5 ? (int16_t)(j - 1) : (int16_t)(uni() * j));

    /* 100,000 vertices, 4 influences, palette of 128 joints */
    const size_t NV = 100000, PJ = 128;
    float *px = falloc(NV), *py = falloc(NV), *pz = falloc(NV), *nx = falloc(NV), *ny = falloc(NV), *nz = falloc(NV);
    float *ox = falloc(NV), *oy = falloc(NV), *oz = falloc(NV), *onx = falloc(NV), *ony = falloc(NV), *onz = falloc(NV);
    uint16_t *jx = qb_aligned_alloc(NV * 4 * sizeof(uint16_t));
    float *wt = falloc(NV * 4);
    vertex *va = qb_aligned_alloc(NV * sizeof(vertex)), *vo = qb_aligned_alloc(NV * sizeof(vertex));
    float *pn = falloc(6 * NV), *pno = falloc(6 * NV);
    for (size_t v = 0; v < NV; v++) {
        px[v] = (float)uni(), py[v] = (float)uni(), pz[v] = (float)uni();
        nx[v] = 0.6f, ny[v] = 0.8f, nz[v] = 0.0f;
        size_t base = (size_t)(uni() * (PJ - 4)); /* nearby joints, as on a real mesh */
        double w[4], ws = 0;
        for (int k = 0; k < 4; k++) w[k] = uni() + 0.01, ws += w[k];
        for (int k = 0; k < 4; k++) jx[4 * v + k] = (uint16_t)(base + (size_t)k), wt[4 * v + k] = (float)(w[k] / ws);
        memcpy(va[v].pos, (float[3]){px[v], py[v], pz[v]}, 12);
        memcpy(va[v].nrm, (float[3]){nx[v], ny[v], nz[v]}, 12);
        memcpy(va[v].j, jx + 4 * v, 8);
        memcpy(va[v].w, wt + 4 * v, 16);
        memcpy(pn + 6 * v, (float[6]){px[v], py[v], pz[v], nx[v], ny[v], nz[v]}, 24);
    }
    const skin_bufs bufs = {NV, px, py, pz, nx, ny, nz, ox, oy, oz, onx, ony, onz, jx, wt, va, vo, pn, pno};
    qb_pose_soa model = pose(PJ), bind = pose(PJ);
    float *mat = falloc(12 * PJ), *dq = falloc(8 * PJ);

    enum { ROWS = 25, BLEND0 = 13, L2M64 = 22 };
    const char *rows[ROWS] = {"sample playback 60 Hz, 64 joints (nlerp)", "sample playback 60 Hz, 128 joints (nlerp)",
                              "sample random seeks, 64 joints (nlerp)", "sample random seeks, 128 joints (nlerp)",
                              "local to model, 128 joints, 1 instance", "local to model, 128 joints, 16 instances",
                              "LBS 4 infl, positions, SoA", "LBS 4 infl, positions + normals, SoA",
                              "LBS 4 infl, positions + normals, AoS", "DQS 4 infl, positions + normals, SoA",
                              "DQS 4 infl, positions + normals, AoS", "palette matrices + DQ, 128 joints",
                              "sample playback 60 Hz, 128 joints (spline)",
                              "blend 64 joints x 2 layers", "blend 128 joints x 2 layers",
                              "blend 64 joints x 4 layers", "blend 128 joints x 4 layers",
                              "blend 64 joints x 2, joint weights on one", "blend 128 joints x 2, joint weights on one",
                              "blend 64 joints, 2 layers + 1 additive", "blend 128 joints, 2 layers + 1 additive",
                              "blend crowd 16 inst x 64 joints x 2 layers", "local to model, 64 joints, 1 instance",
                              "LBS 4 infl, positions + normals, 24-byte interleaved",
                              "DQS 4 infl, positions + normals, 24-byte interleaved"};
    /* the table's order: each row beside its kin */
    static const int order[ROWS] = {0, 1, 2, 3, 12, 22, 4, 5, 6, 7, 8, 23, 9, 10, 24, 11, 13, 14, 15, 16, 17, 18, 19, 20, 21};
    static const char *const ozz[ROWS] = {"7.2", "7.2", "66", "66", "5.8", "-", "3.4", "4.4", "-", "-", "-", "-", "-",
                                          "-", "-", "-", "-", "-", "-", "-", "-", "-", "-", "-", "-"};
    static const char *const floor_[ROWS] = {"<=4.8", "<=4.8", "<=16", "<=16", "<=5.8", "<=1.45", "<=2.1",
                                             "<=2.75", "-", "<=3.0", "-", "-", "-", "-", "-", "-", "-", "-", "-",
                                             "-", "-", "-", "-", "-", "-"};
    int sel[ROWS], n_sel = 0;
    for (int r = 0; r < ROWS; r++) {
        sel[r] = 0;
        for (int b = 0; b < 4; b++) sel[r] |= use[b] && want(s, rows[r], qb_backend_name(bes[b]));
        n_sel += sel[r];
    }
    int n_other = want(s, frame_row, qb_backend_name(s->best)) || want(s, dram_rows[0], qb_backend_name(s->best)) ||
                  want(s, dram_rows[1], qb_backend_name(s->best));
    if (use_cl)
        for (int k = 0; k < SKIN_ROWS; k++) n_other |= want(s, rows[skin_rows[k]], "opencl");
    if (use_cl) n_other |= want(s, cl_crowd_row, "opencl") || want(s, cl_l2m_row, "opencl");
    if (!n_sel && !n_other) {
        fprintf(stderr, "qbatch-bench: %s matches no row of the skinning suite (its rows: \"%s\", ..., \"%s\", "
                        "\"%s\", \"%s\"; a row's name, or ROW/BACKEND)\n",
                c->filter ? "--benchmark_filter" : "--backend", rows[0], rows[ROWS - 1], frame_row, dram_rows[0]);
        if (c->out_path) qb_outfile_abort(&of);
        return EXIT_BENCH_USAGE;
    }
    for (int ti = 0; ti < nth && n_sel; ti++) {
        const int th = ths[ti];
        char thn[32];
        if (th == QB_THREADS_ALL) snprintf(thn, sizeof thn, "all cores");
        else if (th == 1) snprintf(thn, sizeof thn, "one thread");
        else snprintf(thn, sizeof thn, "%d threads", th);
        say(s, "%sqbatch-bench --suite skinning: %s, %d samples a row, %.3g s of calls a row; median (min) ns\n"
               "per joint or per vertex\n(ozz: ozz-animation 0.16's figures for the Zen 5 machine of docs/skinning.md, "
               "not run here; floor: the project's target for the row)\n\n", ti ? "\n" : "", thn, reps, s->min_time);
        say(s, "%-52s", "row");
        for (int b = 0; b < 4; b++)
            if (any ? use[b] : 1) say(s, " %18s", qb_backend_name(bes[b]));
        say(s, " %6s %8s\n", "ozz", "floor");
        double med[ROWS][4], mn[ROWS][4];
        for (int b = 0; b < 4; b++) {
            for (int r = 0; r < ROWS; r++) med[r][b] = mn[r][b] = NAN;
            if (!use[b]) continue;
            qb_options o = {.backend = bes[b], .threads = th, .check_inputs = c->check_inputs};
            qb_context *ctx;
            if (qb_context_create(&o, &ctx) != QB_OK) continue;
            s->watch = qb_context_threads(ctx) == 1;
            const char *bn = qb_backend_name(bes[b]);
            const int cth = qb_context_threads(ctx);
#define ROW(r) (want(s, rows[r], bn))
#define KEEP(r, unit) record(s, rows[r], unit, bn, cth, med[r][b], mn[r][b])
            for (int ji = 0; ji < 2; ji++) {
                size_t J = Js[ji];
                if (!ROW(ji) && !ROW(2 + ji) && !(ji == 1 && ROW(12))) continue;
                qb_track_desc d[128];
                for (size_t j = 0; j < J; j++) d[j] = (qb_track_desc){KEYS, times, rot[j], tr[j], sc[j], NULL};
                qb_clip *clip;
                qb_clip_create(ctx, d, J, 1.0f, &clip);
                sample_arg a = {ctx, clip, NULL, pose(J), 0.0f, 1.0f / 60.0f, seeks, 0, 1, J, QB_INTERP_NLERP};
                qb_sample_cursor_create(clip, &a.cur);
                if (ROW(ji)) timeit(s, run_sample, &a, 1000000, (double)J, &med[ji][b], &mn[ji][b]), KEEP(ji, "ns/joint");
                if (ji == 1 && ROW(12)) { /* the C1 spline at the same playback */
                    a.interp = QB_INTERP_SPLINE, a.t = 0.0f;
                    timeit(s, run_sample, &a, 1000000, (double)J, &med[12][b], &mn[12][b]);
                    KEEP(12, "ns/joint");
                    a.interp = QB_INTERP_NLERP;
                }
                a.playback = 0;
                if (ROW(2 + ji))
                    timeit(s, run_sample, &a, 1000000, (double)J, &med[2 + ji][b], &mn[2 + ji][b]), KEEP(2 + ji, "ns/joint");
                qb_sample_cursor_destroy(a.cur);
                qb_clip_destroy(clip);
            }
            for (int bi = 0; bi < 3; bi++) {
                const int r = bi == 2 ? L2M64 : 4 + bi;
                if (!ROW(r)) continue;
                size_t N = bi == 1 ? 16 : 1, J = bi == 2 ? 64 : 128;
                l2m_arg a = {ctx, par, J, N, cpose(pose(J * N)), pose(J * N)};
                timeit(s, run_l2m, &a, 1000000, (double)(J * N), &med[r][b], &mn[r][b]);
                KEEP(r, "ns/joint");
            }
            qb_palette_matrices(ctx, cpose(model), cpose(bind), PJ, mat);
            for (size_t j = 0; j < PJ; j++) bind.scale[j] = model.scale[j] = 1.0f;
            qb_palette_dual_quats(ctx, cpose(model), cpose(bind), PJ, dq);
            for (int k = 0; k < SKIN_ROWS; k++) {
                const int r = skin_rows[k];
                if (!ROW(r)) continue;
                skin_arg a = skin_row(ctx, r, &bufs, mat, dq, PJ);
                timeit(s, run_skin, &a, 1000000, (double)NV, &med[r][b], &mn[r][b]);
                KEEP(r, "ns/vertex");
            }
            if (ROW(11)) {
                palette_arg a = {ctx, model, bind, PJ, mat, dq};
                timeit(s, run_palette, &a, 1000000, (double)PJ, &med[11][b], &mn[11][b]);
                KEEP(11, "ns/joint");
            }
            for (int r = BLEND0; r < BLEND0 + 9; r++) { /* ns per joint (per joint and instance for the crowd) */
                if (!ROW(r)) continue;
                const int k = r - BLEND0;
                const size_t J = k < 8 ? (k % 2 ? 128 : 64) : 64, N = k == 8 ? 16 : 0;
                blend_arg a;
                memset(&a, 0, sizeof a);
                a.ctx = ctx, a.J = J, a.N = N, a.nl = k == 2 || k == 3 ? 4 : 2, a.na = k >= 6 && k < 8 ? 1 : 0;
                a.rest = cpose(pose(J)), a.out = pose(J * (N ? N : 1));
                float *jw = falloc(J), *cw = falloc(16);
                for (size_t j = 0; j < J; j++) jw[j] = j < J / 2 ? 1.0f : 0.25f;
                for (size_t i = 0; i < 16; i++) cw[i] = 0.5f;
                for (size_t l = 0; l < a.nl + a.na; l++) {
                    a.L[l] = (qb_blend_layer){cpose(pose(J)), 0.5f, (k == 4 || k == 5) && l == 1 ? jw : NULL};
                    if (l < 2 && N) a.C[l] = (qb_blend_crowd_layer){cpose(pose(J * N)), cw, NULL};
                }
                timeit(s, run_blend, &a, 1000000, (double)(J * (N ? N : 1)), &med[r][b], &mn[r][b]);
                KEEP(r, r == BLEND0 + 8 ? "ns/joint-instance" : "ns/joint");
            }
#undef ROW
#undef KEEP
            qb_context_destroy(ctx);
        }
        for (int oi = 0; oi < ROWS; oi++) {
            const int r = order[oi];
            if (!sel[r]) continue;
            say(s, "%-52s", rows[r]);
            for (int b = 0; b < 4; b++) {
                if (any ? !use[b] : 0) continue;
                char cell[32];
                if (isnan(med[r][b])) snprintf(cell, sizeof cell, "n/a");
                else snprintf(cell, sizeof cell, "%.2f (%.2f)", med[r][b], mn[r][b]);
                say(s, " %18s", cell);
            }
            say(s, " %6s %8s\n", ozz[r], floor_[r]);
        }
    }
    s->watch = 0; /* all cores, or the device's threads: nothing left to watch */
    crowd_frame(s, &bufs, par, rot, times);
    if (use_cl) skin_opencl(s, rows, &bufs, mat, dq, PJ, par);
    skin_dram(s, mat, dq, PJ);
    if (s->redone + s->kept)
        say(s, "\nnote: %d samples taken again because another core was over %.0f %% busy during them; %d kept "
               "busy after their retries (/proc/stat)\n", s->redone, 100 * TIMER_BUSY_SHARE, s->kept);
    if (s->has_re) regfree(&s->re);
    if (fmt != FMT_TABLE) write_results(s, out, fmt);
    return bench_out_close(c->out_path, &of);
}
