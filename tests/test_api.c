/* The API contract: statuses and messages for bad arguments, in-place use, n == 0, options,
 * backend choice (QBATCH_BACKEND, QBATCH_DISABLE_ISA), input checks, names and versions. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "qbatch/qbatch.h"
#include "support/qbt.h"
#include "support/skip.h"

#define N 37

typedef struct {
    float x[N], y[N], z[N], w[N];
} soa4;

static void fill_unit(soa4 *q, float phase)
{
    for (int i = 0; i < N; i++) {
        float a = 0.37f * (float)i + phase, b = 0.11f * (float)i;
        float x = sinf(a) * cosf(b), y = sinf(a) * sinf(b), z = cosf(a) * 0.6f, w = cosf(a) * 0.8f;
        float n = sqrtf(x * x + y * y + z * z + w * w);
        q->x[i] = x / n, q->y[i] = y / n, q->z[i] = z / n, q->w[i] = w / n;
    }
}

static qb_const_quat_soa cq(const soa4 *q) { return (qb_const_quat_soa){q->x, q->y, q->z, q->w}; }
static qb_quat_soa oq(soa4 *q) { return (qb_quat_soa){q->x, q->y, q->z, q->w}; }

static qb_context *ctx_with(qb_backend b, int check)
{
    qb_options o = {0};
    o.backend = b, o.check_inputs = check;
    qb_context *c = NULL;
    assert_int_equal(qb_context_create(&o, &c), QB_OK);
    return c;
}

static void test_null_arguments(void **st)
{
    (void)st;
    qb_context *c = ctx_with(QB_BACKEND_AUTO, 0);
    soa4 a, b, o;
    float t[N] = {0};
    fill_unit(&a, 0), fill_unit(&b, 1);
    qb_const_quat_soa bad = cq(&b);
    bad.z = NULL;
    assert_int_equal(qb_slerp(c, cq(&a), bad, t, oq(&o), N), QB_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(qb_context_last_error(c), "q1.z is NULL"));
    assert_int_equal(qb_slerp(c, cq(&a), cq(&b), NULL, oq(&o), N), QB_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(qb_context_last_error(c), "t is NULL"));
    assert_int_equal(qb_rotate_aos(c, NULL, a.x, o.x, 3), QB_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(qb_context_last_error(c), "qb_rotate_aos"));
    /* n == 0 is a no-op, NULL allowed */
    qb_const_quat_soa z = {0};
    assert_int_equal(qb_slerp(c, z, z, NULL, (qb_quat_soa){0}, 0), QB_OK);
    /* NULL context */
    assert_int_equal(qb_slerp(NULL, cq(&a), cq(&b), t, oq(&o), N), QB_ERR_INVALID_ARGUMENT);
    qb_context_destroy(c);
    qb_context_destroy(NULL);
}

static void test_overlap(void **st)
{
    (void)st;
    qb_context *c = ctx_with(QB_BACKEND_AUTO, 0);
    static float buf[8 * N];
    soa4 a, b;
    float t[N];
    for (int i = 0; i < N; i++) t[i] = 0.25f;
    fill_unit(&a, 0), fill_unit(&b, 1);
    /* output x shifted by one element into q0.x: partial overlap */
    float *q0x = buf;
    memcpy(q0x, a.x, sizeof a.x);
    qb_const_quat_soa q0 = {q0x, a.y, a.z, a.w};
    qb_quat_soa out = {buf + 1, buf + 2 * N, buf + 3 * N, buf + 4 * N};
    assert_int_equal(qb_slerp(c, q0, cq(&b), t, out, N), QB_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(qb_context_last_error(c), "partially overlaps"));
    /* two outputs overlapping each other */
    qb_quat_soa out2 = {buf + 2 * N, buf + 2 * N + 3, buf + 5 * N, buf + 6 * N};
    assert_int_equal(qb_slerp(c, cq(&a), cq(&b), t, out2, N), QB_ERR_INVALID_ARGUMENT);
    /* AoS: out == q0 exactly is in place; out = q0 + 1 float is a partial overlap */
    static float aos0[4 * N], aos1[4 * N], ref[4 * N];
    for (int i = 0; i < N; i++) {
        aos0[4 * i] = a.x[i], aos0[4 * i + 1] = a.y[i], aos0[4 * i + 2] = a.z[i], aos0[4 * i + 3] = a.w[i];
        aos1[4 * i] = b.x[i], aos1[4 * i + 1] = b.y[i], aos1[4 * i + 2] = b.z[i], aos1[4 * i + 3] = b.w[i];
    }
    assert_int_equal(qb_slerp_aos(c, aos0, aos1, t, ref, N), QB_OK);
    assert_int_equal(qb_slerp_aos(c, aos0, aos1, t, aos0 + 1, N - 1), QB_ERR_INVALID_ARGUMENT);
    assert_int_equal(qb_slerp_aos(c, aos0, aos1, t, aos0, N), QB_OK);
    assert_memory_equal(aos0, ref, sizeof ref);
    qb_context_destroy(c);
}

