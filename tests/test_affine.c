/*
 * Per-axis scales in model space (qb_local_to_model_affine, qb_local_to_model_affine_batch,
 * qb_palette_matrices_affine, qb_palette_dual_quats_from_matrices) on every backend: against
 * 4x4 matrix products in long double written here, the shear a non-uniform scale makes
 * under a rotation, the batch layout, every backend's bits equal to the scalar backend's,
 * threads, remaps, the rigidity refusal, round trips through the uniform-scale jobs, and the
 * validation messages.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "support/anim.h"

/* ---- the oracle: 4x4 matrices in long double, row-major ---- */

typedef long double mat4[16];

static void mat4_mul(const mat4 a, const mat4 b, mat4 o)
{
    mat4 r;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            long double v = 0;
            for (int k = 0; k < 4; k++) v += a[4 * i + k] * b[4 * k + j];
            r[4 * i + j] = v;
        }
    memcpy(o, r, sizeof r);
}

/* T(t) R(q) S(s) for a quaternion q (normalised here) */
static void mat4_trs(const long double *q_in, const long double *t, const long double *s, mat4 o)
{
    long double n = sqrtl(q_in[0] * q_in[0] + q_in[1] * q_in[1] + q_in[2] * q_in[2] + q_in[3] * q_in[3]);
    long double x = q_in[0] / n, y = q_in[1] / n, z = q_in[2] / n, w = q_in[3] / n;
    mat4 T = {1, 0, 0, t[0], 0, 1, 0, t[1], 0, 0, 1, t[2], 0, 0, 0, 1};
    mat4 R = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), 0,
              2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x), 0,
              2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y), 0,
              0, 0, 0, 1};
    mat4 S = {s[0], 0, 0, 0, 0, s[1], 0, 0, 0, 0, s[2], 0, 0, 0, 0, 1};
    mat4_mul(T, R, o);
    mat4_mul(o, S, o);
}

/* a 3x4 float matrix as a 4x4 */
static void mat4_of(const float *m, mat4 o)
{
    for (int k = 0; k < 12; k++) o[k] = m[k];
    o[12] = o[13] = o[14] = 0, o[15] = 1;
}

/* ---- "3" poses: ten arrays (rotation x y z w, translation x y z, scale x y z) ---- */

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

/* with_t, with_s: translations and scales given (else NULL: zero, unit) */
static qb_const_pose3_soa pose3_in(const pose3_buf *p, int with_t, int with_s)
{
    qb_const_pose3_soa c = {{p->a[0], p->a[1], p->a[2], p->a[3]}, {NULL, NULL, NULL}, {NULL, NULL, NULL}};
    if (with_t) c.translation = (qb_const_vec3_soa){p->a[4], p->a[5], p->a[6]};
    if (with_s) c.scale = (qb_const_vec3_soa){p->a[7], p->a[8], p->a[9]};
    return c;
}

/* n random local transforms: unit rotations (their float rounding left as it is), translations
 * in [-1, 1], per-axis scales of magnitude [0.8, 1.25], about one axis in six mirrored */
static void random_pose3(uint64_t *s, pose3_buf *p, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        double q[4];
        qbt_random_quat(s, q);
        for (int k = 0; k < 4; k++) p->a[k][i] = (float)q[k];
        for (int k = 0; k < 3; k++) p->a[4 + k][i] = (float)urand(s, -1, 1);
        for (int k = 0; k < 3; k++) p->a[7 + k][i] = (float)(urand(s, 0.8, 1.25) * (qbt_next(s) % 6 ? 1 : -1));
    }
}

/* the oracle's model matrices of instance i (local element (j, i) at j * N + i) */
static void oracle_model(const int16_t *par, size_t J, size_t N, size_t i, const pose3_buf *l, int with_t, int with_s,
                         mat4 *M)
{
    for (size_t j = 0; j < J; j++) {
        size_t e = j * N + i;
        long double q[4] = {l->a[0][e], l->a[1][e], l->a[2][e], l->a[3][e]}, t[3] = {0, 0, 0}, s[3] = {1, 1, 1};
        for (int k = 0; k < 3 && with_t; k++) t[k] = l->a[4 + k][e];
        for (int k = 0; k < 3 && with_s; k++) s[k] = l->a[7 + k][e];
        mat4 L;
        mat4_trs(q, t, s, L);
        if (par[j] < 0) memcpy(M[j], L, sizeof L);
        else mat4_mul(M[par[j]], L, M[j]);
    }
}

