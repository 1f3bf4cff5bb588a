/*
 * Euler angles and rotation vectors through the public API, on every backend (OpenCL
 * included): all 24 sequences of qb_quat_from_euler against a product of rotation matrices,
 * to_euler then from_euler back to the same rotation (gimbal locks included), scipy's own
 * answers (tests/euler_scipy.h: the quaternion's sign, the angles' ranges, the lock
 * convention), the log/exp/conjugate/interp_lie identities, and in-place calls bit-identical
 * to out-of-place ones. The per-element accuracy of each kernel instance is checkasm's
 * (tests/support/qbt.c's Euler rows).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "euler_scipy.h"
#include "support/cases.h"
#include "support/qbt.h"

#define N 4099

/* the 24 sequences: extrinsic then intrinsic, Tait-Bryan then proper */
static const char *const seqs[24] = {"xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz",
                                     "XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ"};

typedef struct {
    float *x, *y, *z, *w;
} q4;
typedef struct {
    float *x, *y, *z;
} v3;

static float *arr(void)
{
    float *p = qb_aligned_alloc(N * sizeof(float));
    assert_non_null(p);
    return p;
}
static q4 q4_new(void) { return (q4){arr(), arr(), arr(), arr()}; }
static v3 v3_new(void) { return (v3){arr(), arr(), arr()}; }
static void q4_free(q4 q) { qb_aligned_free(q.x), qb_aligned_free(q.y), qb_aligned_free(q.z), qb_aligned_free(q.w); }
static void v3_free(v3 v) { qb_aligned_free(v.x), qb_aligned_free(v.y), qb_aligned_free(v.z); }
static qb_const_quat_soa CQ(q4 q) { return (qb_const_quat_soa){q.x, q.y, q.z, q.w}; }
static qb_quat_soa OQ(q4 q) { return (qb_quat_soa){q.x, q.y, q.z, q.w}; }
static qb_const_vec3_soa CV(v3 v) { return (qb_const_vec3_soa){v.x, v.y, v.z}; }
static qb_vec3_soa OV(v3 v) { return (qb_vec3_soa){v.x, v.y, v.z}; }
static void get4(q4 q, size_t i, double *v) { v[0] = q.x[i], v[1] = q.y[i], v[2] = q.z[i], v[3] = q.w[i]; }
static void set4(q4 q, size_t i, const double *v)
{
    q.x[i] = (float)v[0], q.y[i] = (float)v[1], q.z[i] = (float)v[2], q.w[i] = (float)v[3];
}
/* element i of q: a random unit quaternion */
static void set_random(uint64_t *rng, q4 q, size_t i)
{
    double v[4];
    qbt_random_quat(rng, v);
    set4(q, i, v);
}

static qb_context *ctx_of(void **state)
{
    qb_options o = {.backend = qbt_case_backend(state)};
    qb_context *c = NULL;
    assert_int_equal(qb_context_create(&o, &c), QB_OK);
    return c;
}

static double urange(uint64_t *s, double lo, double hi) { return lo + (hi - lo) * qbt_uniform(s); }

/* ---- rotations in double, independent of the library -------------------------------------- */

typedef struct {
    int ax[3], intrinsic, proper;
} seq_t;

static seq_t seq_of(const char *s)
{
    seq_t q = {{(s[0] | 0x20) - 'x', (s[1] | 0x20) - 'x', (s[2] | 0x20) - 'x'}, s[0] <= 'Z', 0};
    q.proper = q.ax[0] == q.ax[2];
    return q;
}

static void mat_mul(const double *a, const double *b, double *r)
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) t[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
    memcpy(r, t, sizeof t);
}

/* rotation by t about coordinate axis a */
static void mat_axis(int a, double t, double *m)
{
    int a1 = (a + 1) % 3, a2 = (a + 2) % 3;
    memset(m, 0, 9 * sizeof *m);
    m[4 * a] = 1, m[4 * a1] = m[4 * a2] = cos(t), m[3 * a1 + a2] = -sin(t), m[3 * a2 + a1] = sin(t);
}

/* the matrix of angles (first, second, third) of sequence s: extrinsic R_c R_b R_a, intrinsic
 * R_A R_B R_C */
