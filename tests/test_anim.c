/*
 * The animation paths (include/qbatch/qbatch_anim.h), table-driven like checkasm: every
 * (operation, backend) pair against a long-double oracle written here (independent of
 * src/anim/ref_*.c) and against the scalar backend, every tail length, misaligned pointers,
 * guard pages (mprotect) around the caller's arrays, input validation, and a closed-form rig
 * (a bent two-bone tube through the whole per-frame pipeline) checked against hand-computed
 * positions.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cmocka.h>

#include "qbatch/qbatch_anim.h"
#include "support/qbt.h"

static const qb_backend backends[] = {QB_BACKEND_SCALAR, QB_BACKEND_SSE41, QB_BACKEND_AVX2,
                                      QB_BACKEND_AVX512};
#define N_BACKENDS 4

static qb_context *make_ctx(qb_backend b, qb_accuracy acc, int checks)
{
    qb_options o = {.backend = b, .accuracy = acc, .check_inputs = checks};
    qb_context *c = NULL;
    assert_int_equal(qb_context_create(&o, &c), QB_OK);
    return c;
}

static double urand(uint64_t *s, double lo, double hi) { return lo + (hi - lo) * qbt_uniform(s); }

/* ---- a random clip and its oracle ------------------------------------------------------- */

#define CLIP_TRACKS 37
#define MAX_KEYS 41

typedef struct {
    size_t keys[CLIP_TRACKS];
    float times[CLIP_TRACKS][MAX_KEYS];
    float rot[CLIP_TRACKS][MAX_KEYS * 4];
    float tr[CLIP_TRACKS][MAX_KEYS * 3];
    float sc[CLIP_TRACKS][MAX_KEYS];
    long double unit[CLIP_TRACKS][MAX_KEYS][4]; /* normalised, pre-flipped (oracle) */
    float duration;
    qb_clip *clip;
} test_clip;

/* key counts 1..MAX_KEYS, irregular times in [0, 2], rotations a random walk with random
 * signs (so the build-time flip is exercised), translations and scales on some tracks */
static void make_clip(qb_context *ctx, test_clip *c, uint64_t seed)
{
    uint64_t s = seed;
    qb_track_desc d[CLIP_TRACKS];
    c->duration = 2.0f;
    for (int j = 0; j < CLIP_TRACKS; j++) {
        size_t K = j == 0 ? 1 : j == 1 ? 2 : 1 + qbt_next(&s) % MAX_KEYS;
        c->keys[j] = K;
        float t = (float)urand(&s, 0.0, 0.2);
        double q[4];
        qbt_random_quat(&s, q);
        for (size_t k = 0; k < K; k++) {
            c->times[j][k] = t;
            t += (float)urand(&s, 0.01, 1.8 / (double)K);
            double dq[4] = {urand(&s, -.3, .3), urand(&s, -.3, .3), urand(&s, -.3, .3), 1};
            double nq[4] = {q[3] * dq[0] + q[0] * dq[3] + q[1] * dq[2] - q[2] * dq[1],
                            q[3] * dq[1] - q[0] * dq[2] + q[1] * dq[3] + q[2] * dq[0],
                            q[3] * dq[2] + q[0] * dq[1] - q[1] * dq[0] + q[2] * dq[3],
                            q[3] * dq[3] - q[0] * dq[0] - q[1] * dq[1] - q[2] * dq[2]};
            double n = sqrt(nq[0] * nq[0] + nq[1] * nq[1] + nq[2] * nq[2] + nq[3] * nq[3]);
            double sg = qbt_next(&s) & 1 ? -1 : 1, len = urand(&s, 0.5, 2.0); /* any length */
            for (int e = 0; e < 4; e++) q[e] = nq[e] / n, c->rot[j][4 * k + e] = (float)(sg * len * q[e]);
            for (int e = 0; e < 3; e++) c->tr[j][3 * k + e] = (float)urand(&s, -10, 10);
            c->sc[j][k] = (float)urand(&s, 0.5, 2);
        }
        d[j] = (qb_track_desc){K, c->times[j], c->rot[j], j % 3 ? c->tr[j] : NULL, j % 4 == 1 ? c->sc[j] : NULL};
        long double prev[4] = {0};
        for (size_t k = 0; k < K; k++) {
            long double u[4], nn = 0, dot = 0;
            for (int e = 0; e < 4; e++) nn += (long double)c->rot[j][4 * k + e] * c->rot[j][4 * k + e];
            nn = sqrtl(nn);
            for (int e = 0; e < 4; e++) u[e] = c->rot[j][4 * k + e] / nn, dot += u[e] * prev[e];
            if (k && dot < 0)
                for (int e = 0; e < 4; e++) u[e] = -u[e];
            for (int e = 0; e < 4; e++) prev[e] = u[e], c->unit[j][k][e] = u[e];
        }
    }
    assert_int_equal(qb_clip_create(ctx, d, CLIP_TRACKS, c->duration, &c->clip), QB_OK);
}

/* the documented time mapping, written out again */
static float oracle_time(const test_clip *c, int j, float t, int loop)
{
    if (loop) {
        float q = t / c->duration, f = floorf(q), u = t - f * c->duration;
        t = u >= c->duration ? 0.0f : u;
    }
    float lo = c->times[j][0], hi = c->times[j][c->keys[j] - 1];
    return t < lo ? lo : t > hi ? hi : t;
}

/* ---- QB_INTERP_SPLINE's oracle, in long double from the keys (not from the library's
 * records): the cumulative Bezier on SO(3) of qbatch_anim.h, written out again ---- */
typedef struct {
    long double v[3], w;
} lq;
static lq lq_mul(lq a, lq b)
{
    lq r = {{a.w * b.v[0] + b.w * a.v[0] + a.v[1] * b.v[2] - a.v[2] * b.v[1],
             a.w * b.v[1] + b.w * a.v[1] + a.v[2] * b.v[0] - a.v[0] * b.v[2],
             a.w * b.v[2] + b.w * a.v[2] + a.v[0] * b.v[1] - a.v[1] * b.v[0]},
            a.w * b.w - a.v[0] * b.v[0] - a.v[1] * b.v[1] - a.v[2] * b.v[2]};
    return r;
}
static lq lq_inv(lq a) { return (lq){{-a.v[0], -a.v[1], -a.v[2]}, a.w}; }
static lq lq_exp(const long double *r)
{
    long double th = sqrtl(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]), k = th > 0 ? sinl(th / 2) / th : 0.5L;
    return (lq){{k * r[0], k * r[1], k * r[2]}, cosl(th / 2)};
}
static void lq_log(lq q, long double *r)
{
    if (q.w < 0) q = (lq){{-q.v[0], -q.v[1], -q.v[2]}, -q.w};
    long double n = sqrtl(q.v[0] * q.v[0] + q.v[1] * q.v[1] + q.v[2] * q.v[2]);
    long double k = n > 0 ? 2 * atan2l(n, q.w) / n : 2 / q.w;
    for (int e = 0; e < 3; e++) r[e] = k * q.v[e];
}
static lq key_lq(const test_clip *c, int j, size_t k)
{
    const long double *u = c->unit[j][k];
    return (lq){{u[0], u[1], u[2]}, u[3]};
}
/* the value of component e (0..2 translation, 3 scale) of key k, or the rotation (e < 0) */
static long double comp(const test_clip *c, int j, size_t k, int e)
{
    return e < 3 ? c->tr[j][3 * k + (size_t)e] : c->sc[j][k];
}
/* the tangent at key k: duration-weighted mean of the neighbouring slopes (one-sided at ends) */
static void spline_tangent(const test_clip *c, int j, size_t k, int e, long double *m)
{
    long double wl = 0, wr = 0, sl[3] = {0}, sr[3] = {0};
    size_t K = c->keys[j];
    if (k > 0) {
        wl = (long double)c->times[j][k] - c->times[j][k - 1];
        if (e < 0) lq_log(lq_mul(lq_inv(key_lq(c, j, k - 1)), key_lq(c, j, k)), sl);
        else sl[0] = comp(c, j, k, e) - comp(c, j, k - 1, e);
        for (int i = 0; i < 3; i++) sl[i] /= wl;
    }
    if (k + 1 < K) {
        wr = (long double)c->times[j][k + 1] - c->times[j][k];
        if (e < 0) lq_log(lq_mul(lq_inv(key_lq(c, j, k)), key_lq(c, j, k + 1)), sr);
        else sr[0] = comp(c, j, k + 1, e) - comp(c, j, k, e);
        for (int i = 0; i < 3; i++) sr[i] /= wr;
    }
    for (int i = 0; i < 3; i++) m[i] = wl + wr > 0 ? (wl * sl[i] + wr * sr[i]) / (wl + wr) : 0;
}
static void oracle_spline(const test_clip *c, int j, size_t k0, size_t k1, long double u, long double *o)
{
    long double v = 1 - u, b[3] = {1 - v * v * v, u * u * (3 - 2 * u), u * u * u};
    lq q = key_lq(c, j, k0);
    if (k1 != k0) {
        long double dt = (long double)c->times[j][k1] - c->times[j][k0], m0[3], m1[3], w[3][3];
        spline_tangent(c, j, k0, -1, m0);
        spline_tangent(c, j, k1, -1, m1);
        long double a1[3], a2[3];
        for (int i = 0; i < 3; i++) w[0][i] = dt * m0[i] / 3, w[2][i] = dt * m1[i] / 3, a1[i] = w[0][i], a2[i] = -w[2][i];
        lq c1 = lq_mul(key_lq(c, j, k0), lq_exp(a1)), c2 = lq_mul(key_lq(c, j, k1), lq_exp(a2));
        lq_log(lq_mul(lq_inv(c1), c2), w[1]);
        for (int s = 0; s < 3; s++) {
            long double r[3];
            for (int i = 0; i < 3; i++) r[i] = b[s] * w[s][i];
            q = lq_mul(q, lq_exp(r));
        }
    }
    long double n = sqrtl(q.v[0] * q.v[0] + q.v[1] * q.v[1] + q.v[2] * q.v[2] + q.w * q.w);
    for (int e = 0; e < 3; e++) o[e] = q.v[e] / n;
    o[3] = q.w / n;
    int ht = j % 3 != 0, hs = j % 4 == 1;
    for (int e = 0; e < 4; e++) {
        int have = e < 3 ? ht : hs;
        long double r = e < 3 ? 0 : 1;
        if (have) {
            long double p0 = comp(c, j, k0, e), p1 = comp(c, j, k1, e);
            if (k1 == k0) {
                r = p0;
            } else {
                long double dt = (long double)c->times[j][k1] - c->times[j][k0], m0[3], m1[3];
                spline_tangent(c, j, k0, e, m0);
                spline_tangent(c, j, k1, e, m1);
                long double P1 = p0 + dt * m0[0] / 3, P2 = p1 - dt * m1[0] / 3;
                r = v * v * v * p0 + 3 * u * v * v * P1 + 3 * u * u * v * P2 + u * u * u * p1;
            }
        }
        o[4 + e] = r;
    }
}