/* |got - ref| per entry, relative to 1 + the largest entry of its row: the float rounding of
 * the parents' matrices read back carries down the chain */
static double rel_err(const float *got, const long double *ref, int r, int k)
{
    long double big = 0;
    for (int c = 0; c < 4; c++)
        if (fabsl(ref[4 * r + c]) > big) big = fabsl(ref[4 * r + c]);
    return (double)(fabsl(got[4 * r + k] - ref[4 * r + k]) / (1 + big));
}

/* the affine bound: about ten times the largest error measured on the random skeletons
 * here (1.9e-7, relative to 1 + the row's largest entry) */
#define AFFINE_TOL 2e-6

/* local to model, single and batched, with and without translations and scales, against
 * the oracle; the batch layout (instance i's matrices = the single call on instance i's
 * pose); bits equal to the scalar backend's */
static void test_affine_l2m(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 1), *ref_ctx = make_ctx(QB_BACKEND_SCALAR, QB_ACCURACY_HIGH, 1);
    enum { J = 71 };
    int16_t par[J];
    uint64_t s = 2024;
    random_skeleton(&s, par, J);
    static const size_t Ns[] = {1, 2, 5, 17, 40};
    mat4 *ref = malloc(J * sizeof *ref);
    double worst = 0;
    for (size_t ni = 0; ni < sizeof Ns / sizeof Ns[0]; ni++) {
        const size_t N = Ns[ni];
        pose3_buf l = pose3_alloc(J * N, (int)ni), one = pose3_alloc(J, 1);
        random_pose3(&s, &l, J * N);
        float *m = malloc(12 * J * N * sizeof(float)), *m1 = malloc(12 * J * sizeof(float));
        float *ms = malloc(12 * J * N * sizeof(float));
        for (int v = 0; v < 3; v++) {
            int with_t = v != 1, with_s = v != 2;
            qb_const_pose3_soa in = pose3_in(&l, with_t, with_s);
            qb_status st = N == 1 ? qb_local_to_model_affine(ctx, par, J, in, m)
                                  : qb_local_to_model_affine_batch(ctx, par, J, N, in, m);
            if (st != QB_OK) fail_msg("%s", qb_context_last_error(ctx));
            for (size_t i = 0; i < N; i++) {
                oracle_model(par, J, N, i, &l, with_t, with_s, ref);
                for (size_t j = 0; j < J; j++)
                    for (int r = 0; r < 3; r++)
                        for (int k = 0; k < 4; k++) {
                            double err = rel_err(m + 12 * (i * J + j), ref[j], r, k);
                            if (err > worst) worst = err;
                            if (!(err <= AFFINE_TOL))
                                fail_msg("N=%zu variant %d joint %zu instance %zu entry (%d, %d): %.9g vs %.9Lg", N, v,
                                         j, i, r, k, (double)m[12 * (i * J + j) + 4 * (size_t)r + (size_t)k],
                                         ref[j][4 * r + k]);
                        }
                /* instance i alone gives its matrices of the batch */
                for (size_t j = 0; j < J; j++)
                    for (int k = 0; k < 10; k++) one.a[k][j] = l.a[k][j * N + i];
                assert_int_equal(qb_local_to_model_affine(ctx, par, J, pose3_in(&one, with_t, with_s), m1), QB_OK);
                if (!same_bits(m1, m + 12 * i * J, 12 * J)) fail_msg("N=%zu: instance %zu differs from its single call", N, i);
            }
            /* the same bits as the scalar backend */
            st = N == 1 ? qb_local_to_model_affine(ref_ctx, par, J, in, ms)
                        : qb_local_to_model_affine_batch(ref_ctx, par, J, N, in, ms);
            assert_int_equal(st, QB_OK);
            if (!same_bits(m, ms, 12 * J * N)) fail_msg("N=%zu: %s and scalar differ", N, qb_backend_name(b));
        }
        free(m), free(m1), free(ms), free(l.block), free(one.block);
    }
    if (!(worst > 0)) fail_msg("the matrices equal the oracle everywhere: is the oracle the library?");
    free(ref);
    qb_context_destroy(ctx), qb_context_destroy(ref_ctx);
}