static void test_in_place(void **st)
{
    (void)st;
    qb_backend cpu[QB_BACKEND_COUNT];
    for (int bi = 0, nb = qbt_backends(cpu, 1); bi < nb; bi++) {
        qb_backend be = cpu[bi];
        if (!qb_backend_available(be)) continue;
        qb_context *c = ctx_with(be, 0);
        soa4 a, b, ref, io;
        float t[N];
        for (int i = 0; i < N; i++) t[i] = (float)i / N;
        fill_unit(&a, 0.3f), fill_unit(&b, 1.7f);
        assert_int_equal(qb_slerp(c, cq(&a), cq(&b), t, oq(&ref), N), QB_OK);
        io = a;
        assert_int_equal(qb_slerp(c, cq(&io), cq(&b), t, oq(&io), N), QB_OK);
        assert_memory_equal(&io, &ref, sizeof ref);
        /* rotate in place on the point arrays */
        float px[N], py[N], pz[N], rx[N], ry[N], rz[N];
        for (int i = 0; i < N; i++) px[i] = (float)i, py[i] = 1.0f - (float)i, pz[i] = 0.5f;
        assert_int_equal(qb_rotate(c, cq(&a), (qb_const_vec3_soa){px, py, pz}, (qb_vec3_soa){rx, ry, rz}, N), QB_OK);
        assert_int_equal(qb_rotate(c, cq(&a), (qb_const_vec3_soa){px, py, pz}, (qb_vec3_soa){px, py, pz}, N), QB_OK);
        assert_memory_equal(px, rx, sizeof px);
        assert_memory_equal(pz, rz, sizeof pz);
        qb_context_destroy(c);
    }
}

static void test_options(void **st)
{
    (void)st;
    qb_context *c = NULL;
    qb_options o = {0};
    o.backend = (qb_backend)42;
    assert_int_equal(qb_context_create(&o, &c), QB_ERR_INVALID_ARGUMENT);
    assert_null(c);
    assert_non_null(strstr(qb_last_error_global(), "backend 42"));
    o.backend = QB_BACKEND_AUTO, o.accuracy = (qb_accuracy)7;
    assert_int_equal(qb_context_create(&o, &c), QB_ERR_INVALID_ARGUMENT);
    o.accuracy = QB_ACCURACY_FAST, o.threads = -5;
    assert_int_equal(qb_context_create(&o, &c), QB_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(qb_last_error_global(), "threads"));
    o.threads = 0, o.unit_tolerance = -1;
    assert_int_equal(qb_context_create(&o, &c), QB_ERR_INVALID_ARGUMENT);
    o.unit_tolerance = 0;
    /* the reserved fields: zero, or refused by name */
    o.reserved[7] = 3;
    assert_int_equal(qb_context_create(&o, &c), QB_ERR_INVALID_ARGUMENT);
    assert_null(c);
    assert_non_null(strstr(qb_last_error_global(), "reserved[7] is 3"));
    o.reserved[7] = 0;
    assert_int_equal(qb_context_create(NULL, NULL), QB_ERR_INVALID_ARGUMENT);
    /* zeroed options and NULL mean the same */
    assert_int_equal(qb_context_create(NULL, &c), QB_OK);
    assert_int_equal(qb_context_accuracy(c), QB_ACCURACY_HIGH);
    assert_int_equal(qb_context_threads(c), 1);
    qb_context_destroy(c);
    o.threads = QB_THREADS_ALL;
    assert_int_equal(qb_context_create(&o, &c), QB_OK);
    assert_true(qb_context_threads(c) >= 1);
    assert_int_equal(qb_context_accuracy(c), QB_ACCURACY_FAST);
    qb_context_destroy(c);
}