static void mat_euler(seq_t s, const double *ang, double *m)
{
    double e[9];
    mat_axis(s.ax[0], ang[0], m);
    for (int n = 1; n < 3; n++) {
        mat_axis(s.ax[n], ang[n], e);
        if (s.intrinsic) mat_mul(m, e, m);
        else mat_mul(e, m, m);
    }
}

static void mat_quat(const double *q, double *m)
{
    double x = q[0], y = q[1], z = q[2], w = q[3], n = x * x + y * y + z * z + w * w;
    m[0] = 1 - 2 * (y * y + z * z) / n, m[1] = 2 * (x * y - w * z) / n, m[2] = 2 * (x * z + w * y) / n;
    m[3] = 2 * (x * y + w * z) / n, m[4] = 1 - 2 * (x * x + z * z) / n, m[5] = 2 * (y * z - w * x) / n;
    m[6] = 2 * (x * z - w * y) / n, m[7] = 2 * (y * z + w * x) / n, m[8] = 1 - 2 * (x * x + y * y) / n;
}

static void quat_mul_d(const double *a, const double *b, double *r)
{
    double t[4] = {a[3] * b[0] + b[3] * a[0] + a[1] * b[2] - a[2] * b[1],
                   a[3] * b[1] + b[3] * a[1] + a[2] * b[0] - a[0] * b[2],
                   a[3] * b[2] + b[3] * a[2] + a[0] * b[1] - a[1] * b[0],
                   a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2]};
    memcpy(r, t, sizeof t);
}

/* the angle between the rotations of two quaternions (either sign, either length) */
static double rot_angle(const double *a, const double *b)
{
    double na = 0, nb = 0, dm = 0, dp = 0;
    for (int k = 0; k < 4; k++) na += a[k] * a[k], nb += b[k] * b[k];
    na = sqrt(na), nb = sqrt(nb);
    for (int k = 0; k < 4; k++) {
        double u = a[k] / na, v = b[k] / nb;
        dm += (u - v) * (u - v), dp += (u + v) * (u + v);
    }
    dm = sqrt(dm), dp = sqrt(dp);
    return 4 * atan2(dm < dp ? dm : dp, dm < dp ? dp : dm);
}

static double dot_sq(const double *v) { return v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]; }

/* |x| modulo 2 pi, in [0, pi] */
static double wrapped(double x)
{
    x = fmod(x, 2 * M_PI);
    if (x > M_PI) x -= 2 * M_PI;
    if (x < -M_PI) x += 2 * M_PI;
    return fabs(x);
}

/* a quaternion at gimbal lock for s, from the first and third angles: the middle rotation's
 * half-angle sine and cosine exact (0 and 1, or the same sqrt(1/2)), so the lock survives
 * rounding to float; hi: the middle at pi (proper) or pi/2 (Tait-Bryan), else 0 or -pi/2 */
static void lock_quat(seq_t s, double a, double c, int hi, double *q)
{
    double e[3][4] = {{0}}, h = sqrt(0.5);
    e[0][s.ax[0]] = sin(a / 2), e[0][3] = cos(a / 2);
    e[2][s.ax[2]] = sin(c / 2), e[2][3] = cos(c / 2);
    e[1][s.ax[1]] = s.proper ? hi : (hi ? h : -h), e[1][3] = s.proper ? !hi : h;
    double r[4] = {0, 0, 0, 1};
    for (int n = 0; n < 3; n++) {
        if (s.intrinsic) quat_mul_d(r, e[n], r);
        else quat_mul_d(e[n], r, r);
    }
    memcpy(q, r, sizeof r);
}

/* ---- from_euler: R(q) equals the product of the three rotation matrices --------------------- */