/* A scale (2, 1, 1) on a parent, a child turned 45 degrees about z: the child's model A is
 * diag(2, 1, 1) R_z(45) = [[2c, -2c, 0], [c, c, 0], [0, 0, 1]] (c = cos 45), whose first two
 * columns are not orthogonal (dot -3 c^2 = -3/2): shear, which no (rotation, per-axis scale)
 * pair gives. Points go through it as through the two transforms one after the other. */
static void test_affine_shear(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 1);
    const double h = sin(M_PI / 8);
    float rx[2] = {0, 0}, ry[2] = {0, 0}, rz[2] = {0, (float)h}, rw[2] = {1, (float)cos(M_PI / 8)};
    float tx[2] = {0.5f, 1}, ty[2] = {0, 2}, tz[2] = {0, 3}, sx[2] = {2, 1}, sy[2] = {1, 1}, sz[2] = {1, 1};
    qb_const_pose3_soa l = {{rx, ry, rz, rw}, {tx, ty, tz}, {sx, sy, sz}};
    int16_t par[2] = {-1, 0};
    float m[24];
    assert_int_equal(qb_local_to_model_affine(ctx, par, 2, l, m), QB_OK);
    /* the child's rotation as stored in float, so that the closed form compares to 1e-7 */
    double z = rz[1], w = rw[1], n = sqrt(z * z + w * w);
    z /= n, w /= n;
    double cs = 1 - 2 * z * z, sn = 2 * z * w; /* cos and sin of the float rotation's angle */
    const double want[12] = {2 * cs, -2 * sn, 0, 0.5 + 2 * 1, sn, cs, 0, 2, 0, 0, 1, 3};
    for (int k = 0; k < 12; k++)
        if (!(fabs(m[12 + k] - want[k]) <= 1e-6)) fail_msg("child entry %d: %.9g, not %.9g", k, (double)m[12 + k], want[k]);
    double dot01 = (double)m[12] * m[13] + (double)m[16] * m[17] + (double)m[20] * m[21];
    if (!(fabs(dot01 + 3 * cs * sn) <= 1e-6 && fabs(dot01) > 0.4))
        fail_msg("columns 0 and 1: dot %.9g, not the shear's %.9g", dot01, -3 * cs * sn);
    /* a point through the matrix, and through child then parent: p' = R diag(s) p + t */
    const double p[3] = {0.3, -0.7, 1.1};
    double c1[3] = {cs * p[0] - sn * p[1] + 1, sn * p[0] + cs * p[1] + 2, p[2] + 3};
    double pp[3] = {2 * c1[0] + 0.5, c1[1], c1[2]};
    for (int r = 0; r < 3; r++) {
        double v = m[12 + 4 * r] * p[0] + m[12 + 4 * r + 1] * p[1] + m[12 + 4 * r + 2] * p[2] + m[12 + 4 * r + 3];
        if (!(fabs(v - pp[r]) <= 1e-6)) fail_msg("point row %d: %.9g, not %.9g", r, v, pp[r]);
    }
    qb_context_destroy(ctx);
}