static void test_backend_choice(void **st)
{
    (void)st;
    const char *saved = getenv("QBATCH_BACKEND");
    char keep[64] = "";
    if (saved) snprintf(keep, sizeof keep, "%s", saved);
    qb_context *c = NULL;
    /* scalar is always there; AUTO never picks OpenCL */
    assert_true(qb_backend_available(QB_BACKEND_SCALAR));
    unsetenv("QBATCH_BACKEND");
    assert_int_equal(qb_context_create(NULL, &c), QB_OK);
    assert_int_equal(qb_context_backend(c), qb_backend_best());
    assert_true(qb_context_backend(c) != QB_BACKEND_OPENCL);
    qb_context_destroy(c);
    /* the environment overrides AUTO only */
    setenv("QBATCH_BACKEND", "scalar", 1);
    assert_int_equal(qb_context_create(NULL, &c), QB_OK);
    assert_int_equal(qb_context_backend(c), QB_BACKEND_SCALAR);
    qb_context_destroy(c);
    if (qb_backend_available(QB_BACKEND_SSE41)) {
        qb_options o = {.backend = QB_BACKEND_SSE41};
        assert_int_equal(qb_context_create(&o, &c), QB_OK);
        assert_int_equal(qb_context_backend(c), QB_BACKEND_SSE41);
        qb_context_destroy(c);
    }
    setenv("QBATCH_BACKEND", "avx9000", 1);
    assert_int_equal(qb_context_create(NULL, &c), QB_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(qb_last_error_global(), "avx9000"));
    /* a CPU without AVX-512 and AVX2 (simulated): AUTO falls to the next path down, and an
     * explicit AVX-512 context is refused with the reason */
    unsetenv("QBATCH_BACKEND");
    setenv("QBATCH_DISABLE_ISA", "avx2", 1);
    qb_backend b = qb_backend_best();
    assert_true(b == QB_BACKEND_SSE41 || b == QB_BACKEND_SCALAR);
    qb_options o = {.backend = QB_BACKEND_AVX512};
    assert_int_equal(qb_context_create(&o, &c), QB_ERR_UNSUPPORTED);
    assert_non_null(strstr(qb_last_error_global(), "avx512"));
    assert_false(qb_backend_available(QB_BACKEND_AVX2));
    setenv("QBATCH_DISABLE_ISA", "sse41", 1);
    assert_int_equal(qb_backend_best(), QB_BACKEND_SCALAR);
    unsetenv("QBATCH_DISABLE_ISA");
    if (saved) setenv("QBATCH_BACKEND", keep, 1);
}

static void test_names(void **st)
{
    (void)st;
    static const char *names[] = {"auto", "scalar", "sse41", "avx2", "avx512", "opencl"};
    for (int i = 0; i < QB_BACKEND_COUNT; i++) {
        assert_string_equal(qb_backend_name((qb_backend)i), names[i]);
        assert_int_equal(qb_backend_from_name(names[i]), i);
    }
    assert_int_equal(qb_backend_from_name("AVX512"), QB_BACKEND_AVX512);
    assert_int_equal(qb_backend_from_name("nope"), -1);
    assert_string_equal(qb_backend_name((qb_backend)99), "unknown");
    assert_string_equal(qb_status_string(QB_ERR_INVALID_INPUT), "invalid input");
    assert_string_equal(qb_status_string((qb_status)99), "unknown status");
    assert_int_equal(qb_version(), QB_VERSION);
    assert_string_equal(qb_version_string(), "0.1.0");
    void *p = qb_aligned_alloc(1000);
    assert_non_null(p);
    assert_int_equal((uintptr_t)p % 64, 0);
    qb_aligned_free(p);
    qb_aligned_free(NULL);
}

static void test_input_checks(void **st)
{
    (void)st;
    qb_backend cpu[QB_BACKEND_COUNT];
    for (int bi = 0, nb = qbt_backends(cpu, 1); bi < nb; bi++) {
        qb_backend be = cpu[bi];
        if (!qb_backend_available(be)) continue;
        qb_context *c = ctx_with(be, 1);
        soa4 a, b, o;
        float t[N];
        for (int i = 0; i < N; i++) t[i] = 0.5f;
        fill_unit(&a, 0), fill_unit(&b, 2);
        memset(&o, 0x55, sizeof o);
        soa4 o0 = o;
        /* a far-from-unit q1 at 17 and a NaN t at 30: the first (17) is named, nothing written */
        b.x[17] *= 1.5f;
        t[30] = NAN;
        assert_int_equal(qb_slerp(c, cq(&a), cq(&b), t, oq(&o), N), QB_ERR_INVALID_INPUT);
        assert_non_null(strstr(qb_context_last_error(c), "element 17 of q1"));
        assert_memory_equal(&o, &o0, sizeof o);
        fill_unit(&b, 2);
        assert_int_equal(qb_slerp(c, cq(&a), cq(&b), t, oq(&o), N), QB_ERR_INVALID_INPUT);
        assert_non_null(strstr(qb_context_last_error(c), "element 30 of t is not finite"));
        t[30] = 0.5f;
        assert_int_equal(qb_slerp(c, cq(&a), cq(&b), t, oq(&o), N), QB_OK);
        /* without checks the bad element only spoils itself */
        qb_context *u = ctx_with(be, 0);
        a.x[5] = a.y[5] = a.z[5] = a.w[5] = 0;
        b.w[9] = INFINITY;
        assert_int_equal(qb_slerp(u, cq(&a), cq(&b), t, oq(&o), N), QB_OK);
        for (int i = 0; i < N; i++)
            if (i != 5 && i != 9) assert_true(isfinite(o.x[i]) && isfinite(o.w[i]));
        /* zero axis, zero normalize input, reflection matrix */
        float ax[N], ay[N], az[N], ang[N];
        for (int i = 0; i < N; i++) ax[i] = 1, ay[i] = 0, az[i] = 0, ang[i] = 0.1f * (float)i;
        ax[3] = 0;
        assert_int_equal(qb_axis_angle_to_quat(c, (qb_const_vec3_soa){ax, ay, az}, ang, oq(&o), N), QB_ERR_INVALID_INPUT);
        assert_non_null(strstr(qb_context_last_error(c), "element 3 of axis is a zero axis"));
        assert_int_equal(qb_axis_angle_to_quat(u, (qb_const_vec3_soa){ax, ay, az}, ang, oq(&o), N), QB_OK);
        assert_true(isnan(o.w[3]) || isnan(o.x[3]));
        float m[9][N];
        for (int i = 0; i < N; i++)
            for (int k = 0; k < 9; k++) m[k][i] = (k % 4 == 0) ? 1.0f : 0.0f;
        m[8][11] = -1; /* a reflection */
        qb_const_mat3_soa mm;
        for (int k = 0; k < 9; k++) mm.m[k] = m[k];
        assert_int_equal(qb_mat3_to_quat(c, mm, oq(&o), N), QB_ERR_INVALID_INPUT);
        assert_non_null(strstr(qb_context_last_error(c), "element 11 of m"));
        qb_context_destroy(u);
        qb_context_destroy(c);
    }
}