static void test_from_euler_matrices(void **state)
{
    qb_context *c = ctx_of(state);
    v3 a = v3_new();
    q4 q = q4_new();
    double worst = 0, worst_norm = 0;
    for (int si = 0; si < 24; si++) {
        seq_t s = seq_of(seqs[si]);
        uint64_t rng = 1000 + (uint64_t)si;
        for (size_t i = 0; i < N; i++) {
            /* a quarter large (|angle| up to 100), an eighth at a lock of the middle angle */
            double lim = i % 4 == 3 ? 100 : M_PI;
            a.x[i] = (float)urange(&rng, -lim, lim), a.y[i] = (float)urange(&rng, -lim, lim);
            a.z[i] = (float)urange(&rng, -lim, lim);
            if (i % 8 == 1) a.y[i] = s.proper ? (i % 16 == 1 ? 0.0f : (float)M_PI) : (float)(i % 16 == 1 ? M_PI_2 : -M_PI_2);
        }
        assert_int_equal(qb_quat_from_euler(c, seqs[si], CV(a), OQ(q), N), QB_OK);
        for (size_t i = 0; i < N; i++) {
            double ang[3] = {a.x[i], a.y[i], a.z[i]}, m[9], r[9], v[4];
            double scale = fmax(1, sqrt(ang[0] * ang[0] + ang[1] * ang[1] + ang[2] * ang[2]));
            mat_euler(s, ang, m);
            get4(q, i, v);
            mat_quat(v, r);
            double e = 0;
            for (int k = 0; k < 9; k++) e = fmax(e, fabs(m[k] - r[k]) / scale);
            double ne = fabs(sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]) - 1);
            worst = fmax(worst, e), worst_norm = fmax(worst_norm, ne);
            if (!(e <= 5e-7) || !(ne <= 5e-7))
                fail_msg("%s: element %zu: angles (%.9g, %.9g, %.9g): matrix error %.3g (relative to max(1, "
                         "|angles|)), norm error %.3g", seqs[si], i, ang[0], ang[1], ang[2], e, ne);
        }
    }
    if (getenv("QBT_VERBOSE")) print_message("#   max matrix error %.3g, norm error %.3g\n", worst, worst_norm);
    v3_free(a), q4_free(q);
    qb_context_destroy(c);
}

/* ---- to_euler then from_euler: the same rotation; angles in range; locks pinned ------------- */

static void test_round_trip(void **state)
{
    qb_context *c = ctx_of(state);
    q4 q = q4_new(), back = q4_new();
    v3 a = v3_new();
    double worst = 0;
    for (int si = 0; si < 24; si++) {
        seq_t s = seq_of(seqs[si]);
        uint64_t rng = 77 + (uint64_t)si;
        for (size_t i = 0; i < N; i++) {
            double v[4];
            if (i % 8 == 5) lock_quat(s, urange(&rng, -M_PI, M_PI), urange(&rng, -M_PI, M_PI), i % 16 == 5, v);
            else qbt_random_quat(&rng, v);
            set4(q, i, v);
        }
        assert_int_equal(qb_quat_to_euler(c, seqs[si], CQ(q), OV(a), N), QB_OK);
        assert_int_equal(qb_quat_from_euler(c, seqs[si], CV(a), OQ(back), N), QB_OK);
        for (size_t i = 0; i < N; i++) {
            double u[4], v[4];
            get4(q, i, u), get4(back, i, v);
            float f = a.x[i], m = a.y[i], t = a.z[i];
            int ok = fabsf(f) <= (float)M_PI && fabsf(t) <= (float)M_PI &&
                     (s.proper ? m >= 0 && m <= (float)M_PI : fabsf(m) <= (float)M_PI_2);
            if (!ok) fail_msg("%s: element %zu: angles (%.9g, %.9g, %.9g) out of range", seqs[si], i, f, m, t);
            if (i % 8 == 5 && t != 0)
                fail_msg("%s: element %zu at gimbal lock: third angle %.9g, not 0", seqs[si], i, t);
            double e = rot_angle(u, v);
            worst = fmax(worst, e);
            if (!(e <= 1e-6))
                fail_msg("%s: element %zu: q (%.9g, %.9g, %.9g, %.9g) -> angles (%.9g, %.9g, %.9g) -> a rotation "
                         "%.3g rad away", seqs[si], i, u[0], u[1], u[2], u[3], f, m, t, e);
        }
    }
    if (getenv("QBT_VERBOSE")) print_message("#   max round-trip rotation error %.3g rad\n", worst);
    q4_free(q), q4_free(back), v3_free(a);
    qb_context_destroy(c);
}

/* ---- scipy's answers on fixed inputs (tests/euler_scipy.py) --------------------------------- */