/* two threads and all cores give the bits of one thread (instances split across threads) */
static void test_affine_threads(void **state)
{
    qb_backend b = qbt_case_backend(state);
    enum { J = 23, N = 1500 };
    qb_options o1 = {.backend = b}, o2 = {.backend = b, .threads = 2}, oa = {.backend = b, .threads = QB_THREADS_ALL};
    qb_context *c1, *c2, *ca;
    assert_int_equal(qb_context_create(&o1, &c1), QB_OK);
    assert_int_equal(qb_context_create(&o2, &c2), QB_OK);
    assert_int_equal(qb_context_create(&oa, &ca), QB_OK);
    int16_t par[J];
    uint64_t s = 8;
    random_skeleton(&s, par, J);
    pose3_buf l = pose3_alloc(J * N, 0);
    random_pose3(&s, &l, J * N);
    float *m1 = malloc(12 * J * N * sizeof(float)), *m2 = malloc(12 * J * N * sizeof(float));
    assert_int_equal(qb_local_to_model_affine_batch(c1, par, J, N, pose3_in(&l, 1, 1), m1), QB_OK);
    assert_int_equal(qb_local_to_model_affine_batch(c2, par, J, N, pose3_in(&l, 1, 1), m2), QB_OK);
    if (!same_bits(m1, m2, 12 * J * N)) fail_msg("two threads change the result");
    assert_int_equal(qb_local_to_model_affine_batch(ca, par, J, N, pose3_in(&l, 1, 1), m2), QB_OK);
    if (!same_bits(m1, m2, 12 * J * N)) fail_msg("all cores change the result");
    free(m1), free(m2), free(l.block);
    qb_context_destroy(c1), qb_context_destroy(c2), qb_context_destroy(ca);
}

/* random 3x4 matrices [A | t], A with entries in [-1.5, 1.5] */
static void random_matrices(uint64_t *s, float *m, size_t n)
{
    for (size_t e = 0; e < 12 * n; e++) m[e] = (float)urand(s, -1.5, 1.5);
}

/* the affine palette against the oracle's products, with a remap (repeats, out of order) and
 * without; bits equal to the scalar backend's. Bound 2e-7 relative to 1 + |entry|: one
 * rounding of each entry (measured 3.8e-8) */
static void test_palette_affine(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 1), *ref_ctx = make_ctx(QB_BACKEND_SCALAR, QB_ACCURACY_HIGH, 1);
    enum { J = 40, B = 29 };
    uint64_t s = 77;
    float model[12 * J], ib[12 * B], out[12 * B], outs[12 * B];
    uint16_t remap[B];
    random_matrices(&s, model, J), random_matrices(&s, ib, B);
    for (size_t i = 0; i < B; i++) remap[i] = (uint16_t)(i < 3 ? J - 1 - i : qbt_next(&s) % J);
    for (int with_remap = 0; with_remap < 2; with_remap++) {
        const uint16_t *rm = with_remap ? remap : NULL;
        assert_int_equal(qb_palette_matrices_affine(ctx, model, J, rm, ib, B, out), QB_OK);
        for (size_t i = 0; i < B; i++) {
            mat4 M, I, P;
            mat4_of(model + 12 * (rm ? rm[i] : i), M), mat4_of(ib + 12 * i, I);
            mat4_mul(M, I, P);
            for (int k = 0; k < 12; k++)
                if (!(fabsl(out[12 * i + (size_t)k] - P[k]) <= 2e-7L * (1 + fabsl(P[k]))))
                    fail_msg("palette %s entry %zu.%d: %.9g vs %.9Lg", rm ? "remapped" : "direct", i, k,
                             (double)out[12 * i + (size_t)k], P[k]);
        }
        assert_int_equal(qb_palette_matrices_affine(ref_ctx, model, J, rm, ib, B, outs), QB_OK);
        if (!same_bits(out, outs, 12 * B)) fail_msg("%s and scalar differ", qb_backend_name(b));
    }
    qb_context_destroy(ctx), qb_context_destroy(ref_ctx);
}

/* the rotation matrix of unit q (long double), written into the A of a 3x4 float matrix */
static void rigid_matrix(const long double *q, const float *t, float *m)
{
    long double x = q[0], y = q[1], z = q[2], w = q[3];
    long double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
    for (int r = 0; r < 3; r++) {
        for (int k = 0; k < 3; k++) m[4 * r + k] = (float)R[3 * r + k];
        m[4 * r + 3] = t[r];
    }
}

/* dual quaternions of rigid matrices: random rotations and the half turns about x, y, z and
 * near them (each of Shepperd's four branches), against (q, (1/2) (t, 0) q) of the
 * quaternion the matrix was made from, signed so that w >= 0; bits equal to the scalar
 * backend's */