/* rotation (4), translation (3), scale (1) of track j at time t */
static void oracle_sample(const test_clip *c, int j, float time, qb_sample_mode m, long double *o)
{
    float t = oracle_time(c, j, time, m.wrap == QB_WRAP_LOOP);
    size_t K = c->keys[j], k0 = 0;
    while (k0 + 1 < K && c->times[j][k0 + 1] <= t) k0++;
    size_t k1 = k0 + 1 < K ? k0 + 1 : k0;
    float t0 = c->times[j][k0], t1 = c->times[j][k1];
    float a = t1 > t0 ? (t - t0) / (t1 - t0) : 0.0f;
    const long double *q0 = c->unit[j][k0], *q1 = c->unit[j][k1];
    if (m.interp == QB_INTERP_SPLINE) {
        oracle_spline(c, j, k0, k1, a, o);
        return;
    }
    if (m.interp == QB_INTERP_NLERP) {
        long double r[4], n = 0;
        for (int e = 0; e < 4; e++) r[e] = q0[e] + a * (q1[e] - q0[e]), n += r[e] * r[e];
        for (int e = 0; e < 4; e++) o[e] = r[e] / sqrtl(n);
    } else {
        long double d = 0, s[4], df[4], ss = 0, dd = 0;
        for (int e = 0; e < 4; e++) d += q0[e] * q1[e];
        for (int e = 0; e < 4; e++) s[e] = q1[e] + q0[e], df[e] = q1[e] - q0[e];
        for (int e = 0; e < 4; e++) ss += s[e] * s[e], dd += df[e] * df[e];
        long double th = 2 * atan2l(sqrtl(dd), sqrtl(ss));
        if (th < 1e-12L) {
            for (int e = 0; e < 4; e++) o[e] = q0[e];
        } else {
            long double c0 = sinl((1 - a) * th) / sinl(th), c1 = sinl(a * th) / sinl(th);
            for (int e = 0; e < 4; e++) o[e] = c0 * q0[e] + c1 * q1[e];
        }
    }
    int ht = j % 3 != 0, hs = j % 4 == 1;
    for (int e = 0; e < 3; e++)
        o[4 + e] = ht ? c->tr[j][3 * k0 + e] + (long double)a * ((long double)c->tr[j][3 * k1 + e] - c->tr[j][3 * k0 + e]) : 0;
    o[7] = hs ? c->sc[j][k0] + (long double)a * ((long double)c->sc[j][k1] - c->sc[j][k0]) : 1;
}

typedef struct {
    float *r[4], *t[3], *s;
    float *block;
} pose_buf;

static pose_buf pose_alloc(size_t n, int skew)
{
    pose_buf p;
    size_t stride = n + 32;
    p.block = calloc(8 * stride, sizeof(float));
    for (int k = 0; k < 4; k++) p.r[k] = p.block + k * stride + skew;
    for (int k = 0; k < 3; k++) p.t[k] = p.block + (4 + k) * stride + skew;
    p.s = p.block + 7 * stride + skew;
    return p;
}

static qb_pose_soa pose_out(pose_buf *p)
{
    return (qb_pose_soa){{p->r[0], p->r[1], p->r[2], p->r[3]}, {p->t[0], p->t[1], p->t[2]}, p->s};
}

static qb_const_pose_soa pose_in(const pose_buf *p, int with_scale)
{
    return (qb_const_pose_soa){{p->r[0], p->r[1], p->r[2], p->r[3]},
                               {p->t[0], p->t[1], p->t[2]}, with_scale ? p->s : NULL};
}

static double tol_of(qb_sample_mode m, qb_accuracy acc)
{
    return m.interp == QB_INTERP_NLERP ? 1e-6 : acc == QB_ACCURACY_HIGH ? 1e-6 : 2.5e-6;
}

static void check_elem(const char *what, int j, float time, const pose_buf *p, size_t i,
                       const long double *ref, double tol)
{
    float got[8] = {p->r[0][i], p->r[1][i], p->r[2][i], p->r[3][i], p->t[0][i], p->t[1][i], p->t[2][i], p->s[i]};
    for (int e = 0; e < 8; e++) {
        double err = fabs((double)(got[e] - ref[e]));
        double lim = e < 4 ? tol : 2e-6 * 10;
        if (!(err <= lim))
            fail_msg("%s: track %d time %.9g component %d: got %.9g, oracle %.9Lg (err %.3g > %.3g)", what, j,
                     (double)time, e, (double)got[e], ref[e], err, lim);
    }
}

static const qb_sample_mode modes[] = {
    {QB_INTERP_NLERP, QB_WRAP_CLAMP}, {QB_INTERP_NLERP, QB_WRAP_LOOP},
    {QB_INTERP_SLERP, QB_WRAP_CLAMP}, {QB_INTERP_SLERP, QB_WRAP_LOOP},
    {QB_INTERP_SPLINE, QB_WRAP_CLAMP}, {QB_INTERP_SPLINE, QB_WRAP_LOOP}};

static int same_bits(const float *a, const float *b, size_t n) { return memcmp(a, b, n * sizeof(float)) == 0; }

/* sample_clip with and without a cursor (playback forwards, then random seeks) */
static void test_sample_clip(void **state)
{
    qb_backend b = (qb_backend)(intptr_t)*state;
    if (!qb_backend_available(b)) skip();
    for (int acc = 0; acc < 2; acc++) {
        qb_context *ctx = make_ctx(b, (qb_accuracy)acc, 0);
        test_clip *c = calloc(1, sizeof *c);
        make_clip(ctx, c, 77 + (uint64_t)b);
        pose_buf p = pose_alloc(CLIP_TRACKS, 0), q = pose_alloc(CLIP_TRACKS, 3);
        for (size_t mi = 0; mi < sizeof modes / sizeof modes[0]; mi++) {
            qb_sample_mode m = modes[mi];
            if (acc && m.interp != QB_INTERP_SLERP) continue;
            qb_sample_cursor *cur = NULL;
            assert_int_equal(qb_sample_cursor_create(c->clip, &cur), QB_OK);
            uint64_t s = 5;
            for (int step = 0; step < 400; step++) {
                /* forward playback at 60 Hz over [-0.5, 6], then random seeks, exact key times */
                float t = step < 200 ? -0.5f + (float)step / 60.0f * 1.9f
                          : step < 300 ? (float)urand(&s, -3, 7)
                                       : c->times[step % CLIP_TRACKS][(size_t)step % c->keys[step % CLIP_TRACKS]];
                assert_int_equal(qb_sample_clip(ctx, c->clip, t, m, cur, pose_out(&p)), QB_OK);
                assert_int_equal(qb_sample_clip(ctx, c->clip, t, m, NULL, pose_out(&q)), QB_OK);
                for (int k = 0; k < 4; k++)
                    if (!same_bits(p.r[k], q.r[k], CLIP_TRACKS)) fail_msg("cursor changes the result at t = %g", (double)t);
                for (int j = 0; j < CLIP_TRACKS; j++) {
                    long double ref[8];
                    oracle_sample(c, j, t, m, ref);
                    check_elem("qb_sample_clip", j, t, &p, (size_t)j, ref, tol_of(m, (qb_accuracy)acc));
                }
            }
            qb_sample_cursor_destroy(cur);
        }
        free(p.block), free(q.block);
        qb_clip_destroy(c->clip);
        free(c);
        qb_context_destroy(ctx);
    }
}

/* track_sample: tails 0..67, misaligned outputs, sorted and shuffled times, bit-identical to
 * the same track sampled by qb_sample_clip at each time, and to the scalar-free big batch */
static void test_track_sample(void **state)
{
    qb_backend b = (qb_backend)(intptr_t)*state;
    if (!qb_backend_available(b)) skip();
    for (int acc = 0; acc < 2; acc++) {
        qb_context *ctx = make_ctx(b, (qb_accuracy)acc, 0);
        test_clip *c = calloc(1, sizeof *c);
        make_clip(ctx, c, 1234);
        const size_t N = 1500;
        float *times = malloc(N * sizeof(float));
        pose_buf big = pose_alloc(N, 0), small = pose_alloc(N, 1), one = pose_alloc(CLIP_TRACKS, 0);
        for (size_t mi = 0; mi < 4; mi++) {
            qb_sample_mode m = modes[mi];
            if (acc && m.interp != QB_INTERP_SLERP) continue;
            for (int j = 0; j < CLIP_TRACKS; j += 3) {
                uint64_t s = (uint64_t)j + 9;
                for (size_t i = 0; i < N; i++)
                    times[i] = i < N / 2 ? -0.3f + 5.0f * (float)i / (float)N : (float)urand(&s, -4, 8);
                assert_int_equal(qb_track_sample(ctx, c->clip, (size_t)j, times, N, m, pose_out(&big)), QB_OK);
                for (size_t i = 0; i < N; i += 7) {
                    long double ref[8];
                    oracle_sample(c, j, times[i], m, ref);
                    check_elem("qb_track_sample", j, times[i], &big, i, ref, tol_of(m, (qb_accuracy)acc));
                    assert_int_equal(qb_sample_clip(ctx, c->clip, times[i], m, NULL, pose_out(&one)), QB_OK);
                    for (int k = 0; k < 4; k++)
                        if (one.r[k][j] != big.r[k][i])
                            fail_msg("track %d time %g: qb_track_sample and qb_sample_clip differ", j, (double)times[i]);
                }
                for (size_t n = 0; n <= 67; n++) {
                    size_t from = (size_t)j * 11 % 700;
                    assert_int_equal(qb_track_sample(ctx, c->clip, (size_t)j, times + from, n, m, pose_out(&small)), QB_OK);
                    for (int k = 0; k < 4; k++)
                        if (!same_bits(small.r[k], big.r[k] + from, n)) fail_msg("tail n = %zu differs (track %d)", n, j);
                    for (int k = 0; k < 3; k++)
                        if (!same_bits(small.t[k], big.t[k] + from, n)) fail_msg("tail n = %zu translation differs", n);
                }
            }
        }
        free(times);
        free(big.block), free(small.block), free(one.block);
        qb_clip_destroy(c->clip);
        free(c);
        qb_context_destroy(ctx);
    }
}

