/*
 * Sampling (qb_sample_clip, qb_track_sample, qb_sample_clip_instances,
 * qb_sample_clips_instances, and with per-axis scales qb_sample_clip3,
 * qb_sample_clip_instances3) on every backend, every interpolation and wrap: against a
 * long-double oracle of the keys, cursors, tails, misaligned outputs, crowds, splines on a
 * closed form and their C1 continuity, and the argument and input checks.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "support/anim.h"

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
        long double s[4], df[4], ss = 0, dd = 0; /* the keys are pre-flipped: no sign test */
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

/* sample_clip with and without a cursor (playback forwards, then random seeks) */
static void test_sample_clip(void **state)
{
    qb_backend b = qbt_case_backend(state);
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
    qb_backend b = qbt_case_backend(state);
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
    qb_backend b = qbt_case_backend(state);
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
    qb_backend b = qbt_case_backend(state);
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
    qb_track_desc d = {1, t2, (float[4]){0, 0, 0, 1}, NULL, NULL, NULL};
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

/* QB_INTERP_SPLINE on a closed form: keys of a constant angular velocity and a constant
 * linear velocity at uneven times; the spline must be that motion itself between the keys
 * (its control rotations then lie on the one geodesic), not just at them */
static void test_spline_closed_form(void **state)
{
    qb_backend b = qbt_case_backend(state);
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
    qb_track_desc d = {K, times, rot, tr, NULL, NULL};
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
    qb_backend b = qbt_case_backend(state);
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

/* ---- per-axis scales (qb_sample_clip3, qb_sample_clip_instances3) ---- */

/* make_clip's keys built three ways: as make_clip builds them (uniform scales on tracks
 * j % 4 == 1), with per-axis scales on tracks j % 4 == 2 as well (clip3), and without any
 * scales (none) */
typedef struct {
    test_clip base;
    float sc3[CLIP_TRACKS][MAX_KEYS * 3];
    qb_clip *clip3, *none;
} clip3_set;

static int scale_kind(int j) { return j % 4 == 1 ? 1 : j % 4 == 2 ? 3 : 0; } /* uniform, per-axis, none */

static void make_clip3(qb_context *ctx, clip3_set *c, uint64_t seed)
{
    make_clip(ctx, &c->base, seed);
    uint64_t s = seed * 7 + 1;
    qb_track_desc d[CLIP_TRACKS], dn[CLIP_TRACKS];
    for (int j = 0; j < CLIP_TRACKS; j++) {
        test_clip *b = &c->base;
        for (size_t k = 0; k < 3 * b->keys[j]; k++) c->sc3[j][k] = (float)urand(&s, 0.5, 2);
        d[j] = (qb_track_desc){b->keys[j], b->times[j], b->rot[j], j % 3 ? b->tr[j] : NULL,
                               scale_kind(j) == 1 ? b->sc[j] : NULL, scale_kind(j) == 3 ? c->sc3[j] : NULL};
        dn[j] = d[j];
        dn[j].scales = dn[j].scales3 = NULL;
    }
    assert_int_equal(qb_clip_create(ctx, d, CLIP_TRACKS, c->base.duration, &c->clip3), QB_OK);
    assert_int_equal(qb_clip_create(ctx, dn, CLIP_TRACKS, c->base.duration, &c->none), QB_OK);
    assert_true(qb_clip_has_scales3(c->clip3) && !qb_clip_has_scales3(c->base.clip));
}

static void free_clip3(clip3_set *c)
{
    qb_clip_destroy(c->base.clip), qb_clip_destroy(c->clip3), qb_clip_destroy(c->none);
    free(c);
}

/* key k's scale on axis a of track j of clip3 */
static long double scale3_key(const clip3_set *c, int j, size_t k, int a)
{
    int kind = scale_kind(j);
    return kind == 3 ? c->sc3[j][3 * k + (size_t)a] : kind == 1 ? c->base.sc[j][k] : 1;
}

/* axis a of track j's per-axis scale at time, in long double from the keys: the lerp of the
 * segment's two keys, or (QB_INTERP_SPLINE) the cubic Bezier of the Hermite whose tangents
 * are the duration-weighted means of the neighbouring slopes (one-sided at the ends) */
static long double oracle_scale3(const clip3_set *c, int j, int a, float time, qb_sample_mode m)
{
    const test_clip *b = &c->base;
    float t = oracle_time(b, j, time, m.wrap == QB_WRAP_LOOP);
    size_t K = b->keys[j], k0 = 0;
    while (k0 + 1 < K && b->times[j][k0 + 1] <= t) k0++;
    size_t k1 = k0 + 1 < K ? k0 + 1 : k0;
    float t0 = b->times[j][k0], t1 = b->times[j][k1];
    float u = t1 > t0 ? (t - t0) / (t1 - t0) : 0.0f;
    long double v0 = scale3_key(c, j, k0, a), v1 = scale3_key(c, j, k1, a);
    if (m.interp != QB_INTERP_SPLINE) return v0 + (long double)u * (v1 - v0);
    if (k1 == k0) return v0;
    long double tan[2];
    for (int e = 0; e < 2; e++) {
        size_t k = e ? k1 : k0;
        long double wl = 0, wr = 0, sl = 0, sr = 0;
        if (k > 0) {
            wl = (long double)b->times[j][k] - b->times[j][k - 1];
            sl = (scale3_key(c, j, k, a) - scale3_key(c, j, k - 1, a)) / wl;
        }
        if (k + 1 < K) {
            wr = (long double)b->times[j][k + 1] - b->times[j][k];
            sr = (scale3_key(c, j, k + 1, a) - scale3_key(c, j, k, a)) / wr;
        }
        tan[e] = (wl * sl + wr * sr) / (wl + wr);
    }
    long double dt = (long double)t1 - t0, P1 = v0 + dt * tan[0] / 3, P2 = v1 - dt * tan[1] / 3, w = 1 - (long double)u;
    return w * w * w * v0 + 3 * u * w * w * P1 + 3 * u * u * w * P2 + (long double)u * u * u * v1;
}

/* ten arrays (rotation x y z w, translation x y z, scale x y z) of n floats, `skew` floats
 * past their slots' starts */
typedef struct {
    float *a[10];
    float *block;
} pose3_buf;

static pose3_buf pose3_alloc(size_t n, int skew)
{
    pose3_buf p;
    p.block = calloc(10 * (n + 32), sizeof(float));
    for (int k = 0; k < 10; k++) p.a[k] = p.block + (size_t)k * (n + 32) + skew;
    return p;
}

static qb_pose3_soa pose3_out(pose3_buf *p)
{
    return (qb_pose3_soa){{p->a[0], p->a[1], p->a[2], p->a[3]}, {p->a[4], p->a[5], p->a[6]}, {p->a[7], p->a[8], p->a[9]}};
}

/* the per-axis scale bound, for keys in [0.5, 2]: about five times the largest error
 * measured against the oracle (4.1e-7, the spline on avx2) */
#define SCALE3_TOL 2e-6

/* qb_sample_clip3 on every interpolation and wrap, forward playback (with a cursor and
 * without: the same bits), seeks and exact key times: per-axis scales against the oracle;
 * rotations and translations bit-identical to qb_sample_clip of the same clip (out.scale
 * NULL) and of the uniform-scale clip; uniform tracks (s, s, s) with qb_sample_clip's s,
 * tracks without scales (1, 1, 1); a uniform-scale clip and a clip without scales through
 * qb_sample_clip3 the same way */
static void test_sample_clip3(void **state)
{
    qb_backend b = qbt_case_backend(state);
    for (int acc = 0; acc < 2; acc++) {
        qb_context *ctx = make_ctx(b, (qb_accuracy)acc, 0);
        clip3_set *c = calloc(1, sizeof *c);
        make_clip3(ctx, c, 91 + (uint64_t)b);
        pose3_buf p = pose3_alloc(CLIP_TRACKS, 0), q = pose3_alloc(CLIP_TRACKS, 3), v = pose3_alloc(CLIP_TRACKS, 1);
        pose_buf u = pose_alloc(CLIP_TRACKS, 2);
        double worst = 0;
        for (size_t mi = 0; mi < sizeof modes / sizeof modes[0]; mi++) {
            qb_sample_mode m = modes[mi];
            if (acc && m.interp != QB_INTERP_SLERP) continue;
            qb_sample_cursor *cur = NULL;
            assert_int_equal(qb_sample_cursor_create(c->clip3, &cur), QB_OK);
            uint64_t s = 17;
            for (int step = 0; step < 300; step++) {
                const test_clip *bc = &c->base;
                float t = step < 150 ? -0.5f + (float)step / 60.0f * 2.5f
                          : step < 250 ? (float)urand(&s, -3, 7)
                                       : bc->times[step % CLIP_TRACKS][(size_t)step % bc->keys[step % CLIP_TRACKS]];
                assert_int_equal(qb_sample_clip3(ctx, c->clip3, t, m, cur, pose3_out(&p)), QB_OK);
                assert_int_equal(qb_sample_clip3(ctx, c->clip3, t, m, NULL, pose3_out(&q)), QB_OK);
                for (int k = 0; k < 10; k++)
                    if (!same_bits(p.a[k], q.a[k], CLIP_TRACKS)) fail_msg("the cursor changes array %d at t = %g", k, (double)t);
                /* the uniform entry point on the same clip, without scales */
                qb_pose_soa uo = pose_out(&u);
                uo.scale = NULL;
                assert_int_equal(qb_sample_clip(ctx, c->clip3, t, m, NULL, uo), QB_OK);
                for (int k = 0; k < 7; k++)
                    if (!same_bits(p.a[k], k < 4 ? u.r[k] : u.t[k - 4], CLIP_TRACKS))
                        fail_msg("qb_sample_clip3 and qb_sample_clip differ in array %d at t = %g", k, (double)t);
                /* the uniform-scale clip: the same rotations and translations, and its scales */
                assert_int_equal(qb_sample_clip(ctx, c->base.clip, t, m, NULL, pose_out(&u)), QB_OK);
                for (int k = 0; k < 7; k++)
                    if (!same_bits(p.a[k], k < 4 ? u.r[k] : u.t[k - 4], CLIP_TRACKS))
                        fail_msg("clip3 and the uniform clip differ in array %d at t = %g", k, (double)t);
                for (int j = 0; j < CLIP_TRACKS; j++)
                    for (int a = 0; a < 3; a++) {
                        float got = p.a[7 + a][j];
                        if (scale_kind(j) == 1 && !same_bits(&got, &u.s[j], 1))
                            fail_msg("track %d axis %d: %.9g, not the uniform scale %.9g", j, a, (double)got, (double)u.s[j]);
                        /* no scale keys: constant 1 keys, exact under the lerp (the spline's
                         * float Bezier rounds, as it does for uniform scales) */
                        if (scale_kind(j) == 0 && m.interp != QB_INTERP_SPLINE && got != 1.0f)
                            fail_msg("track %d axis %d: %.9g, not 1", j, a, (double)got);
                        long double ref = oracle_scale3(c, j, a, t, m);
                        double err = fabs((double)(got - ref));
                        if (err > worst) worst = err;
                        if (!(err <= SCALE3_TOL))
                            fail_msg("track %d axis %d time %.9g mode %zu: %.9g, oracle %.9Lg", j, a, (double)t, mi,
                                     (double)got, ref);
                    }
                /* a clip with uniform scales and one without, through qb_sample_clip3 */
                for (int w = 0; w < 2; w++) {
                    const qb_clip *cl = w ? c->none : c->base.clip;
                    assert_int_equal(qb_sample_clip3(ctx, cl, t, m, NULL, pose3_out(&v)), QB_OK);
                    assert_int_equal(qb_sample_clip(ctx, cl, t, m, NULL, pose_out(&u)), QB_OK);
                    for (int k = 0; k < 7; k++)
                        if (!same_bits(v.a[k], k < 4 ? u.r[k] : u.t[k - 4], CLIP_TRACKS))
                            fail_msg("%s clip: qb_sample_clip3 differs in array %d", w ? "unscaled" : "uniform", k);
                    for (int a = 0; a < 3; a++)
                        for (int j = 0; j < CLIP_TRACKS; j++) {
                            float want = w ? 1.0f : u.s[j];
                            if (!same_bits(&v.a[7 + a][j], &want, 1))
                                fail_msg("%s clip track %d axis %d: %.9g, not %.9g", w ? "unscaled" : "uniform", j, a,
                                         (double)v.a[7 + a][j], (double)want);
                        }
                }
            }
            qb_sample_cursor_destroy(cur);
        }
        if (!(worst > 0)) fail_msg("per-axis scales equal the oracle everywhere: is the oracle the kernel?");
        free(p.block), free(q.block), free(v.block), free(u.block);
        free_clip3(c);
        qb_context_destroy(ctx);
    }
}

/* a crowd with per-axis scales: instance i bit-identical to qb_sample_clip3 at its time, and
 * its rotations and translations to qb_sample_clip_instances (out.scale NULL); the
 * uniform-scale clip's crowd gives (s, s, s) with qb_sample_clip_instances' s */
static void test_sample_instances3(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 0);
    clip3_set *c = calloc(1, sizeof *c);
    make_clip3(ctx, c, 404);
    uint64_t s = 5;
    pose3_buf one = pose3_alloc(CLIP_TRACKS, 0);
    for (size_t N = 0; N <= 40; N += N < 18 ? 1 : 11) {
        float times[40];
        for (size_t i = 0; i < N; i++) times[i] = (float)urand(&s, -1, 4);
        const size_t E = CLIP_TRACKS * N;
        pose3_buf crowd = pose3_alloc(E, 1);
        pose_buf u = pose_alloc(E, 2);
        for (size_t mi = 0; mi < sizeof modes / sizeof modes[0]; mi++) {
            qb_sample_mode m = modes[mi];
            assert_int_equal(qb_sample_clip_instances3(ctx, c->clip3, times, N, m, pose3_out(&crowd)), QB_OK);
            for (size_t i = 0; i < N; i++) {
                assert_int_equal(qb_sample_clip3(ctx, c->clip3, times[i], m, NULL, pose3_out(&one)), QB_OK);
                for (int j = 0; j < CLIP_TRACKS; j++)
                    for (int k = 0; k < 10; k++)
                        if (!same_bits(&one.a[k][j], &crowd.a[k][(size_t)j * N + i], 1))
                            fail_msg("crowd of %zu mode %zu: instance %zu track %d array %d differs from qb_sample_clip3",
                                     N, mi, i, j, k);
            }
            qb_pose_soa uo = pose_out(&u);
            uo.scale = NULL;
            assert_int_equal(qb_sample_clip_instances(ctx, c->clip3, times, N, m, uo), QB_OK);
            for (int k = 0; k < 7; k++)
                if (!same_bits(crowd.a[k], k < 4 ? u.r[k] : u.t[k - 4], E))
                    fail_msg("crowd of %zu: qb_sample_clip_instances3 and qb_sample_clip_instances differ (array %d)", N, k);
            assert_int_equal(qb_sample_clip_instances3(ctx, c->base.clip, times, N, m, pose3_out(&crowd)), QB_OK);
            assert_int_equal(qb_sample_clip_instances(ctx, c->base.clip, times, N, m, pose_out(&u)), QB_OK);
            for (int a = 0; a < 3; a++)
                if (!same_bits(crowd.a[7 + a], u.s, E)) fail_msg("uniform crowd of %zu: axis %d is not s", N, a);
        }
        free(crowd.block), free(u.block);
    }
    free(one.block);
    free_clip3(c);
    qb_context_destroy(ctx);
}

/* a clip with per-axis scales: the uniform entry points refuse it when asked for scales
 * (nothing written), and sample it without; the "3" entry points' own checks */
static void test_sample3_validation(void **state)
{
    (void)state;
    qb_context *ctx = make_ctx(QB_BACKEND_AUTO, QB_ACCURACY_HIGH, 1);
    float t3[3] = {0, 1, 2}, q3[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1}, s3[9] = {1, 2, 3, 2, 2, 2, 3, 2, 1};
    qb_track_desc d3 = {3, t3, q3, NULL, NULL, s3}, d1 = {3, t3, q3, NULL, NULL, NULL};
    qb_clip *c3, *c1;
    assert_int_equal(qb_clip_create(ctx, &d3, 1, 0, &c3), QB_OK);
    assert_int_equal(qb_clip_create(ctx, &d1, 1, 0, &c1), QB_OK);
    float a[10][2], times[2] = {0.5f, 1.5f};
    for (int k = 0; k < 10; k++) a[k][0] = a[k][1] = -7;
    qb_pose_soa po = {{a[0], a[1], a[2], a[3]}, {a[4], a[5], a[6]}, a[7]};
    qb_sample_mode m = {QB_INTERP_NLERP, QB_WRAP_CLAMP};
    expect(ctx, qb_sample_clip(ctx, c3, 0.5f, m, NULL, po), QB_ERR_INVALID_ARGUMENT, "the clip has per-axis scales");
    expect(ctx, qb_track_sample(ctx, c3, 0, times, 2, m, po), QB_ERR_INVALID_ARGUMENT, "qb_sample_clip3");
    expect(ctx, qb_sample_clip_instances(ctx, c3, times, 1, m, po), QB_ERR_INVALID_ARGUMENT, "per-axis scales");
    const qb_clip *clips[2] = {c1, c3};
    expect(ctx, qb_sample_clips_instances(ctx, clips, times, 2, m, po), QB_ERR_INVALID_ARGUMENT,
           "clips[1] has per-axis scales");
    for (int k = 0; k < 8; k++)
        if (a[k][0] != -7 || a[k][1] != -7) fail_msg("a refused call wrote array %d", k);
    /* without scales they sample it */
    po.scale = NULL;
    assert_int_equal(qb_sample_clip(ctx, c3, 0.5f, m, NULL, po), QB_OK);
    assert_int_equal(qb_track_sample(ctx, c3, 0, times, 2, m, po), QB_OK);
    assert_int_equal(qb_sample_clips_instances(ctx, clips, times, 2, m, po), QB_OK);
    /* qb_sample_clip3: per-axis scales lerped as translations are */
    qb_pose3_soa o3 = {{a[0], a[1], a[2], a[3]}, {a[4], a[5], a[6]}, {a[7], a[8], a[9]}};
    assert_int_equal(qb_sample_clip3(ctx, c3, 0.5f, m, NULL, o3), QB_OK);
    if (!(a[7][0] == 1.5f && a[8][0] == 2.0f && a[9][0] == 2.5f))
        fail_msg("scale at 0.5: (%g, %g, %g), not (1.5, 2, 2.5)", (double)a[7][0], (double)a[8][0], (double)a[9][0]);
    assert_int_equal(qb_sample_clip_instances3(ctx, c3, times, 2, m, o3), QB_OK);
    if (!(a[7][1] == 2.5f && a[8][1] == 2.0f && a[9][1] == 1.5f))
        fail_msg("scale at 1.5: (%g, %g, %g), not (2.5, 2, 1.5)", (double)a[7][1], (double)a[8][1], (double)a[9][1]);
    /* the checks */
    qb_pose3_soa bad = o3;
    bad.scale.z = NULL;
    expect(ctx, qb_sample_clip3(ctx, c3, 0.5f, m, NULL, bad), QB_ERR_INVALID_ARGUMENT, "out.scale.x is set but y or z is NULL");
    bad = o3, bad.translation.y = NULL;
    expect(ctx, qb_sample_clip_instances3(ctx, c3, times, 2, m, bad), QB_ERR_INVALID_ARGUMENT, "out.translation.x is set");
    bad = o3, bad.rotation.w = NULL;
    expect(ctx, qb_sample_clip3(ctx, c3, 0.5f, m, NULL, bad), QB_ERR_INVALID_ARGUMENT, "out.rotation.w is NULL");
    expect(ctx, qb_sample_clip3(ctx, c3, NAN, m, NULL, o3), QB_ERR_INVALID_INPUT, "not finite");
    expect(ctx, qb_sample_clip3(ctx, c3, 0, (qb_sample_mode){7, 0}, NULL, o3), QB_ERR_INVALID_ARGUMENT, "interpolation");
    float tbad[2] = {0, INFINITY};
    expect(ctx, qb_sample_clip_instances3(ctx, c3, tbad, 2, m, o3), QB_ERR_INVALID_INPUT, "times[1]");
    expect(ctx, qb_sample_clip_instances3(ctx, NULL, times, 2, m, o3), QB_ERR_INVALID_ARGUMENT, "clip is NULL");
    qb_sample_cursor *cur;
    assert_int_equal(qb_sample_cursor_create(c1, &cur), QB_OK);
    expect(ctx, qb_sample_clip3(ctx, c3, 0.5f, m, cur, o3), QB_ERR_INVALID_ARGUMENT, "another clip");
    qb_sample_cursor_destroy(cur);
    /* translations and scales may each be left out */
    qb_pose3_soa ro = {{a[0], a[1], a[2], a[3]}, {NULL, NULL, NULL}, {NULL, NULL, NULL}};
    assert_int_equal(qb_sample_clip3(ctx, c3, 0.5f, m, NULL, ro), QB_OK);
    qb_clip_destroy(c3), qb_clip_destroy(c1);
    qb_context_destroy(ctx);
}

/* the checks of the sampling calls, each naming what it refuses */
static void test_sample_validation(void **state)
{
    (void)state;
    qb_context *ctx = make_ctx(QB_BACKEND_AUTO, QB_ACCURACY_HIGH, 1);
    float t3[3] = {0, 1, 2};
    float q3[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    float qneg[12] = {0, 0, 0, 1, 0, 0, 0, -3, 0, 0.3f, 0, -1};
    qb_track_desc ok = {3, t3, q3, NULL, NULL, NULL}, fl = {3, t3, qneg, NULL, NULL, NULL};
    qb_clip *c, *c2;
    assert_int_equal(qb_clip_create(ctx, &ok, 1, 0, &c), QB_OK);
    assert_int_equal(qb_clip_create(ctx, &fl, 1, 0, &c2), QB_OK);
    float r[4][1];
    qb_pose_soa po = {{r[0], r[1], r[2], r[3]}, {NULL, NULL, NULL}, NULL};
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
    qb_context_destroy(ctx);
}

/* argv[1], optional: a cmocka test-name filter (meson's anim-sample-opencl-copy-path runs
 * "*opencl"). On OpenCL, sampling runs on the device (kernels/sample.cl); skips without one. */
int main(int argc, char **argv)
{
    static const qbt_case cases[] = {
        {"sample_clip", test_sample_clip, 1},
        {"track_sample", test_track_sample, 1},
        {"sample_instances", test_sample_instances, 1},
        {"sample_clips_instances", test_sample_clips_instances, 1},
        {"spline_closed_form", test_spline_closed_form, 1},
        {"spline_c1", test_spline_c1, 1},
        {"sample_clip3", test_sample_clip3, 1},
        {"sample_instances3", test_sample_instances3, 1},
    };
    const struct CMUnitTest plain[] = {cmocka_unit_test(test_sample_validation),
                                       cmocka_unit_test(test_sample3_validation)};
    return qbt_run_cases("sample", cases, sizeof cases / sizeof cases[0], plain, 2, argc, argv);
}