/* Euler sequences: anything but three of "xyz" or of "XYZ" with no axis twice in a row is
 * refused by name, whatever n (a wrong seq is a programming error, not data) */
static void test_euler_seq(void **st)
{
    (void)st;
    qb_context *c = ctx_with(QB_BACKEND_AUTO, 0);
    soa4 q, o;
    fill_unit(&q, 0.2f);
    memset(&o, 0x55, sizeof o);
    const soa4 o0 = o;
    float ax[N], ay[N], az[N];
    for (int i = 0; i < N; i++) ax[i] = ay[i] = az[i] = 0.1f * (float)i;
    qb_const_vec3_soa a = {ax, ay, az};
    qb_vec3_soa oa = {o.x, o.y, o.z};
    static const char *const bad[] = {"xxy", "xyy", "XXY", "xyzz", "xy", "x", "xYz", "Xyz", "abc", "", "xyw", "XYZX"};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        char want[64];
        snprintf(want, sizeof want, "seq \"%s\" is not an Euler sequence", bad[k]);
        for (size_t n = 0; n <= N; n += N) {
            assert_int_equal(qb_quat_from_euler(c, bad[k], a, oq(&o), n), QB_ERR_INVALID_ARGUMENT);
            assert_non_null(strstr(qb_context_last_error(c), "qb_quat_from_euler"));
            assert_non_null(strstr(qb_context_last_error(c), want));
            assert_int_equal(qb_quat_to_euler(c, bad[k], cq(&q), oa, n), QB_ERR_INVALID_ARGUMENT);
            assert_non_null(strstr(qb_context_last_error(c), "qb_quat_to_euler"));
            assert_non_null(strstr(qb_context_last_error(c), want));
        }
    }
    assert_memory_equal(&o, &o0, sizeof o);
    assert_int_equal(qb_quat_from_euler(c, NULL, a, oq(&o), N), QB_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(qb_context_last_error(c), "qb_quat_from_euler: seq is NULL"));
    assert_int_equal(qb_quat_to_euler(c, NULL, cq(&q), oa, 0), QB_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(qb_context_last_error(c), "qb_quat_to_euler: seq is NULL"));
    assert_int_equal(qb_quat_to_euler(NULL, "xyz", cq(&q), oa, N), QB_ERR_INVALID_ARGUMENT);
    assert_int_equal(qb_quat_from_euler(NULL, "xyz", a, oq(&o), N), QB_ERR_INVALID_ARGUMENT);
    assert_memory_equal(&o, &o0, sizeof o);
    /* all 24 good ones, and n == 0 with NULL arrays */
    static const char *const good[] = {"xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz",
                                       "XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ"};
    for (size_t k = 0; k < sizeof good / sizeof good[0]; k++) {
        assert_int_equal(qb_quat_from_euler(c, good[k], a, oq(&o), N), QB_OK);
        assert_int_equal(qb_quat_to_euler(c, good[k], cq(&q), oa, N), QB_OK);
        assert_int_equal(qb_quat_from_euler(c, good[k], (qb_const_vec3_soa){0}, (qb_quat_soa){0}, 0), QB_OK);
        assert_int_equal(qb_quat_to_euler(c, good[k], (qb_const_quat_soa){0}, (qb_vec3_soa){0}, 0), QB_OK);
    }
    qb_context_destroy(c);
}

/* NULL arrays of the rotation-vector and Euler calls, named (the Euler calls name whole arrays:
 * their streams are permuted by the sequence) */