static void test_dual_quats_from_matrices(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 1), *ref_ctx = make_ctx(QB_BACKEND_SCALAR, QB_ACCURACY_HIGH, 1);
    enum { N = 64 };
    uint64_t s = 5;
    long double q[N][4];
    float t[N][3], m[12 * N], dq[8 * N], dqs[8 * N];
    for (size_t i = 0; i < N; i++) {
        if (i < 12) { /* half turns about each axis, exactly and 1e-3 away, and the identity */
            long double e = i % 4 == 3 ? 0 : (i / 4) == 1 ? 1e-3L : (i / 4) == 2 ? -1e-3L : 0;
            long double v[4] = {e, e, e, 1};
            if (i % 4 < 3) v[i % 4] = 1, v[3] = e;
            long double n = sqrtl(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
            for (int k = 0; k < 4; k++) q[i][k] = v[k] / n;
        } else {
            double r[4];
            qbt_random_quat(&s, r);
            for (int k = 0; k < 4; k++) q[i][k] = r[k];
        }
        if (q[i][3] < 0)
            for (int k = 0; k < 4; k++) q[i][k] = -q[i][k];
        for (int k = 0; k < 3; k++) t[i][k] = (float)urand(&s, -3, 3);
        rigid_matrix(q[i], t[i], m + 12 * i);
    }
    assert_int_equal(qb_palette_dual_quats_from_matrices(ctx, m, N, dq), QB_OK);
    for (size_t i = 0; i < N; i++) {
        const long double *r = q[i];
        long double tt[3] = {t[i][0], t[i][1], t[i][2]}, ref[8] = {r[0], r[1], r[2], r[3]};
        ref[4] = 0.5L * (r[3] * tt[0] + tt[1] * r[2] - tt[2] * r[1]);
        ref[5] = 0.5L * (r[3] * tt[1] + tt[2] * r[0] - tt[0] * r[2]);
        ref[6] = 0.5L * (r[3] * tt[2] + tt[0] * r[1] - tt[1] * r[0]);
        ref[7] = -0.5L * (tt[0] * r[0] + tt[1] * r[1] + tt[2] * r[2]);
        /* a half turn has w = 0 and either sign; the matrix's float rounding of 1e-7 becomes
         * an error of about that in q */
        long double sg = 1;
        if (fabsl(r[3]) < 1e-6L) {
            long double d = 0;
            for (int k = 0; k < 4; k++) d += r[k] * dq[8 * i + (size_t)k];
            sg = d < 0 ? -1 : 1;
        }
        for (int k = 0; k < 8; k++)
            if (!(fabsl(dq[8 * i + (size_t)k] - sg * ref[k]) <= 5e-7L)) /* measured 6.7e-8 */
                fail_msg("matrix %zu component %d: %.9g vs %.9Lg", i, k, (double)dq[8 * i + (size_t)k], sg * ref[k]);
    }
    assert_int_equal(qb_palette_dual_quats_from_matrices(ref_ctx, m, N, dqs), QB_OK);
    if (!same_bits(dq, dqs, 8 * N)) fail_msg("%s and scalar differ", qb_backend_name(b));
    qb_context_destroy(ctx), qb_context_destroy(ref_ctx);
}

/* A rigid skeleton (and one of uniform scales) through the affine jobs and through the
 * transform jobs: qb_local_to_model_affine against qb_local_to_model then
 * qb_palette_matrices with an identity inverse bind; the affine palette of real inverse
 * binds against qb_palette_matrices; and (rigid) qb_palette_dual_quats_from_matrices against
 * qb_palette_dual_quats, up to the sign of the dual quaternion. */