static void test_scipy(void **state)
{
    qb_context *c = ctx_of(state);
    for (size_t r = 0; r < sizeof scipy_from / sizeof scipy_from[0]; r++) {
        float ax = scipy_from[r].angles[0], ay = scipy_from[r].angles[1], az = scipy_from[r].angles[2];
        float o[4];
        assert_int_equal(qb_quat_from_euler(c, scipy_from[r].seq, (qb_const_vec3_soa){&ax, &ay, &az},
                                            (qb_quat_soa){&o[0], &o[1], &o[2], &o[3]}, 1), QB_OK);
        for (int k = 0; k < 4; k++)
            if (!(fabs(o[k] - scipy_from[r].q[k]) <= 1e-6))
                fail_msg("from_euler %s (%.9g, %.9g, %.9g): component %d is %.9g, scipy %.9g", scipy_from[r].seq,
                         ax, ay, az, k, o[k], scipy_from[r].q[k]);
    }
    for (size_t r = 0; r < sizeof scipy_to / sizeof scipy_to[0]; r++) {
        const float *q = scipy_to[r].q;
        const double *want = scipy_to[r].angles;
        float a[3];
        assert_int_equal(qb_quat_to_euler(c, scipy_to[r].seq, (qb_const_quat_soa){&q[0], &q[1], &q[2], &q[3]},
                                          (qb_vec3_soa){&a[0], &a[1], &a[2]}, 1), QB_OK);
        /* the first and third modulo 2 pi (-pi and pi are the same answer), the second as it is */
        double e = fmax(fmax(wrapped(a[0] - want[0]), fabs(a[1] - want[1])), wrapped(a[2] - want[2]));
        if (!(e <= 1e-6) || (scipy_to[r].lock && a[2] != 0))
            fail_msg("to_euler %s (%.9g, %.9g, %.9g, %.9g): (%.9g, %.9g, %.9g), scipy (%.9g, %.9g, %.9g)%s",
                     scipy_to[r].seq, q[0], q[1], q[2], q[3], a[0], a[1], a[2], want[0], want[1], want[2],
                     scipy_to[r].lock ? " (gimbal lock)" : "");
    }
    qb_context_destroy(c);
}

/* ---- log, exp, conjugate, interp_lie: identities --------------------------------------------- */