/* instance i of a crowd of N (layout of qb_sample_clip_instances) is bit-identical to
 * qb_sample_clip of its clip at its time */
static void crowd_matches_single(qb_context *ctx, const qb_clip *clip, float time, qb_sample_mode m, pose_buf *one,
                                 const pose_buf *crowd, size_t N, size_t i)
{
    assert_int_equal(qb_sample_clip(ctx, clip, time, m, NULL, pose_out(one)), QB_OK);
    for (int j = 0; j < CLIP_TRACKS; j++) {
        size_t e = (size_t)j * N + i;
        float a[8] = {one->r[0][j], one->r[1][j], one->r[2][j], one->r[3][j], one->t[0][j], one->t[1][j], one->t[2][j], one->s[j]};
        float g[8] = {crowd->r[0][e], crowd->r[1][e], crowd->r[2][e], crowd->r[3][e], crowd->t[0][e], crowd->t[1][e],
                      crowd->t[2][e], crowd->s[e]};
        if (!same_bits(a, g, 8)) fail_msg("crowd of %zu: instance %zu track %d differs from qb_sample_clip", N, i, j);
    }
}

/* a crowd: bit-identical to qb_sample_clip of each instance, every instance count 0..40 */
static void test_sample_instances(void **state)
{
    qb_backend b = (qb_backend)(intptr_t)*state;
    if (!qb_backend_available(b)) skip();
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 0);
    test_clip *c = calloc(1, sizeof *c);
    make_clip(ctx, c, 555);
    uint64_t s = 3;
    pose_buf one = pose_alloc(CLIP_TRACKS, 0);
    for (size_t N = 0; N <= 40; N += N < 18 ? 1 : 11) {
        float times[40];
        for (size_t i = 0; i < N; i++) times[i] = (float)urand(&s, -1, 4);
        pose_buf crowd = pose_alloc(CLIP_TRACKS * N, 1);
        for (size_t mi = 0; mi < sizeof modes / sizeof modes[0]; mi++) {
            assert_int_equal(qb_sample_clip_instances(ctx, c->clip, times, N, modes[mi], pose_out(&crowd)), QB_OK);
            for (size_t i = 0; i < N; i++) crowd_matches_single(ctx, c->clip, times[i], modes[mi], &one, &crowd, N, i);
        }
        free(crowd.block);
    }
    free(one.block);
    qb_clip_destroy(c->clip);
    free(c);
    qb_context_destroy(ctx);
}

/* a crowd of three clips of one skeleton, in runs and interleaved: bit-identical to
 * qb_sample_clip of each instance's own clip; mismatched or NULL clips refused */
static void test_sample_clips_instances(void **state)
{
    qb_backend b = (qb_backend)(intptr_t)*state;
    if (!qb_backend_available(b)) skip();
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 0);
    test_clip *c = calloc(3, sizeof *c);
    for (int k = 0; k < 3; k++) make_clip(ctx, &c[k], 700 + (uint64_t)k);
    uint64_t s = 9;
    pose_buf one = pose_alloc(CLIP_TRACKS, 0);
    for (size_t N = 0; N <= 40; N += N < 18 ? 1 : 11) {
        float times[40];
        const qb_clip *clips[40];
        for (size_t i = 0; i < N; i++) {
            times[i] = (float)urand(&s, -1, 4);
            /* runs of a few instances, then a random clip each */
            clips[i] = c[i < N / 2 ? (i / 5) % 3 : qbt_next(&s) % 3].clip;
        }
        pose_buf crowd = pose_alloc(CLIP_TRACKS * N, 1);
        for (size_t mi = 0; mi < sizeof modes / sizeof modes[0]; mi++) {
            assert_int_equal(qb_sample_clips_instances(ctx, clips, times, N, modes[mi], pose_out(&crowd)), QB_OK);
            for (size_t i = 0; i < N; i++) crowd_matches_single(ctx, clips[i], times[i], modes[mi], &one, &crowd, N, i);
        }
        free(crowd.block);
    }
    /* one skeleton: a clip with another track count, or NULL, is refused, naming the instance */
    float t2[2] = {0, 0};
    qb_track_desc d = {1, t2, (float[4]){0, 0, 0, 1}, NULL, NULL};
    qb_clip *small;
    assert_int_equal(qb_clip_create(ctx, &d, 1, 1.0f, &small), QB_OK);
    const qb_clip *bad[2] = {c[0].clip, small};
    assert_int_equal(qb_sample_clips_instances(ctx, bad, t2, 2, modes[0], pose_out(&one)), QB_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(qb_context_last_error(ctx), "clips[1]"));
    bad[1] = NULL;
    assert_int_equal(qb_sample_clips_instances(ctx, bad, t2, 2, modes[0], pose_out(&one)), QB_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(qb_context_last_error(ctx), "clips[1] is NULL"));
    qb_clip_destroy(small);
    free(one.block);
    for (int k = 0; k < 3; k++) qb_clip_destroy(c[k].clip);
    free(c);
    qb_context_destroy(ctx);
}

/* ---- local to model ---------------------------------------------------------------------- */

static void random_skeleton(uint64_t *s, int16_t *par, size_t J)
{
    for (size_t j = 0; j < J; j++)
        par[j] = j == 0 || qbt_next(s) % 9 == 0 ? -1 : (int16_t)(j - 1 - qbt_next(s) % (j < 4 ? j : 4));
}

static void random_pose(uint64_t *s, pose_buf *p, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        double q[4];
        qbt_random_quat(s, q);
        for (int k = 0; k < 4; k++) p->r[k][i] = (float)q[k];
        for (int k = 0; k < 3; k++) p->t[k][i] = (float)urand(s, -1, 1);
        p->s[i] = (float)urand(s, 0.8, 1.25);
    }
}

/* long-double local-to-model of instance i (element (j, i) at j * N + i) */
static void oracle_l2m(const int16_t *par, size_t J, size_t N, size_t i, const pose_buf *l, int scale,
                       long double (*o)[8])
{
    for (size_t j = 0; j < J; j++) {
        size_t e = j * N + i;
        long double L[8] = {l->r[0][e], l->r[1][e], l->r[2][e], l->r[3][e], l->t[0][e], l->t[1][e], l->t[2][e],
                            scale ? l->s[e] : 1};
        if (par[j] < 0) {
            memcpy(o[j], L, sizeof L);
            continue;
        }
        const long double *P = o[par[j]];
        long double x = P[0], y = P[1], z = P[2], w = P[3];
        o[j][0] = w * L[0] + x * L[3] + y * L[2] - z * L[1];
        o[j][1] = w * L[1] - x * L[2] + y * L[3] + z * L[0];
        o[j][2] = w * L[2] + x * L[1] - y * L[0] + z * L[3];
        o[j][3] = w * L[3] - x * L[0] - y * L[1] - z * L[2];
        long double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
        for (int r = 0; r < 3; r++)
            o[j][4 + r] = P[4 + r] + P[7] * (R[3 * r] * L[4] + R[3 * r + 1] * L[5] + R[3 * r + 2] * L[6]);
        o[j][7] = P[7] * L[7];
    }
}

static void test_l2m(void **state)
{
    qb_backend b = (qb_backend)(intptr_t)*state;
    if (!qb_backend_available(b)) skip();
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 1);
    enum { JMAX = 600 };
    int16_t par[JMAX];
    uint64_t s = 99;
    /* 71 joints: every batch size; 600 (single instance): parents in an earlier chunk of the
     * single-instance kernel's 256-joint records */
    static const size_t Ns[] = {1, 2, 3, 5, 15, 16, 17, 31, 33, 40, 1, 3};
    long double (*ref)[8] = malloc(JMAX * sizeof *ref);
    for (size_t ni = 0; ni < sizeof Ns / sizeof Ns[0]; ni++) {
        const size_t N = Ns[ni], J = ni < 10 ? 71 : JMAX;
        if (ni == 0 || ni == 10) random_skeleton(&s, par, J);
        for (int scale = 0; scale < 2; scale++) {
            pose_buf l = pose_alloc(J * N, 0), m = pose_alloc(J * N, 1);
            random_pose(&s, &l, J * N);
            qb_pose_soa mo = pose_out(&m);
            if (!scale) mo.scale = NULL;
            qb_status st = N == 1 ? qb_local_to_model(ctx, par, J, pose_in(&l, scale), mo)
                                  : qb_local_to_model_batch(ctx, par, J, N, pose_in(&l, scale), mo);
            if (st != QB_OK) fail_msg("%s", qb_context_last_error(ctx));
            for (size_t i = 0; i < N; i++) {
                oracle_l2m(par, J, N, i, &l, scale, ref);
                for (size_t j = 0; j < J; j++) {
                    size_t e = j * N + i;
                    float got[8] = {m.r[0][e], m.r[1][e], m.r[2][e], m.r[3][e], m.t[0][e], m.t[1][e], m.t[2][e],
                                    scale ? m.s[e] : 1};
                    for (int k = 0; k < 8; k++) {
                        double lim = k < 4 ? 4e-6 : 2e-5 * (1 + fabsl(ref[j][k]));
                        if (!(fabs((double)(got[k] - ref[j][k])) <= lim))
                            fail_msg("l2m N=%zu joint %zu instance %zu comp %d: %.9g vs %.9Lg", N, j, i, k,
                                     (double)got[k], ref[j][k]);
                    }
                }
            }
            /* in place gives the same bits */
            if (N == 17) {
                pose_buf c2 = pose_alloc(J * N, 0);
                for (int k = 0; k < 8; k++) memcpy(c2.block + k * (J * N + 32), l.block + k * (J * N + 32), J * N * sizeof(float));
                qb_pose_soa io = pose_out(&c2);
                if (!scale) io.scale = NULL;
                assert_int_equal(qb_local_to_model_batch(ctx, par, J, N, pose_in(&c2, scale), io), QB_OK);
                for (int k = 0; k < 4; k++) assert_true(same_bits(c2.r[k], m.r[k], J * N));
                free(c2.block);
            }
            free(l.block), free(m.block);
        }
    }
    free(ref);
    qb_context_destroy(ctx);
}