static void test_affine_round_trip(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 1);
    enum { J = 50 };
    int16_t par[J];
    uint64_t s = 31;
    random_skeleton(&s, par, J);
    pose_buf l = pose_alloc(J, 0), m = pose_alloc(J, 1), ib = pose_alloc(J, 2), id = pose_alloc(J, 3);
    for (size_t j = 0; j < J; j++) id.r[3][j] = 1, id.s[j] = 1; /* the identity transform */
    float *A = malloc(12 * J * sizeof(float)), *P = malloc(12 * J * sizeof(float)), *IB = malloc(12 * J * sizeof(float));
    float *PA = malloc(12 * J * sizeof(float)), *D = malloc(8 * J * sizeof(float)), *DA = malloc(8 * J * sizeof(float));
    for (int uniform = 0; uniform < 2; uniform++) {
        random_pose(&s, &l, J), random_pose(&s, &ib, J);
        if (!uniform)
            for (size_t j = 0; j < J; j++) l.s[j] = ib.s[j] = 1;
        const float *sc = l.s;
        qb_const_pose3_soa l3 = {{l.r[0], l.r[1], l.r[2], l.r[3]}, {l.t[0], l.t[1], l.t[2]}, {sc, sc, sc}};
        assert_int_equal(qb_local_to_model_affine(ctx, par, J, l3, A), QB_OK);
        assert_int_equal(qb_local_to_model(ctx, par, J, pose_in(&l, 1), pose_out(&m)), QB_OK);
        assert_int_equal(qb_palette_matrices(ctx, pose_in(&m, 1), pose_in(&id, 1), J, P), QB_OK);
        for (size_t e = 0; e < 12 * J; e++)
            if (!(fabs(A[e] - P[e]) <= 5e-6 * (1 + fabs(P[e])))) /* measured 4.9e-7 */
                fail_msg("%s skeleton: joint %zu entry %zu: affine %.9g, transforms %.9g", uniform ? "uniform" : "rigid",
                         e / 12, e % 12, (double)A[e], (double)P[e]);
        /* inverse binds as matrices, then the palettes both ways */
        assert_int_equal(qb_palette_matrices(ctx, pose_in(&ib, 1), pose_in(&id, 1), J, IB), QB_OK);
        assert_int_equal(qb_palette_matrices_affine(ctx, A, J, NULL, IB, J, PA), QB_OK);
        assert_int_equal(qb_palette_matrices(ctx, pose_in(&m, 1), pose_in(&ib, 1), J, P), QB_OK);
        for (size_t e = 0; e < 12 * J; e++)
            if (!(fabs(PA[e] - P[e]) <= 5e-6 * (1 + fabs(P[e])))) /* measured 5.4e-7 */
                fail_msg("%s palette: joint %zu entry %zu: affine %.9g, transforms %.9g", uniform ? "uniform" : "rigid",
                         e / 12, e % 12, (double)PA[e], (double)P[e]);
        if (uniform) continue;
        assert_int_equal(qb_palette_dual_quats_from_matrices(ctx, PA, J, DA), QB_OK);
        assert_int_equal(qb_palette_dual_quats(ctx, pose_in(&m, 0), pose_in(&ib, 0), J, D), QB_OK);
        for (size_t j = 0; j < J; j++) {
            double sg = D[8 * j + 3] < 0 ? -1 : 1; /* DA has w >= 0 */
            for (int k = 0; k < 8; k++)
                if (!(fabs(DA[8 * j + (size_t)k] - sg * D[8 * j + (size_t)k]) <= 4e-6)) /* measured 3.6e-7 */
                    fail_msg("dual quats joint %zu component %d: from matrices %.9g, from transforms %.9g", j, k,
                             (double)DA[8 * j + (size_t)k], sg * D[8 * j + (size_t)k]);
        }
    }
    free(A), free(P), free(IB), free(PA), free(D), free(DA);
    free(l.block), free(m.block), free(ib.block), free(id.block);
    qb_context_destroy(ctx);
}