static void test_rotvec_null_arguments(void **st)
{
    (void)st;
    qb_context *c = ctx_with(QB_BACKEND_AUTO, 0);
    soa4 a, b, o;
    float t[N], vx[N], vy[N], vz[N];
    for (int i = 0; i < N; i++) t[i] = 0.5f, vx[i] = vy[i] = vz[i] = 0.25f;
    fill_unit(&a, 0), fill_unit(&b, 1);
    qb_const_quat_soa qa = cq(&a), qn = cq(&a);
    qn.y = NULL;
    qb_quat_soa on = oq(&o);
    on.w = NULL;
    qb_const_vec3_soa v = {vx, vy, vz}, vn = {vx, vy, NULL};
    qb_vec3_soa ov = {vx, vy, vz}, ovn = {vx, NULL, vz};
#define REFUSED(call, msg)                                                   \
    do {                                                                     \
        assert_int_equal((call), QB_ERR_INVALID_ARGUMENT);                   \
        assert_non_null(strstr(qb_context_last_error(c), msg " is NULL"));   \
    } while (0)
    REFUSED(qb_quat_conjugate(c, qn, oq(&o), N), "qb_quat_conjugate: q.y");
    REFUSED(qb_quat_conjugate(c, qa, on, N), "qb_quat_conjugate: out.w");
    REFUSED(qb_quat_log(c, qn, ov, N), "qb_quat_log: q.y");
    REFUSED(qb_quat_log(c, qa, ovn, N), "qb_quat_log: rotvec.y");
    REFUSED(qb_quat_exp(c, vn, oq(&o), N), "qb_quat_exp: rotvec.z");
    REFUSED(qb_quat_exp(c, v, on, N), "qb_quat_exp: out.w");
    REFUSED(qb_quat_interp_lie(c, qa, qn, t, oq(&o), N), "qb_quat_interp_lie: q1.y");
    REFUSED(qb_quat_interp_lie(c, qa, cq(&b), NULL, oq(&o), N), "qb_quat_interp_lie: t");
    REFUSED(qb_quat_interp_lie(c, qa, cq(&b), t, on, N), "qb_quat_interp_lie: out.w");
    REFUSED(qb_quat_from_euler(c, "ZYX", vn, oq(&o), N), "qb_quat_from_euler: angles");
    REFUSED(qb_quat_from_euler(c, "xzx", v, on, N), "qb_quat_from_euler: out");
    REFUSED(qb_quat_to_euler(c, "YXY", qn, ov, N), "qb_quat_to_euler: q");
    REFUSED(qb_quat_to_euler(c, "xyz", qa, ovn, N), "qb_quat_to_euler: angles");
#undef REFUSED
    /* NULL context; n == 0 with NULL arrays */
    assert_int_equal(qb_quat_conjugate(NULL, qa, oq(&o), N), QB_ERR_INVALID_ARGUMENT);
    assert_int_equal(qb_quat_log(NULL, qa, ov, N), QB_ERR_INVALID_ARGUMENT);
    assert_int_equal(qb_quat_exp(NULL, v, oq(&o), N), QB_ERR_INVALID_ARGUMENT);
    assert_int_equal(qb_quat_interp_lie(NULL, qa, cq(&b), t, oq(&o), N), QB_ERR_INVALID_ARGUMENT);
    qb_const_quat_soa z = {0};
    assert_int_equal(qb_quat_conjugate(c, z, (qb_quat_soa){0}, 0), QB_OK);
    assert_int_equal(qb_quat_log(c, z, (qb_vec3_soa){0}, 0), QB_OK);
    assert_int_equal(qb_quat_exp(c, (qb_const_vec3_soa){0}, (qb_quat_soa){0}, 0), QB_OK);
    assert_int_equal(qb_quat_interp_lie(c, z, z, NULL, (qb_quat_soa){0}, 0), QB_OK);
    /* a partial overlap through a permuted stream: angles.y one float into q.x */
    static float buf[2 * N];
    memcpy(buf, a.x, sizeof a.x);
    assert_int_equal(qb_quat_to_euler(c, "zxy", (qb_const_quat_soa){buf, a.y, a.z, a.w}, (qb_vec3_soa){vx, buf + 1, vz}, N),
                     QB_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(qb_context_last_error(c), "partially overlaps"));
    qb_context_destroy(c);
}

/* check_inputs on the rotation-vector and Euler calls: the first bad element named, nothing
 * written; without checks a bad element spoils only itself */
