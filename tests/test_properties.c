/*
 * Properties that hold whatever the implementation, checked on the backend QBATCH_BACKEND
 * selects (meson runs this suite once per backend): slerp's end points, its constant angular
 * speed and symmetry, rotation invariants, R(ab) = R(a) R(b), conversion round trips.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "support/qbt.h"
#include "support/skip.h"

#define N 4099

typedef struct {
    float *x, *y, *z, *w;
} q4;

static float *arr(void) { return qb_aligned_alloc(N * sizeof(float)); }
static q4 q4_new(void) { return (q4){arr(), arr(), arr(), arr()}; }
static void q4_free(q4 q) { qb_aligned_free(q.x), qb_aligned_free(q.y), qb_aligned_free(q.z), qb_aligned_free(q.w); }
static qb_const_quat_soa C(q4 q) { return (qb_const_quat_soa){q.x, q.y, q.z, q.w}; }
static qb_quat_soa O(q4 q) { return (qb_quat_soa){q.x, q.y, q.z, q.w}; }

static void random_q4(q4 q, uint64_t seed)
{
    uint64_t s = seed;
    for (int i = 0; i < N; i++) {
        double v[4];
        qbt_random_quat(&s, v);
        q.x[i] = (float)v[0], q.y[i] = (float)v[1], q.z[i] = (float)v[2], q.w[i] = (float)v[3];
    }
}

static qb_context *ctx(qb_accuracy acc)
{
    qb_options o = {.accuracy = acc};
    qb_context *c = NULL;
    assert_int_equal(qb_context_create(&o, &c), QB_OK);
    return c;
}

static double dot4(q4 a, int i, q4 b, int j)
{
    return (double)a.x[i] * b.x[j] + (double)a.y[i] * b.y[j] + (double)a.z[i] * b.z[j] + (double)a.w[i] * b.w[j];
}

/* 4D angle between two quaternions (on the nearer sign) */
static double angle4(q4 a, int i, q4 b, int j)
{
    double d[4] = {a.x[i] - b.x[j], a.y[i] - b.y[j], a.z[i] - b.z[j], a.w[i] - b.w[j]};
    double s[4] = {a.x[i] + b.x[j], a.y[i] + b.y[j], a.z[i] + b.z[j], a.w[i] + b.w[j]};
    double dn = 0, sn = 0;
    for (int k = 0; k < 4; k++) dn += d[k] * d[k], sn += s[k] * s[k];
    return 2 * atan2(sqrt(dn), sqrt(sn));
}