static void test_rotvec_identities(void **state)
{
    qb_context *c = ctx_of(state);
    q4 q = q4_new(), e = q4_new(), q1 = q4_new(), o = q4_new();
    v3 r = v3_new(), r2 = v3_new();
    float *t = arr();
    uint64_t rng = 5;
    for (size_t i = 0; i < N; i++) {
        set_random(&rng, q, i), set_random(&rng, q1, i);
        t[i] = i % 2 ? 0.0f : 1.0f;
    }
    /* exp(log q) = q on the w >= 0 side; log(exp r) = r for |r| < pi (away from pi) */
    assert_int_equal(qb_quat_log(c, CQ(q), OV(r), N), QB_OK);
    assert_int_equal(qb_quat_exp(c, CV(r), OQ(e), N), QB_OK);
    for (size_t i = 0; i < N; i++) {
        double a[4], b[4], sg;
        get4(q, i, a), get4(e, i, b);
        sg = a[3] < 0 ? -1 : 1;
        double n = sqrt((double)r.x[i] * r.x[i] + (double)r.y[i] * r.y[i] + (double)r.z[i] * r.z[i]);
        assert_true(n <= M_PI + 1e-6);
        for (int k = 0; k < 4; k++)
            if (!(fabs(sg * a[k] - b[k]) <= 1e-6)) fail_msg("exp(log q) != q at element %zu", i);
    }
    assert_int_equal(qb_quat_log(c, CQ(e), OV(r2), N), QB_OK);
    for (size_t i = 0; i < N; i++) {
        double n = sqrt((double)r.x[i] * r.x[i] + (double)r.y[i] * r.y[i] + (double)r.z[i] * r.z[i]);
        if (n > M_PI - 1e-3) continue;
        double d = fmax(fmax(fabs(r.x[i] - r2.x[i]), fabs(r.y[i] - r2.y[i])), fabs(r.z[i] - r2.z[i]));
        if (!(d <= 2e-6)) fail_msg("log(exp r) != r at element %zu: %.3g", i, d);
    }
    /* log of s q, s from 1e-6 to 1e6: the rotation vector of q / |q| (the angle from |v| / |w|) */
    for (size_t i = 0; i < N; i++) {
        double sc = pow(10, urange(&rng, -6, 6));
        e.x[i] = (float)(q.x[i] * sc), e.y[i] = (float)(q.y[i] * sc), e.z[i] = (float)(q.z[i] * sc);
        e.w[i] = (float)(q.w[i] * sc);
    }
    assert_int_equal(qb_quat_log(c, CQ(e), OV(r2), N), QB_OK);
    double worst = 0;
    for (size_t i = 0; i < N; i++) {
        double v[4];
        get4(e, i, v);
        double sg = v[3] < 0 ? -1 : 1, vn = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        double f = vn > 0 ? 2 * atan2(vn, fabs(v[3])) / vn : 2 / fabs(v[3]);
        double d = fmax(fmax(fabs(r2.x[i] - sg * f * v[0]), fabs(r2.y[i] - sg * f * v[1])), fabs(r2.z[i] - sg * f * v[2]));
        worst = fmax(worst, d);
        if (!(d <= 8e-7)) fail_msg("log of a quaternion of length %.3g, element %zu: error %.3g", sqrt(dot_sq(v)), i, d);
    }
    if (getenv("QBT_VERBOSE")) print_message("#   max log error on non-unit q %.3g\n", worst);
    /* the conjugate twice is q, bit for bit; q q* is the identity */
    assert_int_equal(qb_quat_conjugate(c, CQ(q), OQ(e), N), QB_OK);
    assert_int_equal(qb_quat_conjugate(c, CQ(e), OQ(o), N), QB_OK);
    for (size_t i = 0; i < N; i++) {
        assert_memory_equal(&o.x[i], &q.x[i], sizeof(float)), assert_memory_equal(&o.w[i], &q.w[i], sizeof(float));
        assert_true(e.x[i] == -q.x[i] && e.y[i] == -q.y[i] && e.z[i] == -q.z[i] && e.w[i] == q.w[i]);
    }
    assert_int_equal(qb_quat_mul(c, CQ(q), CQ(e), OQ(o), N), QB_OK);
    for (size_t i = 0; i < N; i++)
        assert_true(fabsf(o.x[i]) <= 1e-6f && fabsf(o.y[i]) <= 1e-6f && fabsf(o.z[i]) <= 1e-6f && fabsf(o.w[i] - 1) <= 1e-6f);
    /* interp_lie: t = 1 gives q1 (or -q1: the shorter arc ends at the same rotation), t = 0 q0 */
    assert_int_equal(qb_quat_interp_lie(c, CQ(q), CQ(q1), t, OQ(o), N), QB_OK);
    for (size_t i = 0; i < N; i++) {
        double a[4], b[4];
        get4(t[i] == 0 ? q : q1, i, a), get4(o, i, b);
        double d = rot_angle(a, b);
        if (!(d <= 1.5e-6)) fail_msg("interp_lie at t = %g, element %zu: %.3g rad from the end", (double)t[i], i, d);
    }
    q4_free(q), q4_free(e), q4_free(q1), q4_free(o), v3_free(r), v3_free(r2), qb_aligned_free(t);
    qb_context_destroy(c);
}

/* ---- in place: out is the very input array, bit-identical to out of place -------------------- */

static void copy_arr(float *dst, const float *src) { memcpy(dst, src, N * sizeof(float)); }