static void test_rotvec_input_checks(void **st)
{
    (void)st;
    qb_backend cpu[QB_BACKEND_COUNT];
    for (int bi = 0, nb = qbt_backends(cpu, 1); bi < nb; bi++) {
        qb_backend be = cpu[bi];
        if (!qb_backend_available(be)) continue;
        qb_context *c = ctx_with(be, 1), *u = ctx_with(be, 0);
        soa4 q, q1, o;
        float t[N], ax[N], ay[N], az[N];
        fill_unit(&q, 0.4f), fill_unit(&q1, 1.3f);
        for (int i = 0; i < N; i++) t[i] = 0.3f, ax[i] = 0.1f * (float)i, ay[i] = -0.05f * (float)i, az[i] = 1.0f;
        memset(&o, 0x55, sizeof o);
        const soa4 o0 = o;
        qb_const_vec3_soa a = {ax, ay, az};
        qb_vec3_soa oa = {o.x, o.y, o.z};
        /* every call passes as it is */
        assert_int_equal(qb_quat_conjugate(c, cq(&q), oq(&o), N), QB_OK);
        assert_int_equal(qb_quat_log(c, cq(&q), oa, N), QB_OK);
        assert_int_equal(qb_quat_exp(c, a, oq(&o), N), QB_OK);
        assert_int_equal(qb_quat_interp_lie(c, cq(&q), cq(&q1), t, oq(&o), N), QB_OK);
        assert_int_equal(qb_quat_from_euler(c, "ZYX", a, oq(&o), N), QB_OK);
        assert_int_equal(qb_quat_to_euler(c, "zxz", cq(&q), oa, N), QB_OK);
        o = o0;
        /* a NaN angle at 17 and an infinite one at 30 (every sequence: the angle arrays are
         * permuted for the kernels, the index and the array named must not be) */
        ay[17] = NAN, ax[30] = INFINITY;
        static const char *const some[] = {"xyz", "ZYX", "zxz", "XZX", "yzx", "YXY"};
        for (size_t k = 0; k < sizeof some / sizeof some[0]; k++) {
            assert_int_equal(qb_quat_from_euler(c, some[k], a, oq(&o), N), QB_ERR_INVALID_INPUT);
            assert_non_null(strstr(qb_context_last_error(c), "qb_quat_from_euler: element 17 of angles is not finite"));
            assert_memory_equal(&o, &o0, sizeof o);
        }
        assert_int_equal(qb_quat_exp(c, a, oq(&o), N), QB_ERR_INVALID_INPUT);
        assert_non_null(strstr(qb_context_last_error(c), "qb_quat_exp: element 17 of rotvec is not finite"));
        assert_memory_equal(&o, &o0, sizeof o);
        /* without checks: the others finite */
        assert_int_equal(qb_quat_from_euler(u, "XZX", a, oq(&o), N), QB_OK);
        for (int i = 0; i < N; i++)
            if (i != 17 && i != 30) assert_true(isfinite(o.x[i]) && isfinite(o.y[i]) && isfinite(o.z[i]) && isfinite(o.w[i]));
        o = o0;
        ay[17] = -0.85f, ax[30] = 3.0f;
        /* a non-unit q at 9, a NaN at 20: log and to_euler refuse the first */
        soa4 bad = q;
        bad.z[9] *= 1.5f, bad.w[20] = NAN;
        for (size_t k = 0; k < sizeof some / sizeof some[0]; k++) {
            assert_int_equal(qb_quat_to_euler(c, some[k], cq(&bad), oa, N), QB_ERR_INVALID_INPUT);
            assert_non_null(strstr(qb_context_last_error(c), "qb_quat_to_euler: element 9 of q is not a unit quaternion"));
            assert_memory_equal(&o, &o0, sizeof o);
        }
        assert_int_equal(qb_quat_log(c, cq(&bad), oa, N), QB_ERR_INVALID_INPUT);
        assert_non_null(strstr(qb_context_last_error(c), "qb_quat_log: element 9 of q is not a unit quaternion"));
        assert_memory_equal(&o, &o0, sizeof o);
        assert_int_equal(qb_quat_interp_lie(c, cq(&q), cq(&bad), t, oq(&o), N), QB_ERR_INVALID_INPUT);
        assert_non_null(strstr(qb_context_last_error(c), "qb_quat_interp_lie: element 9 of q1"));
        assert_memory_equal(&o, &o0, sizeof o);
        t[3] = NAN;
        assert_int_equal(qb_quat_interp_lie(c, cq(&q), cq(&q1), t, oq(&o), N), QB_ERR_INVALID_INPUT);
        assert_non_null(strstr(qb_context_last_error(c), "qb_quat_interp_lie: element 3 of t is not finite"));
        assert_memory_equal(&o, &o0, sizeof o);
        /* the conjugate takes any length, not a non-finite one */
        assert_int_equal(qb_quat_conjugate(c, cq(&bad), oq(&o), N), QB_ERR_INVALID_INPUT);
        assert_non_null(strstr(qb_context_last_error(c), "qb_quat_conjugate: element 20 of q is not finite"));
        assert_memory_equal(&o, &o0, sizeof o);
        bad.w[20] = 0.5f;
        assert_int_equal(qb_quat_conjugate(c, cq(&bad), oq(&o), N), QB_OK);
        assert_true(o.z[9] == -bad.z[9] && o.w[9] == bad.w[9]);
        /* without checks log takes any non-zero length: q / |q|'s rotation */
        soa4 big = q;
        for (int i = 0; i < N; i++) big.x[i] *= 3, big.y[i] *= 3, big.z[i] *= 3, big.w[i] *= 3;
        float rx[N], ry[N], rz[N];
        assert_int_equal(qb_quat_log(u, cq(&q), (qb_vec3_soa){rx, ry, rz}, N), QB_OK);
        assert_int_equal(qb_quat_log(u, cq(&big), oa, N), QB_OK);
        for (int i = 0; i < N; i++)
            assert_true(fabsf(o.x[i] - rx[i]) <= 1e-6f && fabsf(o.y[i] - ry[i]) <= 1e-6f && fabsf(o.z[i] - rz[i]) <= 1e-6f);
        qb_context_destroy(u);
        qb_context_destroy(c);
    }
}