static void slerp_props(qb_accuracy acc, double tol)
{
    qb_context *c = ctx(acc);
    q4 a = q4_new(), b = q4_new(), o = q4_new(), o2 = q4_new(), nb = q4_new();
    float *t = arr();
    random_q4(a, 1), random_q4(b, 2);
    /* ends: t = 0 gives q0, t = 1 gives q1 on q0's hemisphere */
    for (int i = 0; i < N; i++) t[i] = 0;
    assert_int_equal(qb_slerp(c, C(a), C(b), t, O(o), N), QB_OK);
    for (int i = 0; i < N; i++) {
        assert_true(fabs(o.x[i] - a.x[i]) <= tol && fabs(o.w[i] - a.w[i]) <= tol);
        assert_true(fabs(o.y[i] - a.y[i]) <= tol && fabs(o.z[i] - a.z[i]) <= tol);
    }
    for (int i = 0; i < N; i++) t[i] = 1;
    assert_int_equal(qb_slerp(c, C(a), C(b), t, O(o), N), QB_OK);
    for (int i = 0; i < N; i++) {
        float s = dot4(a, i, b, i) < 0 ? -1.0f : 1.0f;
        if (fabs(dot4(a, i, b, i)) < 1e-6) continue;
        assert_true(fabs(o.x[i] - s * b.x[i]) <= tol && fabs(o.w[i] - s * b.w[i]) <= tol);
    }
    /* constant angular speed: angle(q0, slerp(t)) = t angle(q0, q1'), t in [0, 1] */
    for (int i = 0; i < N; i++) t[i] = (float)((i * 37) % 101) / 100.0f;
    assert_int_equal(qb_slerp(c, C(a), C(b), t, O(o), N), QB_OK);
    for (int i = 0; i < N; i++) {
        double full = dot4(a, i, b, i) < 0 ? M_PI - angle4(a, i, b, i) : angle4(a, i, b, i);
        double got = angle4(a, i, o, i);
        if (fabs(dot4(a, i, b, i)) < 1e-6) continue;
        if (fabs(got - t[i] * full) > 4 * tol) fail_msg("element %d: angle %.9g, expected t * %.9g = %.9g", i, got, full, t[i] * full);
    }
    /* symmetry: slerp(q0, q1, t) = slerp(q1, q0, 1 - t), up to the sign of the hemisphere */
    float *t1 = arr();
    for (int i = 0; i < N; i++) t1[i] = 1.0f - t[i];
    assert_int_equal(qb_slerp(c, C(b), C(a), t1, O(o2), N), QB_OK);
    for (int i = 0; i < N; i++) {
        if (fabs(dot4(a, i, b, i)) < 1e-6) continue;
        double s = dot4(o, i, o2, i) < 0 ? -1 : 1;
        assert_true(fabs(o.x[i] - s * o2.x[i]) <= 2 * tol && fabs(o.w[i] - s * o2.w[i]) <= 2 * tol);
    }
    /* the shorter arc: q1 and -q1 give bit-identical results */
    for (int i = 0; i < N; i++) nb.x[i] = -b.x[i], nb.y[i] = -b.y[i], nb.z[i] = -b.z[i], nb.w[i] = -b.w[i];
    assert_int_equal(qb_slerp(c, C(a), C(nb), t, O(o2), N), QB_OK);
    for (int i = 0; i < N; i++)
        if (fabs(dot4(a, i, b, i)) > 1e-6) assert_true(o.x[i] == o2.x[i] && o.w[i] == o2.w[i]);
    /* nlerp meets slerp at the midpoint */
    for (int i = 0; i < N; i++) t[i] = 0.5f;
    assert_int_equal(qb_slerp(c, C(a), C(b), t, O(o), N), QB_OK);
    assert_int_equal(qb_nlerp(c, C(a), C(b), t, O(o2), N), QB_OK);
    for (int i = 0; i < N; i++)
        if (fabs(dot4(a, i, b, i)) > 1e-6) assert_true(fabs(o.x[i] - o2.x[i]) <= 2 * tol && fabs(o.z[i] - o2.z[i]) <= 2 * tol);
    qb_aligned_free(t), qb_aligned_free(t1);
    q4_free(a), q4_free(b), q4_free(o), q4_free(o2), q4_free(nb);
    qb_context_destroy(c);
}

static void test_slerp_high(void **st) { (void)st, slerp_props(QB_ACCURACY_HIGH, 3e-7); }
static void test_slerp_fast(void **st) { (void)st, slerp_props(QB_ACCURACY_FAST, 1e-6); }

static void test_rotate(void **st)
{
    (void)st;
    qb_context *c = ctx(QB_ACCURACY_HIGH);
    q4 q = q4_new(), qc = q4_new();
    float *p[3] = {arr(), arr(), arr()}, *r[3] = {arr(), arr(), arr()}, *b[3] = {arr(), arr(), arr()};
    random_q4(q, 3);
    uint64_t s = 4;
    for (int i = 0; i < N; i++) {
        double sc = pow(10, 6 * qbt_uniform(&s) - 3);
        for (int k = 0; k < 3; k++) p[k][i] = (float)((2 * qbt_uniform(&s) - 1) * sc);
        qc.x[i] = -q.x[i], qc.y[i] = -q.y[i], qc.z[i] = -q.z[i], qc.w[i] = q.w[i];
    }
    assert_int_equal(qb_rotate(c, C(q), (qb_const_vec3_soa){p[0], p[1], p[2]}, (qb_vec3_soa){r[0], r[1], r[2]}, N), QB_OK);
    assert_int_equal(qb_rotate(c, C(qc), (qb_const_vec3_soa){r[0], r[1], r[2]}, (qb_vec3_soa){b[0], b[1], b[2]}, N), QB_OK);
    for (int i = 0; i < N; i++) {
        double lp = sqrt((double)p[0][i] * p[0][i] + (double)p[1][i] * p[1][i] + (double)p[2][i] * p[2][i]);
        double lr = sqrt((double)r[0][i] * r[0][i] + (double)r[1][i] * r[1][i] + (double)r[2][i] * r[2][i]);
        assert_true(fabs(lr - lp) <= 1e-6 * lp);              /* length preserved */
        for (int k = 0; k < 3; k++) assert_true(fabs(b[k][i] - p[k][i]) <= 1.5e-6 * lp); /* inverse */
    }
    for (int k = 0; k < 3; k++) qb_aligned_free(p[k]), qb_aligned_free(r[k]), qb_aligned_free(b[k]);
    q4_free(q), q4_free(qc);
    qb_context_destroy(c);
}