static void test_in_place(void **state)
{
    qb_context *c = ctx_of(state);
    q4 q = q4_new(), q1 = q4_new(), ref = q4_new(), io = q4_new(), io1 = q4_new();
    v3 r = v3_new(), vref = v3_new(), vio = v3_new();
    float *t = arr();
    uint64_t rng = 9;
    for (size_t i = 0; i < N; i++) {
        set_random(&rng, q, i), set_random(&rng, q1, i);
        t[i] = (float)urange(&rng, -1, 2);
        r.x[i] = (float)urange(&rng, -4, 4), r.y[i] = (float)urange(&rng, -4, 4), r.z[i] = (float)urange(&rng, -4, 4);
    }
#define LOAD_Q(dst, src) copy_arr(dst.x, src.x), copy_arr(dst.y, src.y), copy_arr(dst.z, src.z), copy_arr(dst.w, src.w)
#define LOAD_V(dst, src) copy_arr(dst.x, src.x), copy_arr(dst.y, src.y), copy_arr(dst.z, src.z)
#define SAME_Q(a, b)                                                                                       \
    assert_memory_equal(a.x, b.x, N * sizeof(float)), assert_memory_equal(a.y, b.y, N * sizeof(float)), \
        assert_memory_equal(a.z, b.z, N * sizeof(float)), assert_memory_equal(a.w, b.w, N * sizeof(float))
#define SAME_V(a, b)                                                                                       \
    assert_memory_equal(a.x, b.x, N * sizeof(float)), assert_memory_equal(a.y, b.y, N * sizeof(float)), \
        assert_memory_equal(a.z, b.z, N * sizeof(float))
    /* conjugate: out == q */
    assert_int_equal(qb_quat_conjugate(c, CQ(q), OQ(ref), N), QB_OK);
    LOAD_Q(io, q);
    assert_int_equal(qb_quat_conjugate(c, CQ(io), OQ(io), N), QB_OK);
    SAME_Q(io, ref);
    /* log: rotvec == (q.x, q.y, q.z) */
    assert_int_equal(qb_quat_log(c, CQ(q), OV(vref), N), QB_OK);
    LOAD_Q(io, q);
    assert_int_equal(qb_quat_log(c, CQ(io), (qb_vec3_soa){io.x, io.y, io.z}, N), QB_OK);
    assert_memory_equal(io.x, vref.x, N * sizeof(float)), assert_memory_equal(io.z, vref.z, N * sizeof(float));
    /* exp: (out.x, out.y, out.z) == rotvec */
    assert_int_equal(qb_quat_exp(c, CV(r), OQ(ref), N), QB_OK);
    LOAD_V(io, r);
    assert_int_equal(qb_quat_exp(c, (qb_const_vec3_soa){io.x, io.y, io.z}, OQ(io), N), QB_OK);
    SAME_Q(io, ref);
    /* interp_lie: out == q0, then out == q1 */
    assert_int_equal(qb_quat_interp_lie(c, CQ(q), CQ(q1), t, OQ(ref), N), QB_OK);
    LOAD_Q(io, q);
    assert_int_equal(qb_quat_interp_lie(c, CQ(io), CQ(q1), t, OQ(io), N), QB_OK);
    SAME_Q(io, ref);
    LOAD_Q(io1, q1);
    assert_int_equal(qb_quat_interp_lie(c, CQ(q), CQ(io1), t, OQ(io1), N), QB_OK);
    SAME_Q(io1, ref);
    /* the Euler sequences permute the streams: out (x, y, z) == angles (x, y, z), and back */
    static const char *const some[] = {"xyz", "ZYX", "xzy", "YXY", "zxz", "XZX"};
    for (size_t k = 0; k < sizeof some / sizeof some[0]; k++) {
        assert_int_equal(qb_quat_to_euler(c, some[k], CQ(q), OV(vref), N), QB_OK);
        LOAD_Q(io, q);
        assert_int_equal(qb_quat_to_euler(c, some[k], CQ(io), (qb_vec3_soa){io.x, io.y, io.z}, N), QB_OK);
        assert_memory_equal(io.x, vref.x, N * sizeof(float)), assert_memory_equal(io.y, vref.y, N * sizeof(float));
        assert_memory_equal(io.z, vref.z, N * sizeof(float));
        assert_int_equal(qb_quat_from_euler(c, some[k], CV(r), OQ(ref), N), QB_OK);
        LOAD_V(io, r);
        assert_int_equal(qb_quat_from_euler(c, some[k], (qb_const_vec3_soa){io.x, io.y, io.z}, OQ(io), N), QB_OK);
        SAME_Q(io, ref);
        /* and every permutation of the output arrays gives the same values, permuted */
        assert_int_equal(qb_quat_to_euler(c, some[k], CQ(q), (qb_vec3_soa){vio.z, vio.x, vio.y}, N), QB_OK);
        SAME_V(((v3){vio.z, vio.x, vio.y}), vref);
    }
    q4_free(q), q4_free(q1), q4_free(ref), q4_free(io), q4_free(io1);
    v3_free(r), v3_free(vref), v3_free(vio), qb_aligned_free(t);
    qb_context_destroy(c);
}

int main(int argc, char **argv)
{
    static const qbt_case cases[] = {
        {"euler-matrices", test_from_euler_matrices, 1}, {"euler-round-trip", test_round_trip, 1},
        {"euler-scipy", test_scipy, 1},                  {"rotvec-identities", test_rotvec_identities, 1},
        {"rotvec-in-place", test_in_place, 1},
    };
    return qbt_run_cases("euler", cases, sizeof cases / sizeof cases[0], NULL, 0, argc, argv);
}