/* ---- skinning ---------------------------------------------------------------------------- */

#define SK_JOINTS 50

typedef struct {
    float pos[3], pad0, nrm[3];
    uint16_t j[8];
    float w[8];
} aos_vertex; /* an engine-like interleaved vertex: 68 bytes, attributes at odd offsets */

typedef struct {
    size_t n;
    int k;
    float *px, *py, *pz, *nx, *ny, *nz; /* SoA */
    uint16_t *jx;
    float *wt;
    aos_vertex *aos;
} skin_data;

static void make_skin(uint64_t *s, skin_data *d, size_t n, int k)
{
    d->n = n, d->k = k;
    float *f = calloc(6 * (n + 8), sizeof(float));
    d->px = f + 1, d->py = f + (n + 8) + 2, d->pz = f + 2 * (n + 8) + 3; /* misaligned */
    d->nx = f + 3 * (n + 8), d->ny = f + 4 * (n + 8) + 1, d->nz = f + 5 * (n + 8) + 1;
    d->jx = calloc(n * (size_t)k + 1, sizeof(uint16_t));
    d->wt = calloc(n * (size_t)k + 1, sizeof(float));
    d->aos = calloc(n + 1, sizeof(aos_vertex));
    for (size_t v = 0; v < n; v++) {
        double sum = 0, w[8];
        for (int i = 0; i < k; i++) w[i] = urand(s, 0.01, 1), sum += w[i];
        for (int i = 0; i < k; i++) {
            d->jx[v * (size_t)k + (size_t)i] = (uint16_t)(qbt_next(s) % SK_JOINTS);
            d->wt[v * (size_t)k + (size_t)i] = (float)(w[i] / sum);
        }
        double nv[3] = {urand(s, -1, 1), urand(s, -1, 1), urand(s, -1, 1)};
        double nn = sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
        d->px[v] = (float)urand(s, -2, 2), d->py[v] = (float)urand(s, -2, 2), d->pz[v] = (float)urand(s, -2, 2);
        d->nx[v] = (float)(nv[0] / nn), d->ny[v] = (float)(nv[1] / nn), d->nz[v] = (float)(nv[2] / nn);
        aos_vertex *a = &d->aos[v];
        a->pos[0] = d->px[v], a->pos[1] = d->py[v], a->pos[2] = d->pz[v];
        a->nrm[0] = d->nx[v], a->nrm[1] = d->ny[v], a->nrm[2] = d->nz[v];
        for (int i = 0; i < k; i++) a->j[i] = d->jx[v * (size_t)k + (size_t)i], a->w[i] = d->wt[v * (size_t)k + (size_t)i];
    }
}

static void free_skin(skin_data *d)
{
    free(d->px - 1), free(d->jx), free(d->wt), free(d->aos);
}

/* desc for vertices [from, from + n) of d, SoA or AoS; outputs in o (6 SoA arrays or AoS) */
static qb_skin_desc skin_desc(const skin_data *d, size_t from, size_t n, int aos, int normals,
                              float *const *o, aos_vertex *oa)
{
    qb_skin_desc s = {.vertex_count = n, .influences = d->k};
    if (aos) {
        const aos_vertex *a = d->aos + from;
        s.joints = a->j, s.joint_stride = sizeof *a, s.weights = a->w, s.weight_stride = sizeof *a;
        s.positions = (qb_attr3){&a->pos[0], &a->pos[1], &a->pos[2], sizeof *a};
        if (normals) s.normals = (qb_attr3){&a->nrm[0], &a->nrm[1], &a->nrm[2], sizeof *a};
        s.out_positions = (qb_attr3_out){&oa->pos[0], &oa->pos[1], &oa->pos[2], sizeof *oa};
        s.out_normals = (qb_attr3_out){&oa->nrm[0], &oa->nrm[1], &oa->nrm[2], sizeof *oa};
    } else {
        s.joints = d->jx + from * (size_t)d->k, s.joint_stride = 2 * (size_t)d->k;
        s.weights = d->wt + from * (size_t)d->k, s.weight_stride = 4 * (size_t)d->k;
        s.positions = (qb_attr3){d->px + from, d->py + from, d->pz + from, 4};
        if (normals) s.normals = (qb_attr3){d->nx + from, d->ny + from, d->nz + from, 4};
        s.out_positions = (qb_attr3_out){o[0], o[1], o[2], 4};
        s.out_normals = (qb_attr3_out){o[3], o[4], o[5], 4};
    }
    return s;
}

static void random_palettes(uint64_t *s, float *mat, float *dq)
{
    for (int j = 0; j < SK_JOINTS; j++) {
        double q[4], t[3] = {urand(s, -1, 1), urand(s, -1, 1), urand(s, -1, 1)};
        qbt_random_quat(s, q);
        double x = q[0], y = q[1], z = q[2], w = q[3], sc = urand(s, 0.9, 1.1);
        double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                       2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                       2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
        for (int r = 0; r < 3; r++) {
            for (int c = 0; c < 3; c++) mat[12 * j + 4 * r + c] = (float)(sc * R[3 * r + c]);
            mat[12 * j + 4 * r + 3] = (float)t[r];
        }
        for (int e = 0; e < 4; e++) dq[8 * j + e] = (float)q[e];
        dq[8 * j + 4] = (float)(0.5 * (w * t[0] + t[1] * z - t[2] * y));
        dq[8 * j + 5] = (float)(0.5 * (w * t[1] + t[2] * x - t[0] * z));
        dq[8 * j + 6] = (float)(0.5 * (w * t[2] + t[0] * y - t[1] * x));
        dq[8 * j + 7] = (float)(-0.5 * (t[0] * x + t[1] * y + t[2] * z));
    }
}

/* the skinning tests' start: the backend of the test's state (skipped where the machine
 * lacks it), a HIGH context on it, and random palettes from seed s */
static qb_context *skin_setup(void **state, uint64_t *s, float *mat, float *dq)
{
    qb_backend b = (qb_backend)(intptr_t)*state;
    if (!qb_backend_available(b)) skip();
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 0);
    random_palettes(s, mat, dq);
    return ctx;
}

/* long-double skinning of one vertex: out[0..2] position, out[3..5] normal */
static void oracle_skin(int dqs, const float *pal, const uint16_t *jx, const float *w, int k, const float *p,
                        const float *nrm, long double *out)
{
    if (!dqs) {
        long double M[12] = {0};
        for (int i = 0; i < k; i++)
            for (int e = 0; e < 12; e++) M[e] += (long double)w[i] * pal[12 * jx[i] + e];
        for (int r = 0; r < 3; r++) {
            out[r] = M[4 * r] * p[0] + M[4 * r + 1] * p[1] + M[4 * r + 2] * p[2] + M[4 * r + 3];
            out[3 + r] = M[4 * r] * nrm[0] + M[4 * r + 1] * nrm[1] + M[4 * r + 2] * nrm[2];
        }
        return;
    }
    int best = 0;
    for (int i = 1; i < k; i++)
        if (w[i] > w[best]) best = i;
    const float *B = pal + 8 * jx[best];
    long double b[8] = {0};
    for (int i = 0; i < k; i++) {
        const float *D = pal + 8 * jx[i];
        long double d = (long double)D[0] * B[0] + (long double)D[1] * B[1] + (long double)D[2] * B[2] + (long double)D[3] * B[3];
        for (int e = 0; e < 8; e++) b[e] += (d < 0 ? -1 : 1) * (long double)w[i] * D[e];
    }
    long double n = sqrtl(b[0] * b[0] + b[1] * b[1] + b[2] * b[2] + b[3] * b[3]);
    for (int e = 0; e < 8; e++) b[e] /= n;
    long double x = b[0], y = b[1], z = b[2], ww = b[3];
    long double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - ww * z), 2 * (x * z + ww * y),
                        2 * (x * y + ww * z), 1 - 2 * (x * x + z * z), 2 * (y * z - ww * x),
                        2 * (x * z - ww * y), 2 * (y * z + ww * x), 1 - 2 * (x * x + y * y)};
    /* t = 2 d r̄ (vector part) */
    long double t[3] = {2 * (ww * b[4] - b[7] * x + (y * b[6] - z * b[5])),
                        2 * (ww * b[5] - b[7] * y + (z * b[4] - x * b[6])),
                        2 * (ww * b[6] - b[7] * z + (x * b[5] - y * b[4]))};
    for (int r = 0; r < 3; r++) {
        out[r] = R[3 * r] * p[0] + R[3 * r + 1] * p[1] + R[3 * r + 2] * p[2] + t[r];
        out[3 + r] = R[3 * r] * nrm[0] + R[3 * r + 1] * nrm[1] + R[3 * r + 2] * nrm[2];
    }
}

static void read_out(int aos, float *const *o, const aos_vertex *oa, size_t v, float *g)
{
    if (aos) {
        for (int c = 0; c < 3; c++) g[c] = oa[v].pos[c], g[3 + c] = oa[v].nrm[c];
    } else {
        for (int c = 0; c < 6; c++) g[c] = o[c][v];
    }
}