static void mat_of(qb_context *c, q4 q, float **m)
{
    qb_mat3_soa ms;
    for (int k = 0; k < 9; k++) ms.m[k] = m[k];
    assert_int_equal(qb_quat_to_mat3(c, C(q), ms, N), QB_OK);
}

static void test_mul_matches_matrices(void **st)
{
    (void)st;
    qb_context *c = ctx(QB_ACCURACY_HIGH);
    q4 a = q4_new(), b = q4_new(), ab = q4_new();
    float *ma[9], *mb[9], *mab[9];
    for (int k = 0; k < 9; k++) ma[k] = arr(), mb[k] = arr(), mab[k] = arr();
    random_q4(a, 5), random_q4(b, 6);
    assert_int_equal(qb_quat_mul(c, C(a), C(b), O(ab), N), QB_OK);
    mat_of(c, a, ma), mat_of(c, b, mb), mat_of(c, ab, mab);
    for (int i = 0; i < N; i++)
        for (int r = 0; r < 3; r++)
            for (int col = 0; col < 3; col++) {
                double s = 0;
                for (int k = 0; k < 3; k++) s += (double)ma[3 * r + k][i] * mb[3 * k + col][i];
                if (fabs(s - mab[3 * r + col][i]) > 2e-6) fail_msg("R(ab) != R(a) R(b) at %d (%d,%d): %.9g vs %.9g", i, r, col, s, (double)mab[3 * r + col][i]);
            }
    for (int k = 0; k < 9; k++) qb_aligned_free(ma[k]), qb_aligned_free(mb[k]), qb_aligned_free(mab[k]);
    q4_free(a), q4_free(b), q4_free(ab);
    qb_context_destroy(c);
}

static void test_matrix_round_trip(void **st)
{
    (void)st;
    qb_context *c = ctx(QB_ACCURACY_HIGH);
    q4 q = q4_new(), q2 = q4_new();
    float *m[9], *m2[9];
    for (int k = 0; k < 9; k++) m[k] = arr(), m2[k] = arr();
    random_q4(q, 7);
    /* a third of them 180-degree turns (w = 0), some about the coordinate axes */
    for (int i = 0; i < N; i += 3) {
        double n = sqrt((double)q.x[i] * q.x[i] + (double)q.y[i] * q.y[i] + (double)q.z[i] * q.z[i]);
        q.x[i] = (float)(q.x[i] / n), q.y[i] = (float)(q.y[i] / n), q.z[i] = (float)(q.z[i] / n), q.w[i] = 0;
        if (i % 9 == 0) q.x[i] = 1, q.y[i] = q.z[i] = 0;
        if (i % 9 == 3) q.y[i] = 1, q.x[i] = q.z[i] = 0;
    }
    mat_of(c, q, m);
    qb_const_mat3_soa mc;
    for (int k = 0; k < 9; k++) mc.m[k] = m[k];
    assert_int_equal(qb_mat3_to_quat(c, mc, O(q2), N), QB_OK);
    mat_of(c, q2, m2);
    for (int i = 0; i < N; i++) {
        assert_true(q2.w[i] >= 0);
        for (int k = 0; k < 9; k++)
            if (fabs(m[k][i] - m2[k][i]) > 1e-6) fail_msg("round trip element %d entry %d: %.9g vs %.9g", i, k, (double)m[k][i], (double)m2[k][i]);
        /* and the quaternion itself, up to sign */
        double s = dot4(q, i, q2, i) < 0 ? -1 : 1;
        assert_true(fabs(q.x[i] - s * q2.x[i]) <= 1e-6 && fabs(q.w[i] - s * q2.w[i]) <= 1e-6);
    }
    for (int k = 0; k < 9; k++) qb_aligned_free(m[k]), qb_aligned_free(m2[k]);
    q4_free(q), q4_free(q2);
    qb_context_destroy(c);
}