/* every refusal, naming what it refuses; nothing written on refusal */
static void test_affine_validation(void **state)
{
    (void)state;
    qb_context *ctx = make_ctx(QB_BACKEND_AUTO, QB_ACCURACY_HIGH, 1);
    /* two instances of three joints: (j, i) at 2 j + i */
    float rx[6] = {0}, ry[6] = {0}, rz[6] = {0}, rw[6] = {1, 1, 1, 1, 1, 1};
    float tx[6] = {0}, ty[6] = {0}, tz[6] = {0}, sx[6] = {1, 1, 1, 1, 1, 1}, sy[6] = {1, 1, 1, 1, 1, 1};
    float sz[6] = {1, 1, 1, 1, 1, 1};
    qb_const_pose3_soa l = {{rx, ry, rz, rw}, {tx, ty, tz}, {sx, sy, sz}};
    int16_t par[3] = {-1, 0, 1}, bad_par[3] = {-1, 2, 0};
    float m[36 * 2];
    for (size_t e = 0; e < 72; e++) m[e] = -7;
    expect(ctx, qb_local_to_model_affine_batch(ctx, bad_par, 3, 2, l, m), QB_ERR_INVALID_INPUT, "joint 1: parent 2");
    rw[3] = 1.1f; /* joint 1 instance 1 */
    expect(ctx, qb_local_to_model_affine_batch(ctx, par, 3, 2, l, m), QB_ERR_INVALID_INPUT,
           "joint 1 instance 1: rotation is not a unit quaternion");
    rw[3] = 1, sy[4] = 0; /* joint 2 instance 0 */
    expect(ctx, qb_local_to_model_affine_batch(ctx, par, 3, 2, l, m), QB_ERR_INVALID_INPUT,
           "joint 2 instance 0: scale has a zero component (y = 0)");
    sy[4] = 1, tz[5] = NAN;
    expect(ctx, qb_local_to_model_affine_batch(ctx, par, 3, 2, l, m), QB_ERR_INVALID_INPUT,
           "joint 2 instance 1: translation is not finite");
    tz[5] = 0;
    for (size_t e = 0; e < 72; e++)
        if (m[e] != -7) fail_msg("a refused call wrote model[%zu]", e);
    /* negative scales (mirrors) are accepted */
    sx[0] = -1;
    assert_int_equal(qb_local_to_model_affine_batch(ctx, par, 3, 2, l, m), QB_OK);
    assert_true(m[0] == -1.0f && m[12 * 3] == 1.0f); /* instance 0 joint 0, instance 1 joint 0 */
    sx[0] = 1;
    qb_const_pose3_soa b3 = l;
    b3.scale.z = NULL;
    expect(ctx, qb_local_to_model_affine(ctx, par, 3, b3, m), QB_ERR_INVALID_ARGUMENT, "local.scale.x is set but y or z is NULL");
    b3 = l, b3.rotation.y = NULL;
    expect(ctx, qb_local_to_model_affine(ctx, par, 3, b3, m), QB_ERR_INVALID_ARGUMENT, "local.rotation.y is NULL");
    expect(ctx, qb_local_to_model_affine(ctx, par, 3, l, NULL), QB_ERR_INVALID_ARGUMENT, "model is NULL");
    expect(ctx, qb_local_to_model_affine(ctx, NULL, 3, l, m), QB_ERR_INVALID_ARGUMENT, "parents is NULL");
    expect(ctx, qb_local_to_model_affine(ctx, par, 40000, l, m), QB_ERR_INVALID_ARGUMENT, "int16");
    /* the model matrices over the local arrays */
    float *shared = calloc(12 * 3 + 64, sizeof(float));
    qb_const_pose3_soa ov = l;
    ov.translation.y = shared + 5;
    expect(ctx, qb_local_to_model_affine(ctx, par, 3, ov, shared), QB_ERR_INVALID_ARGUMENT, "overlaps");
    free(shared);
    assert_int_equal(qb_local_to_model_affine(ctx, par, 0, l, NULL), QB_OK); /* no joints: nothing to do */
    /* without check_inputs a zero rotation reads as the identity */
    qb_context *loose = make_ctx(QB_BACKEND_AUTO, QB_ACCURACY_HIGH, 0);
    rw[0] = 0;
    assert_int_equal(qb_local_to_model_affine_batch(loose, par, 3, 2, l, m), QB_OK);
    assert_true(m[0] == 1 && m[5] == 1 && m[10] == 1 && m[1] == 0);
    rw[0] = 1;
    qb_context_destroy(loose);

    /* palettes */
    float model[12 * 4], ib[12 * 3], out[12 * 3];
    for (size_t e = 0; e < 48; e++) model[e] = e % 12 % 5 == 0 ? 1.0f : 0.0f; /* identities */
    for (size_t e = 0; e < 36; e++) ib[e] = model[e], out[e] = -7;
    uint16_t remap[3] = {3, 0, 4};
    expect(ctx, qb_palette_matrices_affine(ctx, model, 4, remap, ib, 3, out), QB_ERR_INVALID_INPUT,
           "remap[2] = 4 is not below joint_count 4");
    expect(ctx, qb_palette_matrices_affine(ctx, model, 2, NULL, ib, 3, out), QB_ERR_INVALID_ARGUMENT,
           "count 3 exceeds joint_count 2");
    remap[2] = 1;
    model[12 * 3 + 6] = INFINITY;
    expect(ctx, qb_palette_matrices_affine(ctx, model, 4, remap, ib, 3, out), QB_ERR_INVALID_INPUT,
           "model matrix 3: row 1 is not finite");
    model[12 * 3 + 6] = 0, ib[12 * 2 + 11] = NAN;
    expect(ctx, qb_palette_matrices_affine(ctx, model, 4, remap, ib, 3, out), QB_ERR_INVALID_INPUT,
           "inverse_bind matrix 2: row 2 is not finite");
    ib[12 * 2 + 11] = 0;
    expect(ctx, qb_palette_matrices_affine(ctx, model, 4, remap, NULL, 3, out), QB_ERR_INVALID_ARGUMENT,
           "inverse_bind is NULL");
    for (size_t e = 0; e < 36; e++)
        if (out[e] != -7) fail_msg("a refused palette wrote out[%zu]", e);
    assert_int_equal(qb_palette_matrices_affine(ctx, model, 4, remap, ib, 3, out), QB_OK);

    /* dual quaternions refuse what is not a rotation, naming the matrix */
    float mats[12 * 3], dq[8 * 3];
    for (size_t e = 0; e < 36; e++) mats[e] = e % 12 % 5 == 0 ? 1.0f : 0.0f;
    for (size_t e = 0; e < 24; e++) dq[e] = -7;
    mats[12 * 1 + 5] = 1.0011f; /* |A^T A - I| entry 2.2e-3 */
    expect(ctx, qb_palette_dual_quats_from_matrices(ctx, mats, 3, dq), QB_ERR_INVALID_INPUT,
           "matrix 1: A is not orthonormal");
    mats[12 * 1 + 5] = 1.0009f; /* 1.8e-3: accepted */
    mats[12 * 2 + 10] = -1;     /* a mirror */
    expect(ctx, qb_palette_dual_quats_from_matrices(ctx, mats, 3, dq), QB_ERR_INVALID_INPUT,
           "matrix 2: A is a reflection");
    mats[12 * 2 + 10] = 1, mats[12 * 2 + 1] = 0.5f; /* shear */
    expect(ctx, qb_palette_dual_quats_from_matrices(ctx, mats, 3, dq), QB_ERR_INVALID_INPUT, "matrix 2: A is not orthonormal");
    for (size_t e = 0; e < 24; e++)
        if (dq[e] != -7) fail_msg("a refused dual quaternion palette wrote out[%zu]", e);
    mats[12 * 2 + 1] = 0, mats[3] = NAN; /* with check_inputs, the row is named */
    expect(ctx, qb_palette_dual_quats_from_matrices(ctx, mats, 3, dq), QB_ERR_INVALID_INPUT, "matrix 0: row 0 is not finite");
    mats[3] = 0;
    assert_int_equal(qb_palette_dual_quats_from_matrices(ctx, mats, 3, dq), QB_OK);
    qb_context_destroy(ctx);
}

/* argv[1], optional: a cmocka test-name filter (meson's anim-affine-opencl-copy-path runs
 * "*opencl"). The affine jobs are one scalar pass on the host for every backend: an OpenCL
 * context computes them on the CPU, with the bits of the others. */
int main(int argc, char **argv)
{
    static const qbt_case cases[] = {
        {"local_to_model_affine", test_affine_l2m, 1},
        {"shear", test_affine_shear, 1},
        {"threads", test_affine_threads, 0},
        {"palette_affine", test_palette_affine, 1},
        {"dual_quats_from_matrices", test_dual_quats_from_matrices, 1},
        {"round_trip", test_affine_round_trip, 1},
    };
    const struct CMUnitTest plain[] = {cmocka_unit_test(test_affine_validation)};
    return qbt_run_cases("affine", cases, sizeof cases / sizeof cases[0], plain, 1, argc, argv);
}