static void test_skin(void **state)
{
    uint64_t s = 4242;
    float mat[12 * SK_JOINTS], dq[8 * SK_JOINTS];
    qb_context *ctx = skin_setup(state, &s, mat, dq);
    const size_t N = 900; /* >= 16 x joints: the padded-palette path of qb_skin_lbs */
    float *obuf = calloc(6 * (N + 8), sizeof(float)), *tbuf = calloc(6 * (N + 8), sizeof(float));
    float *o[6], *to[6];
    for (int c = 0; c < 6; c++) o[c] = obuf + (size_t)c * (N + 8), to[c] = tbuf + (size_t)c * (N + 8) + 1;
    aos_vertex *oa = calloc(N + 1, sizeof *oa), *ta = calloc(N + 1, sizeof *ta);
    for (int k = 1; k <= 8; k++) {
        skin_data d;
        make_skin(&s, &d, N, k);
        for (int dqs = 0; dqs < 2; dqs++)
            for (int aos = 0; aos < 2; aos++)
                for (int normals = 0; normals < 2; normals++) {
                    const float *pal = dqs ? dq : mat;
                    qb_skin_desc sd = skin_desc(&d, 0, N, aos, normals, o, oa);
                    qb_status st = dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &sd) : qb_skin_lbs(ctx, pal, SK_JOINTS, &sd);
                    if (st != QB_OK) fail_msg("%s", qb_context_last_error(ctx));
                    for (size_t v = 0; v < N; v++) {
                        long double ref[6];
                        float g[6], p[3] = {d.px[v], d.py[v], d.pz[v]}, nr[3] = {d.nx[v], d.ny[v], d.nz[v]};
                        oracle_skin(dqs, pal, d.jx + v * (size_t)k, d.wt + v * (size_t)k, k, p, nr, ref);
                        read_out(aos, o, oa, v, g);
                        for (int c = 0; c < (normals ? 6 : 3); c++)
                            if (!(fabsl(g[c] - ref[c]) <= 3e-6L * (1 + fabsl(ref[c]))))
                                fail_msg("%s k=%d %s%s vertex %zu comp %d: %.9g vs %.9Lg", dqs ? "dqs" : "lbs", k,
                                         aos ? "aos" : "soa", normals ? "+normals" : "", v, c, (double)g[c], ref[c]);
                    }
                    /* tails at a shifted position are bit-identical to the big batch */
                    for (size_t n = 0; n <= 35; n++) {
                        size_t from = 3 + n;
                        qb_skin_desc td = skin_desc(&d, from, n, aos, normals, to, ta);
                        st = dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &td) : qb_skin_lbs(ctx, pal, SK_JOINTS, &td);
                        assert_int_equal(st, QB_OK);
                        for (size_t v = 0; v < n; v++) {
                            float g1[6], g2[6];
                            read_out(aos, o, oa, from + v, g1);
                            read_out(aos, to, ta, v, g2);
                            if (!same_bits(g1, g2, normals ? 6 : 3))
                                fail_msg("%s k=%d tail n=%zu vertex %zu differs", dqs ? "dqs" : "lbs", k, n, v);
                        }
                    }
                }
        free_skin(&d);
    }
    free(obuf), free(tbuf), free(oa), free(ta);
    qb_context_destroy(ctx);
}

/* two threads (and all cores) give the same bits as one, for skinning and crowds */
static void test_threads(void **state)
{
    qb_backend b = (qb_backend)(intptr_t)*state;
    if (!qb_backend_available(b)) skip();
    qb_options p1 = {.backend = b}, p2 = {.backend = b, .threads = 2}, pa = {.backend = b, .threads = QB_THREADS_ALL};
    qb_context *c1, *c2, *ca;
    assert_int_equal(qb_context_create(&p1, &c1), QB_OK);
    assert_int_equal(qb_context_create(&p2, &c2), QB_OK);
    assert_int_equal(qb_context_create(&pa, &ca), QB_OK);
    uint64_t s = 11;
    float mat[12 * SK_JOINTS], dq[8 * SK_JOINTS];
    random_palettes(&s, mat, dq);
    const size_t N = 20011;
    skin_data d;
    make_skin(&s, &d, N, 4);
    float *ob1 = calloc(6 * (N + 8), sizeof(float)), *ob2 = calloc(6 * (N + 8), sizeof(float));
    float *o1[6], *o2[6];
    for (int c = 0; c < 6; c++) o1[c] = ob1 + (size_t)c * (N + 8), o2[c] = ob2 + (size_t)c * (N + 8);
    for (int dqs = 0; dqs < 2; dqs++) {
        qb_skin_desc s1 = skin_desc(&d, 0, N, 0, 1, o1, NULL), s2 = skin_desc(&d, 0, N, 0, 1, o2, NULL);
        assert_int_equal(dqs ? qb_skin_dqs(c1, dq, SK_JOINTS, &s1) : qb_skin_lbs(c1, mat, SK_JOINTS, &s1), QB_OK);
        for (int t = 0; t < 2; t++) {
            qb_context *c = t ? ca : c2;
            assert_int_equal(dqs ? qb_skin_dqs(c, dq, SK_JOINTS, &s2) : qb_skin_lbs(c, mat, SK_JOINTS, &s2), QB_OK);
            for (int k = 0; k < 6; k++)
                if (!same_bits(o1[k], o2[k], N)) fail_msg("%s: threads change the result", dqs ? "dqs" : "lbs");
        }
    }
    free(ob1), free(ob2);
    free_skin(&d);
    /* crowd local-to-model */
    const size_t J = 30, I = 1000;
    int16_t par[30];
    random_skeleton(&s, par, J);
    pose_buf l = pose_alloc(J * I, 0), m1 = pose_alloc(J * I, 0), m2 = pose_alloc(J * I, 0);
    random_pose(&s, &l, J * I);
    assert_int_equal(qb_local_to_model_batch(c1, par, J, I, pose_in(&l, 1), pose_out(&m1)), QB_OK);
    assert_int_equal(qb_local_to_model_batch(ca, par, J, I, pose_in(&l, 1), pose_out(&m2)), QB_OK);
    assert_true(same_bits(m1.block, m2.block, 8 * (J * I + 32)));
    free(l.block), free(m1.block), free(m2.block);
    qb_context_destroy(c1), qb_context_destroy(c2), qb_context_destroy(ca);
}

/* ---- the bent two-bone tube, through the whole per-frame pipeline ----------------------- */

/*
 * Bone 0 runs from the origin along +x, bone 1 from (L, 0, 0) along +x; the clip bends bone 1
 * by theta about z at its root. A ring of the tube at x with radius r, p = (x, r cos f, r sin f):
 *   x < L, all bone 0:   unchanged;
 *   x > L, all bone 1:   rotated by theta about the z axis through (L, 0, 0):
 *                        (L + (x - L) cos th - r cos f sin th, (x - L) sin th + r cos f cos th, r sin f);
 *   x = L, 50/50:        LBS, the average of the two: (L - r cos f sin th / 2, r cos f (1 + cos th) / 2, r sin f);
 *                        DQS, the rotation by theta / 2 about the same axis:
 *                        (L - r cos f sin(th/2), r cos f cos(th/2), r sin f).
 */
static void test_tube(void **state)
{
    qb_backend b = (qb_backend)(intptr_t)*state;
    if (!qb_backend_available(b)) skip();
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 1);
    const float L = 2.0f, r = 0.3f;
    const double th = 1.2; /* bent at t = 1 */
    float times[2] = {0, 1};
    float rot0[8] = {0, 0, 0, 1, 0, 0, 0, 1};
    float rot1[8] = {0, 0, 0, 1, 0, 0, (float)sin(th / 2), (float)cos(th / 2)};
    float tr0[6] = {0}, tr1[6] = {L, 0, 0, L, 0, 0};
    qb_track_desc tracks[2] = {{2, times, rot0, tr0, NULL}, {2, times, rot1, tr1, NULL}};
    qb_clip *clip;
    assert_int_equal(qb_clip_create(ctx, tracks, 2, 0, &clip), QB_OK);
    pose_buf local = pose_alloc(2, 0), model = pose_alloc(2, 0), bind = pose_alloc(2, 0);
    qb_pose_soa lo = pose_out(&local);
    lo.scale = NULL;
    assert_int_equal(qb_sample_clip(ctx, clip, 1.0f, (qb_sample_mode){QB_INTERP_SLERP, QB_WRAP_CLAMP}, NULL, lo), QB_OK);
    int16_t par[2] = {-1, 0};
    qb_pose_soa mo = pose_out(&model);
    mo.scale = NULL;
    assert_int_equal(qb_local_to_model(ctx, par, 2, pose_in(&local, 0), mo), QB_OK);
    /* inverse bind: bone 0 identity, bone 1 translation (-L, 0, 0) */
    for (int j = 0; j < 2; j++) bind.r[0][j] = bind.r[1][j] = bind.r[2][j] = 0, bind.r[3][j] = 1;
    bind.t[0][0] = 0, bind.t[0][1] = -L;
    float mat[24], dq[16];
    assert_int_equal(qb_palette_matrices(ctx, pose_in(&model, 0), pose_in(&bind, 0), 2, mat), QB_OK);
    assert_int_equal(qb_palette_dual_quats(ctx, pose_in(&model, 0), pose_in(&bind, 0), 2, dq), QB_OK);
    enum { RING = 24, NV = 3 * RING };
    float px[NV], py[NV], pz[NV], ox[NV], oy[NV], oz[NV], w[2 * NV];
    uint16_t jx[2 * NV];
    double ex[2][NV][3];
    for (int v = 0; v < NV; v++) {
        int ring = v / RING;
        double f = 2 * M_PI * (v % RING) / RING, x = ring == 0 ? 0.7 : ring == 1 ? L : L + 1.3;
        px[v] = (float)x, py[v] = (float)(r * cos(f)), pz[v] = (float)(r * sin(f));
        jx[2 * v] = 0, jx[2 * v + 1] = 1;
        w[2 * v] = ring == 0 ? 1.0f : ring == 1 ? 0.5f : 0.0f;
        w[2 * v + 1] = 1.0f - w[2 * v];
        double rc = r * cos(f), rs = r * sin(f);
        for (int m = 0; m < 2; m++) {
            if (ring == 0) ex[m][v][0] = x, ex[m][v][1] = rc, ex[m][v][2] = rs;
            else if (ring == 2)
                ex[m][v][0] = L + (x - L) * cos(th) - rc * sin(th), ex[m][v][1] = (x - L) * sin(th) + rc * cos(th),
                ex[m][v][2] = rs;
            else if (m == 0)
                ex[m][v][0] = L - rc * sin(th) / 2, ex[m][v][1] = rc * (1 + cos(th)) / 2, ex[m][v][2] = rs;
            else
                ex[m][v][0] = L - rc * sin(th / 2), ex[m][v][1] = rc * cos(th / 2), ex[m][v][2] = rs;
        }
    }
    qb_skin_desc sd = {.vertex_count = NV, .influences = 2, .joints = jx, .joint_stride = 4, .weights = w,
                       .weight_stride = 8, .positions = {px, py, pz, 4}, .out_positions = {ox, oy, oz, 4}};
    for (int m = 0; m < 2; m++) {
        qb_status st = m ? qb_skin_dqs(ctx, dq, 2, &sd) : qb_skin_lbs(ctx, mat, 2, &sd);
        if (st != QB_OK) fail_msg("%s", qb_context_last_error(ctx));
        for (int v = 0; v < NV; v++) {
            float g[3] = {ox[v], oy[v], oz[v]};
            for (int c = 0; c < 3; c++)
                if (!(fabs(g[c] - ex[m][v][c]) <= 2e-6))
                    fail_msg("tube %s vertex %d comp %d: %.9g, expected %.9g", m ? "dqs" : "lbs", v, c, (double)g[c],
                             ex[m][v][c]);
        }
    }
    free(local.block), free(model.block), free(bind.block);
    qb_clip_destroy(clip);
    qb_context_destroy(ctx);
}