/* axis-angle against Rodrigues' formula R = cos a I + (1 - cos a) n n^T + sin a [n]x */
static void test_axis_angle_rodrigues(void **st)
{
    (void)st;
    qb_context *c = ctx(QB_ACCURACY_HIGH);
    float *ax = arr(), *ay = arr(), *az = arr(), *ang = arr(), *m[9];
    for (int k = 0; k < 9; k++) m[k] = arr();
    q4 q = q4_new();
    uint64_t s = 8;
    for (int i = 0; i < N; i++) {
        ax[i] = (float)(2 * qbt_uniform(&s) - 1), ay[i] = (float)(2 * qbt_uniform(&s) - 1);
        az[i] = (float)(2 * qbt_uniform(&s) - 1), ang[i] = (float)(8 * M_PI * (qbt_uniform(&s) - 0.5));
    }
    assert_int_equal(qb_axis_angle_to_quat(c, (qb_const_vec3_soa){ax, ay, az}, ang, O(q), N), QB_OK);
    mat_of(c, q, m);
    for (int i = 0; i < N; i++) {
        double l = sqrt((double)ax[i] * ax[i] + (double)ay[i] * ay[i] + (double)az[i] * az[i]);
        double n[3] = {ax[i] / l, ay[i] / l, az[i] / l}, ca = cos(ang[i]), sa = sin(ang[i]);
        double K[9] = {0, -n[2], n[1], n[2], 0, -n[0], -n[1], n[0], 0};
        for (int r = 0; r < 3; r++)
            for (int col = 0; col < 3; col++) {
                double R = (r == col ? ca : 0) + (1 - ca) * n[r] * n[col] + sa * K[3 * r + col];
                if (fabs(R - m[3 * r + col][i]) > 2e-6) fail_msg("element %d (%d,%d): %.9g vs %.9g", i, r, col, R, (double)m[3 * r + col][i]);
            }
    }
    qb_aligned_free(ax), qb_aligned_free(ay), qb_aligned_free(az), qb_aligned_free(ang);
    for (int k = 0; k < 9; k++) qb_aligned_free(m[k]);
    q4_free(q);
    qb_context_destroy(c);
}

/* HIGH takes one form for t in [0, 1] and another outside, lane by lane: an element's result
 * must not depend on its neighbours' t. The same pairs are run with every t interior, with
 * every other t moved outside [0, 1], and with whole runs outside; the elements whose t is
 * the same in two runs must come out bit for bit the same. */
static void test_slerp_high_lanes_independent(void **st)
{
    (void)st;
    qb_context *c = ctx(QB_ACCURACY_HIGH);
    q4 a = q4_new(), b = q4_new(), o1 = q4_new(), o2 = q4_new();
    float *t1 = arr(), *t2 = arr();
    random_q4(a, 11), random_q4(b, 12);
    uint64_t s = 13;
    for (int i = 0; i < N; i++) t1[i] = (float)qbt_uniform(&s);
    for (int pattern = 0; pattern < 3; pattern++) {
        for (int i = 0; i < N; i++) {
            int out = pattern == 0 ? i % 2 : pattern == 1 ? (i / 64) % 2 : i % 7 == 3;
            t2[i] = out ? (i % 3 ? 1.75f : -0.5f) : t1[i];
        }
        assert_int_equal(qb_slerp(c, C(a), C(b), t1, O(o1), N), QB_OK);
        assert_int_equal(qb_slerp(c, C(a), C(b), t2, O(o2), N), QB_OK);
        for (int i = 0; i < N; i++)
            if (t2[i] == t1[i]) {
                assert_memory_equal(&o1.x[i], &o2.x[i], sizeof(float));
                assert_memory_equal(&o1.y[i], &o2.y[i], sizeof(float));
                assert_memory_equal(&o1.z[i], &o2.z[i], sizeof(float));
                assert_memory_equal(&o1.w[i], &o2.w[i], sizeof(float));
            }
        /* the outside elements against the same elements alone (n = 1: the masked path) */
        for (int i = 0; i < N; i += 97)
            if (t2[i] != t1[i]) {
                float x, y, z, w;
                qb_const_quat_soa a1 = {&a.x[i], &a.y[i], &a.z[i], &a.w[i]}, b1 = {&b.x[i], &b.y[i], &b.z[i], &b.w[i]};
                assert_int_equal(qb_slerp(c, a1, b1, &t2[i], (qb_quat_soa){&x, &y, &z, &w}, 1), QB_OK);
                assert_memory_equal(&x, &o2.x[i], sizeof x);
                assert_memory_equal(&w, &o2.w[i], sizeof w);
            }
    }
    q4_free(a), q4_free(b), q4_free(o1), q4_free(o2);
    qb_aligned_free(t1), qb_aligned_free(t2);
    qb_context_destroy(c);
}

int main(void)
{
    int skip_status = qbt_skip_unavailable_backend();
    if (skip_status) return skip_status;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_slerp_high),          cmocka_unit_test(test_slerp_fast),
        cmocka_unit_test(test_rotate),              cmocka_unit_test(test_mul_matches_matrices),
        cmocka_unit_test(test_matrix_round_trip),   cmocka_unit_test(test_axis_angle_rodrigues),
        cmocka_unit_test(test_slerp_high_lanes_independent),
    };
    return cmocka_run_group_tests_name("properties", tests, NULL, NULL);
}