/* The input checks screen blocks in float before judging flagged ones exactly (src/check.c,
 * src/simd/screen.c): elements whose norm (or a matrix's Gram entry) sits within ~1e-5 of the
 * tolerance, on either side, anywhere in a call of several blocks, must get the exact verdict
 * (the double rule of the header, recomputed here) and the first bad one must be the one
 * named; so must blocks where every element is close to the bound (the fast screen's sums
 * flag them, the lane screen judges them) and every kind of matrix fault. */
static size_t first_bad_quat(const float *const *q, int stride, size_t n, double tol)
{
    for (size_t i = 0; i < n; i++) {
        double n2 = 0;
        for (int c = 0; c < 4; c++) {
            double v = stride == 1 ? q[c][i] : q[0][i * 4 + (size_t)c];
            n2 += v * v;
        }
        if (fabs(sqrt(n2) - 1.0) > tol) return i;
    }
    return n;
}

static void test_input_check_boundary(void **st)
{
    (void)st;
    enum { M = 2500 };
    static float x[M], y[M], z[M], w[M], aos[4 * M], t[M], o[4 * M], m[9][M];
    uint64_t seed = 7;
    qb_backend cpu[QB_BACKEND_COUNT];
    for (int bi = 0, nb = qbt_backends(cpu, 1); bi < nb; bi++) {
        if (!qb_backend_available(cpu[bi])) continue;
        for (int ti = 0; ti < 2; ti++) {
            float tol = ti ? 1e-2f : 0;
            qb_options opt = {.backend = cpu[bi], .check_inputs = 1, .unit_tolerance = tol};
            double tol_d = ti ? (double)1e-2f : (double)1e-3f;
            qb_context *c = NULL;
            assert_int_equal(qb_context_create(&opt, &c), QB_OK);
            for (int trial = 0; trial < 40; trial++) {
                /* trials 20 on: every element at norm 1 +- 0.9 tol, inside the bound */
                const float near = trial < 20 ? 1.0f : (float)(1 + (trial % 2 ? 0.9 : -0.9) * tol_d);
                for (size_t i = 0; i < M; i++) {
                    x[i] = y[i] = z[i] = 0, w[i] = near, t[i] = 0.5f;
                    for (int k = 0; k < 4; k++) aos[4 * i + (size_t)k] = k == 3 ? near : 0;
                }
                /* a few elements at norm 1 +- tol +- up to 2e-5, at random places (none in
                 * every fourth trial) */
                for (int k = 0; k < (trial % 4 == 3 ? 0 : 4); k++) {
                    size_t i = (size_t)(qbt_uniform(&seed) * M) % M;
                    double side = qbt_uniform(&seed) < 0.5 ? -1 : 1;
                    double nrm = 1 + side * tol_d + (qbt_uniform(&seed) - 0.5) * 4e-5;
                    double a = qbt_uniform(&seed) * 6.28, b = qbt_uniform(&seed) * 3.14;
                    float v[4] = {(float)(nrm * sin(b) * cos(a)), (float)(nrm * sin(b) * sin(a)),
                                  (float)(nrm * cos(b) * 0.6), (float)(nrm * cos(b) * 0.8)};
                    x[i] = v[0], y[i] = v[1], z[i] = v[2], w[i] = v[3];
                    memcpy(aos + 4 * i, v, sizeof v);
                }
                const float *soa_in[4] = {x, y, z, w}, *aos_in[1] = {aos};
                size_t want = first_bad_quat(soa_in, 1, M, tol_d);
                assert_int_equal(want, first_bad_quat(aos_in, 4, M, tol_d));
                qb_const_quat_soa q = {x, y, z, w}, u = {x, y, z, w};
                qb_quat_soa out = {o, o + M, o + 2 * M, o + 3 * M};
                qb_status s1 = qb_slerp(c, u, q, t, out, M);
                qb_status s2 = qb_slerp_aos(c, aos, aos, t, o, M);
                assert_int_equal(s1, want < M ? QB_ERR_INVALID_INPUT : QB_OK);
                assert_int_equal(s2, want < M ? QB_ERR_INVALID_INPUT : QB_OK);
                if (want < M) {
                    char e[64];
                    snprintf(e, sizeof e, "element %zu of q0", want);
                    assert_non_null(strstr(qb_context_last_error(c), e));
                }
            }
            /* matrices (row r, column a at m[3 r + a]): a random column scaled by 1 + e, or
             * two columns turned towards each other by e (their dot product ~ e), |e| within
             * 2e-5 of tol (the Gram entry ~ 2 tol), or 0.9 tol (inside); some flipped columns
             * (a reflection) and non-finite entries; trials 10 on start every matrix at a Gram
             * deviation of 1.5 tol, inside the bound */
            for (int trial = 0; trial < 30; trial++) {
                const float base = trial < 10 ? 1.0f : (float)sqrt(1 + 1.5 * tol_d);
                for (size_t i = 0; i < M; i++)
                    for (int k = 0; k < 9; k++) m[k][i] = k % 4 == 0 ? (k == 8 ? base : 1.0f) : 0.0f;
                size_t bad = M;
                for (int k = 0; k < 4; k++) {
                    size_t i = (size_t)(qbt_uniform(&seed) * M) % M;
                    int kind = (int)(qbt_uniform(&seed) * 5), col = (int)(qbt_uniform(&seed) * 3) % 3;
                    double e = (qbt_uniform(&seed) < 0.2 ? 0.9 * tol_d : tol_d) + (qbt_uniform(&seed) - 0.5) * 4e-5;
                    if (kind == 0) { /* a column scaled */
                        float sc = (float)sqrt(1 + 2 * e);
                        for (int r = 0; r < 3; r++) m[3 * r + col][i] *= sc;
                    } else if (kind == 1) { /* columns col, col + 1 tilted: c_a += t c_b, c_b += t c_a */
                        int b2 = (col + 1) % 3;
                        float ta = (float)(e / 2);
                        for (int r = 0; r < 3; r++) {
                            float ca = m[3 * r + col][i], cb = m[3 * r + b2][i];
                            m[3 * r + col][i] = ca + ta * cb, m[3 * r + b2][i] = cb + ta * ca;
                        }
                    } else if (kind == 2) { /* a reflection */
                        for (int r = 0; r < 3; r++) m[3 * r + col][i] = -m[3 * r + col][i];
                    } else if (kind == 3) { /* not finite, in any entry */
                        m[(int)(qbt_uniform(&seed) * 9) % 9][i] = qbt_uniform(&seed) < 0.5 ? NAN : -INFINITY;
                    } else { /* c2 alone scaled: seen only by the cross-product term */
                        float sc = (float)sqrt(1 + 2 * e);
                        for (int r = 0; r < 3; r++) m[3 * r + 2][i] *= sc;
                    }
                }
                /* the first bad matrix by the header's rule, in double */
                for (size_t i = 0; i < M && bad == M; i++) {
                    double v[9], worst = 0, det;
                    int finite = 1;
                    for (int k = 0; k < 9; k++) v[k] = m[k][i], finite &= isfinite(v[k]) != 0;
                    for (int a = 0; a < 3; a++)
                        for (int b = a; b < 3; b++) {
                            double dot = v[a] * v[b] + v[3 + a] * v[3 + b] + v[6 + a] * v[6 + b];
                            worst = fmax(worst, fabs(dot - (a == b)));
                        }
                    det = v[0] * (v[4] * v[8] - v[5] * v[7]) - v[1] * (v[3] * v[8] - v[5] * v[6]) +
                          v[2] * (v[3] * v[7] - v[4] * v[6]);
                    if (!finite || worst > 2 * tol_d || det < 0) bad = i;
                }
                qb_const_mat3_soa mm;
                for (int k = 0; k < 9; k++) mm.m[k] = m[k];
                qb_status s3 = qb_mat3_to_quat(c, mm, (qb_quat_soa){o, o + M, o + 2 * M, o + 3 * M}, M);
                assert_int_equal(s3, bad < M ? QB_ERR_INVALID_INPUT : QB_OK);
                if (bad < M) {
                    char e[64];
                    snprintf(e, sizeof e, "element %zu of m", bad);
                    assert_non_null(strstr(qb_context_last_error(c), e));
                }
            }
            qb_context_destroy(c);
        }
    }
}

int main(void)
{
    int skip_status = qbt_skip_unavailable_backend();
    if (skip_status) return skip_status;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_null_arguments), cmocka_unit_test(test_overlap),
        cmocka_unit_test(test_in_place),       cmocka_unit_test(test_options),
        cmocka_unit_test(test_backend_choice), cmocka_unit_test(test_names),
        cmocka_unit_test(test_input_checks),   cmocka_unit_test(test_input_check_boundary),
        cmocka_unit_test(test_euler_seq),      cmocka_unit_test(test_rotvec_null_arguments),
        cmocka_unit_test(test_rotvec_input_checks),
    };
    return cmocka_run_group_tests_name("api", tests, NULL, NULL);
}