/* Batches beyond the caches take another path (software prefetch, and streaming stores of
 * aligned SoA outputs, from 2^20 vertices): the same bits as small calls over the
 * same vertices, and the oracle's values on a sample of them */
static void test_skin_big(void **state)
{
    uint64_t s = 99;
    float mat[12 * SK_JOINTS], dq[8 * SK_JOINTS];
    qb_context *ctx = skin_setup(state, &s, mat, dq);
    const size_t N = ((size_t)1 << 20) + 37, PIECE = 4093;
    skin_data d;
    make_skin(&s, &d, N, 4);
    float *o[6], *t[6];
    for (int c = 0; c < 6; c++) o[c] = qb_aligned_alloc(N * sizeof(float)), t[c] = qb_aligned_alloc(PIECE * sizeof(float));
    for (int dqs = 0; dqs < 2; dqs++) {
        const float *pal = dqs ? dq : mat;
        qb_skin_desc sd = skin_desc(&d, 0, N, 0, 1, o, NULL);
        assert_int_equal(dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &sd) : qb_skin_lbs(ctx, pal, SK_JOINTS, &sd), QB_OK);
        for (size_t from = 0; from < N; from += 97 * PIECE) {
            size_t n = N - from < PIECE ? N - from : PIECE;
            qb_skin_desc td = skin_desc(&d, from, n, 0, 1, t, NULL);
            assert_int_equal(dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &td) : qb_skin_lbs(ctx, pal, SK_JOINTS, &td), QB_OK);
            for (int c = 0; c < 6; c++)
                if (!same_bits(o[c] + from, t[c], n))
                    fail_msg("%s: the batch of %zu differs from a call of %zu at vertex %zu, component %d",
                             dqs ? "dqs" : "lbs", N, n, from, c);
            long double ref[6];
            float p[3] = {d.px[from], d.py[from], d.pz[from]}, nr[3] = {d.nx[from], d.ny[from], d.nz[from]};
            oracle_skin(dqs, pal, d.jx + from * 4, d.wt + from * 4, 4, p, nr, ref);
            for (int c = 0; c < 6; c++)
                if (!(fabsl(o[c][from] - ref[c]) <= 3e-6L * (1 + fabsl(ref[c]))))
                    fail_msg("%s vertex %zu comp %d: %.9g vs %.9Lg", dqs ? "dqs" : "lbs", from, c, (double)o[c][from], ref[c]);
        }
    }
    for (int c = 0; c < 6; c++) qb_aligned_free(o[c]), qb_aligned_free(t[c]);
    free_skin(&d);
    qb_context_destroy(ctx);
}

/* ---- guard pages ------------------------------------------------------------------------- */

typedef struct {
    void *map;
    size_t len;
    void *p;
} guarded;

static guarded guarded_alloc(size_t bytes, int at_end)
{
    size_t pg = (size_t)sysconf(_SC_PAGESIZE);
    size_t data = (bytes + pg - 1) / pg * pg + pg;
    guarded g;
    g.len = data + 2 * pg;
    g.map = mmap(NULL, g.len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    assert_true(g.map != MAP_FAILED);
    char *base = g.map;
    assert_int_equal(mprotect(base, pg, PROT_NONE), 0);
    assert_int_equal(mprotect(base + pg + data, pg, PROT_NONE), 0);
    g.p = at_end ? base + pg + data - bytes : base + pg;
    return g;
}

static void guarded_free(guarded g) { munmap(g.map, g.len); }

static void *gcopy(guarded *g, const void *src, size_t bytes, int at_end)
{
    *g = guarded_alloc(bytes, at_end);
    if (src) memcpy(g->p, src, bytes);
    return g->p;
}

/* Every caller array of skinning (SoA and AoS, out-of-range indices without checks) and of
 * sampling and local-to-model outputs lies flush against an inaccessible page. */
static void test_guard(void **state)
{
    uint64_t s = 7;
    float mat[12 * SK_JOINTS], dq[8 * SK_JOINTS];
    qb_context *ctx = skin_setup(state, &s, mat, dq);
    for (int at_end = 0; at_end < 2; at_end++)
        for (size_t n = 0; n <= 40; n += (n < 20 ? 1 : 7)) {
            skin_data d;
            make_skin(&s, &d, n ? n : 1, 4);
            d.jx[0] = 60000; /* out of range: read as the last joint, checks being off */
            for (int dqs = 0; dqs < 2; dqs++) {
                guarded g[20];
                int gi = 0;
                const float *pal = gcopy(&g[gi++], dqs ? dq : mat, (dqs ? 8 : 12) * SK_JOINTS * sizeof(float), at_end);
                qb_skin_desc sd = {.vertex_count = n, .influences = 4};
                sd.joints = gcopy(&g[gi++], d.jx, n * 8, at_end), sd.joint_stride = 8;
                sd.weights = gcopy(&g[gi++], d.wt, n * 16, at_end), sd.weight_stride = 16;
                float *in[6] = {d.px, d.py, d.pz, d.nx, d.ny, d.nz}, *gp[6], *go[6];
                for (int c = 0; c < 6; c++) gp[c] = gcopy(&g[gi++], in[c], n * 4, at_end);
                for (int c = 0; c < 6; c++) go[c] = gcopy(&g[gi++], NULL, n * 4, at_end);
                sd.positions = (qb_attr3){gp[0], gp[1], gp[2], 4};
                sd.normals = (qb_attr3){gp[3], gp[4], gp[5], 4};
                sd.out_positions = (qb_attr3_out){go[0], go[1], go[2], 4};
                sd.out_normals = (qb_attr3_out){go[3], go[4], go[5], 4};
                assert_int_equal(dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &sd) : qb_skin_lbs(ctx, pal, SK_JOINTS, &sd), QB_OK);
                /* AoS: the whole vertex array flush against the page */
                aos_vertex *va = gcopy(&g[gi++], d.aos, n * sizeof(aos_vertex), at_end);
                aos_vertex *vo = gcopy(&g[gi++], NULL, n * sizeof(aos_vertex), at_end);
                skin_data d2 = d;
                d2.aos = va;
                qb_skin_desc ad = skin_desc(&d2, 0, n, 1, 1, NULL, vo);
                assert_int_equal(dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &ad) : qb_skin_lbs(ctx, pal, SK_JOINTS, &ad), QB_OK);
                for (int k = 0; k < gi; k++) guarded_free(g[k]);
            }
            free_skin(&d);
        }
    /* sampling outputs and times; local-to-model arrays */
    test_clip *c = calloc(1, sizeof *c);
    make_clip(ctx, c, 3);
    for (int at_end = 0; at_end < 2; at_end++)
        for (size_t n = 0; n <= 40; n++) {
            guarded g[9];
            float *tm = gcopy(&g[0], NULL, n * 4, at_end), *o[8];
            for (size_t i = 0; i < n; i++) tm[i] = (float)urand(&s, -1, 3);
            for (int k = 0; k < 8; k++) o[k] = gcopy(&g[1 + k], NULL, n * 4, at_end);
            qb_pose_soa po = {{o[0], o[1], o[2], o[3]}, {o[4], o[5], o[6]}, o[7]};
            for (int mi = 0; mi < 4; mi++)
                assert_int_equal(qb_track_sample(ctx, c->clip, n % CLIP_TRACKS, tm, n, modes[mi], po), QB_OK);
            for (int k = 0; k < 9; k++) guarded_free(g[k]);
        }
    for (int at_end = 0; at_end < 2; at_end++)
        for (size_t N = 1; N <= 35; N += 3) {
            const size_t J = 9;
            int16_t par[9] = {-1, 0, 1, 1, 3, -1, 5, 2, 7};
            guarded g[16];
            float *a[16];
            for (int k = 0; k < 16; k++) {
                a[k] = gcopy(&g[k], NULL, J * N * 4, at_end);
                for (size_t e = 0; e < J * N; e++) a[k][e] = k == 3 || k == 7 ? 1.0f : 0.0f;
            }
            qb_const_pose_soa l = {{a[0], a[1], a[2], a[3]}, {a[4], a[5], a[6]}, a[7]};
            qb_pose_soa m = {{a[8], a[9], a[10], a[11]}, {a[12], a[13], a[14]}, a[15]};
            assert_int_equal(qb_local_to_model_batch(ctx, par, J, N, l, m), QB_OK);
            for (int k = 0; k < 16; k++) guarded_free(g[k]);
        }
    qb_clip_destroy(c->clip);
    free(c);
    qb_context_destroy(ctx);
}

/* ---- validation -------------------------------------------------------------------------- */

static void expect(qb_context *ctx, qb_status got, qb_status want, const char *needle)
{
    if (got != want) fail_msg("status %d, expected %d (%s)", got, want, qb_context_last_error(ctx));
    if (needle && !strstr(qb_context_last_error(ctx), needle))
        fail_msg("message \"%s\" lacks \"%s\"", qb_context_last_error(ctx), needle);
}

static void test_validation(void **state)
{
    (void)state;
    qb_context *ctx = make_ctx(QB_BACKEND_AUTO, QB_ACCURACY_HIGH, 1);
    float t3[3] = {0, 1, 2}, tdup[3] = {0, 1, 1}, tbad[3] = {0, 2, 1}, tnan[3] = {0, NAN, 2};
    float q3[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    float qz[12] = {0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 1};
    float sbad[3] = {1, -1, 1};
    qb_clip *c = NULL;
    qb_track_desc ok = {3, t3, q3, NULL, NULL};
    qb_track_desc tr[2] = {ok, {3, tdup, q3, NULL, NULL}};
    expect(ctx, qb_clip_create(ctx, tr, 2, 0, &c), QB_ERR_INVALID_INPUT, "track 1 key 2");
    assert_null(c);
    tr[1].times = tbad;
    expect(ctx, qb_clip_create(ctx, tr, 2, 0, &c), QB_ERR_INVALID_INPUT, "track 1 key 2");
    tr[1].times = tnan;
    expect(ctx, qb_clip_create(ctx, tr, 2, 0, &c), QB_ERR_INVALID_INPUT, "track 1 key 1");
    tr[1] = (qb_track_desc){3, t3, qz, NULL, NULL};
    expect(ctx, qb_clip_create(ctx, tr, 2, 0, &c), QB_ERR_INVALID_INPUT, "zero quaternion");
    tr[1] = (qb_track_desc){3, t3, q3, NULL, sbad};
    expect(ctx, qb_clip_create(ctx, tr, 2, 0, &c), QB_ERR_INVALID_INPUT, "track 1 key 1: scale");
    tr[1] = (qb_track_desc){0, t3, q3, NULL, NULL};
    expect(ctx, qb_clip_create(ctx, tr, 2, 0, &c), QB_ERR_INVALID_ARGUMENT, "track 1 has no keys");
    expect(ctx, qb_clip_create(ctx, tr, 1, -1, &c), QB_ERR_INVALID_ARGUMENT, "duration");
    assert_int_equal(qb_clip_create(ctx, &ok, 1, 0, &c), QB_OK);
    assert_true(qb_clip_duration(c) == 2.0f);
    /* keys are normalised and pre-flipped: key 1 negated samples the same as not */
    float qneg[12] = {0, 0, 0, 1, 0, 0, 0, -3, 0, 0.3f, 0, -1};
    qb_track_desc fl = {3, t3, qneg, NULL, NULL};
    qb_clip *c2;
    assert_int_equal(qb_clip_create(ctx, &fl, 1, 0, &c2), QB_OK);
    float r[4][1];
    qb_pose_soa po = {{r[0], r[1], r[2], r[3]}, {NULL, NULL, NULL}, NULL};
    assert_int_equal(qb_sample_clip(ctx, c2, 0.5f, (qb_sample_mode){0, 0}, NULL, po), QB_OK);
    assert_true(fabsf(r[3][0] - 1.0f) < 1e-6f);
    expect(ctx, qb_sample_clip(ctx, c2, NAN, (qb_sample_mode){0, 0}, NULL, po), QB_ERR_INVALID_INPUT, "not finite");
    expect(ctx, qb_sample_clip(ctx, c2, 0, (qb_sample_mode){7, 0}, NULL, po), QB_ERR_INVALID_ARGUMENT, "interpolation");
    qb_sample_cursor *cur;
    assert_int_equal(qb_sample_cursor_create(c, &cur), QB_OK);
    expect(ctx, qb_sample_clip(ctx, c2, 0, (qb_sample_mode){0, 0}, cur, po), QB_ERR_INVALID_ARGUMENT, "another clip");
    float tt[2] = {0, INFINITY};
    expect(ctx, qb_track_sample(ctx, c2, 0, tt, 2, (qb_sample_mode){0, 0}, po), QB_ERR_INVALID_INPUT, "times[1]");
    expect(ctx, qb_track_sample(ctx, c2, 1, tt, 2, (qb_sample_mode){0, 0}, po), QB_ERR_INVALID_ARGUMENT, "track 1");
    qb_sample_cursor_destroy(cur);
    qb_clip_destroy(c), qb_clip_destroy(c2);

    /* parents */
    float z[8] = {0, 0, 0, 0, 0, 0, 0, 0}, one[2] = {1, 1}, mo[8][2];
    qb_const_pose_soa lp = {{z, z, z, one}, {z, z, z}, NULL};
    qb_pose_soa mp = {{mo[0], mo[1], mo[2], mo[3]}, {mo[4], mo[5], mo[6]}, NULL};
    int16_t bad[2] = {-1, 1};
    expect(ctx, qb_local_to_model(ctx, bad, 2, lp, mp), QB_ERR_INVALID_INPUT, "joint 1: parent 1");

    /* skinning checks, each naming the vertex and influence */
    float pal[24] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
    uint16_t jx[4] = {0, 1, 0, 2};
    float w[4] = {0.5f, 0.5f, 0.5f, 0.5f}, p[2] = {1, 2}, o[3][2];
    qb_skin_desc sd = {.vertex_count = 2, .influences = 2, .joints = jx, .joint_stride = 4, .weights = w,
                       .weight_stride = 8, .positions = {p, p, p, 4}, .out_positions = {o[0], o[1], o[2], 4}};
    expect(ctx, qb_skin_lbs(ctx, pal, 2, &sd), QB_ERR_INVALID_INPUT, "vertex 1 influence 1: joint 2");
    jx[3] = 1, w[2] = -0.5f;
    expect(ctx, qb_skin_lbs(ctx, pal, 2, &sd), QB_ERR_INVALID_INPUT, "vertex 1 influence 0: weight -0.5 is negative");
    w[2] = 0.4f;
    expect(ctx, qb_skin_dqs(ctx, pal, 2, &sd), QB_ERR_INVALID_INPUT, "vertex 1: weights sum");
    w[2] = 0.5f;
    p[1] = NAN;
    expect(ctx, qb_skin_lbs(ctx, pal, 2, &sd), QB_ERR_INVALID_INPUT, "vertex 1: position");
    p[1] = 2;
    assert_int_equal(qb_skin_lbs(ctx, pal, 2, &sd), QB_OK);
    sd.influences = 9;
    expect(ctx, qb_skin_lbs(ctx, pal, 2, &sd), QB_ERR_INVALID_ARGUMENT, "influences");
    sd.influences = 2, sd.positions.stride = 6;
    expect(ctx, qb_skin_lbs(ctx, pal, 2, &sd), QB_ERR_INVALID_ARGUMENT, "stride");
    /* dual quaternion palette refuses scale */
    float sc[1] = {2};
    qb_const_pose_soa mp1 = {{z, z, z, one}, {z, z, z}, sc}, ib = {{z, z, z, one}, {z, z, z}, NULL};
    float dqo[8];
    expect(ctx, qb_palette_dual_quats(ctx, mp1, ib, 1, dqo), QB_ERR_INVALID_INPUT, "joint 0: composed scale");
    qb_context_destroy(ctx);
}

#define ON_OPENCL(name, fn) {name "/opencl", fn, NULL, NULL, (void *)(intptr_t)QB_BACKEND_OPENCL}
#define PER_BACKEND(name, fn)                                                                  \
    {name "/scalar", fn, NULL, NULL, (void *)(intptr_t)QB_BACKEND_SCALAR},                     \
        {name "/sse41", fn, NULL, NULL, (void *)(intptr_t)QB_BACKEND_SSE41},                   \
        {name "/avx2", fn, NULL, NULL, (void *)(intptr_t)QB_BACKEND_AVX2},                     \
        {name "/avx512", fn, NULL, NULL, (void *)(intptr_t)QB_BACKEND_AVX512}

/* QB_INTERP_SPLINE on a closed form: keys of a constant angular velocity and a constant
 * linear velocity at uneven times; the spline must be that motion itself between the keys
 * (its control rotations then lie on the one geodesic), not just at them */
static void test_spline_closed_form(void **state)
{
    qb_backend b = (qb_backend)(intptr_t)*state;
    if (!qb_backend_available(b)) skip();
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 1);
    enum { K = 9, N = 1000 };
    const double axis[3] = {0.48, -0.6, 0.64}, rate = 2.3, q0[4] = {0.1, 0.7, -0.1, 0.7}; /* rad/s */
    float times[K], rot[4 * K], tr[3 * K];
    double t = 0.1;
    for (int k = 0; k < K; k++) {
        times[k] = (float)t;
        double h = 0.5 * rate * (double)times[k], s = sin(h) / 1.0;
        double e[4] = {s * axis[0], s * axis[1], s * axis[2], cos(h)}, n = 0;
        double q[4] = {q0[3] * e[0] + e[3] * q0[0] + q0[1] * e[2] - q0[2] * e[1],
                       q0[3] * e[1] + e[3] * q0[1] + q0[2] * e[0] - q0[0] * e[2],
                       q0[3] * e[2] + e[3] * q0[2] + q0[0] * e[1] - q0[1] * e[0],
                       q0[3] * e[3] - q0[0] * e[0] - q0[1] * e[1] - q0[2] * e[2]};
        for (int i = 0; i < 4; i++) n += q[i] * q[i];
        for (int i = 0; i < 4; i++) rot[4 * k + i] = (float)(q[i] / sqrt(n));
        for (int i = 0; i < 3; i++) tr[3 * k + i] = (float)(1.5 * (i + 1) * (double)times[k] - i);
        t += 0.05 + 0.3 * (k % 3); /* uneven spacing */
    }
    qb_track_desc d = {K, times, rot, tr, NULL};
    qb_clip *clip;
    assert_int_equal(qb_clip_create(ctx, &d, 1, 0, &clip), QB_OK);
    static float qt[N], r[4][N], p[3][N];
    for (int i = 0; i < N; i++) qt[i] = times[0] + (times[K - 1] - times[0]) * (float)i / (N - 1);
    qb_pose_soa out = {{r[0], r[1], r[2], r[3]}, {p[0], p[1], p[2]}, NULL};
    assert_int_equal(qb_track_sample(ctx, clip, 0, qt, N, (qb_sample_mode){QB_INTERP_SPLINE, QB_WRAP_CLAMP}, out), QB_OK);
    double worst = 0, worst_t = 0;
    for (int i = 0; i < N; i++) {
        /* the exact pose at the float time, from the float keys' own start (key 0) */
        double dt = (double)qt[i] - times[0], h = 0.5 * rate * dt, s = sin(h);
        double e[4] = {s * axis[0], s * axis[1], s * axis[2], cos(h)}, k0[4];
        for (int j = 0; j < 4; j++) k0[j] = rot[j];
        double q[4] = {k0[3] * e[0] + e[3] * k0[0] + k0[1] * e[2] - k0[2] * e[1],
                       k0[3] * e[1] + e[3] * k0[1] + k0[2] * e[0] - k0[0] * e[2],
                       k0[3] * e[2] + e[3] * k0[2] + k0[0] * e[1] - k0[1] * e[0],
                       k0[3] * e[3] - k0[0] * e[0] - k0[1] * e[1] - k0[2] * e[2]};
        double sg = q[0] * r[0][i] + q[1] * r[1][i] + q[2] * r[2][i] + q[3] * r[3][i] < 0 ? -1 : 1;
        for (int j = 0; j < 4; j++) {
            double err = fabs(sg * q[j] - r[j][i]);
            if (err > worst) worst = err, worst_t = qt[i];
        }
        for (int j = 0; j < 3; j++) {
            double err = fabs(1.5 * (j + 1) * (double)qt[i] - j - p[j][i]) / 10.0;
            if (err > worst) worst = err, worst_t = qt[i];
        }
    }
    /* the float keys carry 6e-8 of rounding each; the spline between them adds its own */
    if (!(worst <= 2e-6)) fail_msg("spline vs constant angular velocity: %.3g at t = %.9g", worst, worst_t);
    qb_clip_destroy(clip);
    qb_context_destroy(ctx);
}

/* QB_INTERP_SPLINE is C1: at every interior key of the random clip, the angular velocity
 * just before and just after the key agree (second-order one-sided differences over steps of
 * 1/200 of the shorter neighbouring segment). nlerp's jump there is of the order of the
 * velocities themselves, which this test also checks, so that it can fail. */
static void test_spline_c1(void **state)
{
    qb_backend b = (qb_backend)(intptr_t)*state;
    if (!qb_backend_available(b)) skip();
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 0);
    test_clip *c = calloc(1, sizeof *c);
    make_clip(ctx, c, 123);
    double worst[2] = {0, 0}; /* spline, nlerp: largest jump relative to the velocity */
    for (int mode = 0; mode < 2; mode++) {
        qb_sample_mode m = {mode ? QB_INTERP_NLERP : QB_INTERP_SPLINE, QB_WRAP_CLAMP};
        for (int j = 0; j < CLIP_TRACKS; j++)
            for (size_t k = 1; k + 1 < c->keys[j]; k++) {
                float tk = c->times[j][k], gl = tk - c->times[j][k - 1], gr = c->times[j][k + 1] - tk;
                float h = (gl < gr ? gl : gr) / 200.0f;
                float ts[5] = {tk - 2 * h, tk - h, tk, tk + h, tk + 2 * h}, r[4][5];
                qb_pose_soa out = {{r[0], r[1], r[2], r[3]}, {NULL, NULL, NULL}, NULL};
                assert_int_equal(qb_track_sample(ctx, c->clip, (size_t)j, ts, 5, m, out), QB_OK);
                long double d[4][3]; /* rotation vectors between consecutive samples, per second */
                for (int i = 0; i < 4; i++) {
                    lq a = {{r[0][i], r[1][i], r[2][i]}, r[3][i]};
                    lq bq = {{r[0][i + 1], r[1][i + 1], r[2][i + 1]}, r[3][i + 1]};
                    lq_log(lq_mul(lq_inv(a), bq), d[i]);
                    for (int e = 0; e < 3; e++) d[i][e] /= (long double)ts[i + 1] - ts[i];
                }
                long double jump = 0, vel = 0;
                for (int e = 0; e < 3; e++) {
                    long double left = (3 * d[1][e] - d[0][e]) / 2, right = (3 * d[2][e] - d[3][e]) / 2;
                    jump += (right - left) * (right - left);
                    vel += left * left;
                }
                double rel = (double)(sqrtl(jump) / (sqrtl(vel) + 0.1L));
                if (rel > worst[mode]) worst[mode] = rel;
            }
    }
    /* measured: 1.5e-3 here, falling as h^2 down to the floats' floor (5.6e-3 at gap/100,
     * 2.3e-2 at gap/50), while nlerp's jump stays 11 */
    if (!(worst[0] <= 0.01)) fail_msg("spline angular velocity jumps by %.3g (relative) at a key", worst[0]);
    if (!(worst[1] >= 0.2)) fail_msg("nlerp's jump at the keys is only %.3g: the test cannot tell", worst[1]);
    qb_clip_destroy(c->clip);
    free(c);
    qb_context_destroy(ctx);
}

/* A tight interleaved vertex with the position last: the strided field loads must read
 * nothing past z (the last vertex ends flush against a guard page), write nothing but the
 * output fields (the rest of each output vertex keeps its bytes), and give the bits of the
 * same vertices in SoA streams; 3 and 4 influences (weights read as 3 or 4 fields). */
typedef struct {
    float nrm[3];
    uint16_t j[4];
    float w[4], pos[3];
} tight_vertex; /* 48 bytes */

static void test_skin_tight_aos(void **state)
{
    uint64_t s = 99;
    float mat[12 * SK_JOINTS], dq[8 * SK_JOINTS];
    qb_context *ctx = skin_setup(state, &s, mat, dq);
    for (int k = 3; k <= 4; k++)
        for (size_t n = 1; n <= 300; n += (n < 40 ? 1 : 37)) {
            skin_data d;
            make_skin(&s, &d, n, k);
            tight_vertex *t = malloc(n * sizeof *t);
            memset(t, 0, n * sizeof *t);
            for (size_t v = 0; v < n; v++) {
                t[v].pos[0] = d.px[v], t[v].pos[1] = d.py[v], t[v].pos[2] = d.pz[v];
                t[v].nrm[0] = d.nx[v], t[v].nrm[1] = d.ny[v], t[v].nrm[2] = d.nz[v];
                for (int i = 0; i < k; i++) t[v].j[i] = d.jx[v * (size_t)k + i], t[v].w[i] = d.wt[v * (size_t)k + i];
            }
            for (int dqs = 0; dqs < 2; dqs++) {
                guarded g[2];
                tight_vertex *va = gcopy(&g[0], t, n * sizeof *t, 1);
                tight_vertex *vo = gcopy(&g[1], NULL, n * sizeof *t, 1);
                memset(vo, 0xA5, n * sizeof *vo);
                qb_skin_desc ad = {.vertex_count = n, .influences = k, .joints = va->j, .joint_stride = sizeof *va,
                                   .weights = va->w, .weight_stride = sizeof *va,
                                   .positions = {&va->pos[0], &va->pos[1], &va->pos[2], sizeof *va},
                                   .normals = {&va->nrm[0], &va->nrm[1], &va->nrm[2], sizeof *va},
                                   .out_positions = {&vo->pos[0], &vo->pos[1], &vo->pos[2], sizeof *vo},
                                   .out_normals = {&vo->nrm[0], &vo->nrm[1], &vo->nrm[2], sizeof *vo}};
                const float *pal = dqs ? dq : mat;
                assert_int_equal(dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &ad) : qb_skin_lbs(ctx, pal, SK_JOINTS, &ad), QB_OK);
                float *o[6];
                for (int c = 0; c < 6; c++) o[c] = malloc(n * sizeof(float));
                qb_skin_desc sd = skin_desc(&d, 0, n, 0, 1, o, NULL);
                assert_int_equal(dqs ? qb_skin_dqs(ctx, pal, SK_JOINTS, &sd) : qb_skin_lbs(ctx, pal, SK_JOINTS, &sd), QB_OK);
                for (size_t v = 0; v < n; v++) {
                    float a[6] = {vo[v].pos[0], vo[v].pos[1], vo[v].pos[2], vo[v].nrm[0], vo[v].nrm[1], vo[v].nrm[2]};
                    float e[6] = {o[0][v], o[1][v], o[2][v], o[3][v], o[4][v], o[5][v]};
                    if (!same_bits(a, e, 6)) fail_msg("%s k=%d n=%zu vertex %zu: AoS differs from SoA", dqs ? "dqs" : "lbs", k, n, v);
                    const unsigned char *u = (const unsigned char *)&vo[v].j;
                    for (size_t i = 0; i < sizeof vo[v].j + sizeof vo[v].w; i++)
                        if (u[i] != 0xA5) fail_msg("%s k=%d n=%zu vertex %zu: byte %zu of the joints and weights written", dqs ? "dqs" : "lbs", k, n, v, i);
                }
                for (int c = 0; c < 6; c++) free(o[c]);
                guarded_free(g[0]), guarded_free(g[1]);
            }
            free(t);
            free_skin(&d);
        }
    qb_context_destroy(ctx);
}

/* argv[1], optional: a cmocka test-name filter (meson's anim-opencl-copy-path runs "*opencl") */
int main(int argc, char **argv)
{
    (void)backends;
    if (argc > 1) cmocka_set_test_filter(argv[1]);
    const struct CMUnitTest tests[] = {
        PER_BACKEND("sample_clip", test_sample_clip),
        PER_BACKEND("track_sample", test_track_sample),
        PER_BACKEND("sample_instances", test_sample_instances),
        PER_BACKEND("sample_clips_instances", test_sample_clips_instances),
        PER_BACKEND("spline_closed_form", test_spline_closed_form),
        PER_BACKEND("spline_c1", test_spline_c1),
        PER_BACKEND("local_to_model", test_l2m),
        PER_BACKEND("skin", test_skin),
        PER_BACKEND("skin_big", test_skin_big),
        PER_BACKEND("threads", test_threads),
        PER_BACKEND("tube", test_tube),
        PER_BACKEND("guard", test_guard),
        PER_BACKEND("skin_tight_aos", test_skin_tight_aos),
        /* OPENCL: sampling, batched local to model and skinning on the device (kernels/sample.cl,
         * l2m.cl, skin.cl), guard pages around the zero-copy buffers included; single-instance
         * local to model runs the best CPU kernel (documented). Skips without OpenCL. */
        ON_OPENCL("sample_clip", test_sample_clip),
        ON_OPENCL("track_sample", test_track_sample),
        ON_OPENCL("sample_instances", test_sample_instances),
        ON_OPENCL("sample_clips_instances", test_sample_clips_instances),
        ON_OPENCL("spline_closed_form", test_spline_closed_form),
        ON_OPENCL("spline_c1", test_spline_c1),
        ON_OPENCL("local_to_model", test_l2m),
        ON_OPENCL("tube", test_tube),
        ON_OPENCL("skin", test_skin),
        ON_OPENCL("guard", test_guard),
        ON_OPENCL("skin_tight_aos", test_skin_tight_aos),
        ON_OPENCL("skin_big", test_skin_big),
        cmocka_unit_test(test_validation),
    };
    return cmocka_run_group_tests_name("anim", tests, NULL, NULL);
}
