/*
 * Skinning palettes (qb_palette_matrices, qb_palette_dual_quats) on every backend: against a
 * long-double oracle of model[j] inverse_bind[j], with and without scales; and the dual
 * quaternions' refusal of scale.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "support/anim.h"

/* the composed transform model[j] inverse_bind[j] (qbatch_anim.h): rotation q (4),
 * translation t (3), scale s (1) */
static void oracle_compose(const pose_buf *m, const pose_buf *ib, size_t j, int scale, long double *o)
{
    long double a[4] = {m->r[0][j], m->r[1][j], m->r[2][j], m->r[3][j]};
    long double b[4] = {ib->r[0][j], ib->r[1][j], ib->r[2][j], ib->r[3][j]};
    long double x = a[0], y = a[1], z = a[2], w = a[3];
    o[0] = w * b[0] + x * b[3] + y * b[2] - z * b[1];
    o[1] = w * b[1] - x * b[2] + y * b[3] + z * b[0];
    o[2] = w * b[2] + x * b[1] - y * b[0] + z * b[3];
    o[3] = w * b[3] - x * b[0] - y * b[1] - z * b[2];
    long double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
    long double sm = scale ? m->s[j] : 1, si = scale ? ib->s[j] : 1;
    for (int r = 0; r < 3; r++)
        o[4 + r] = m->t[r][j] + sm * (R[3 * r] * ib->t[0][j] + R[3 * r + 1] * ib->t[1][j] + R[3 * r + 2] * ib->t[2][j]);
    o[7] = sm * si;
}

/* both palettes for joint counts 1..70 against the oracle: matrices [s R(q) | t] with and
 * without scales; dual quaternions (q, (1/2) (t, 0) q) with scales NULL, and with unit scale
 * arrays giving the same bits. Bounds: 4e-7 (relative to 1 + |entry| for the matrices), about
 * ten times the largest errors measured on each backend (3.6e-8 and 5.3e-8). */
static void test_palette(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *ctx = make_ctx(b, QB_ACCURACY_HIGH, 1);
    enum { JMAX = 70 };
    uint64_t s = 31;
    pose_buf m = pose_alloc(JMAX, 1), ib = pose_alloc(JMAX, 2), unit = pose_alloc(JMAX, 0);
    for (size_t j = 0; j < JMAX; j++) unit.s[j] = 1;
    float *mat = malloc(12 * JMAX * sizeof(float)), *dq = malloc(8 * JMAX * sizeof(float));
    float *dq1 = malloc(8 * JMAX * sizeof(float));
    for (size_t J = 1; J <= JMAX; J += J < 20 ? 1 : 7)
        for (int scale = 0; scale < 2; scale++) {
            random_pose(&s, &m, J), random_pose(&s, &ib, J);
            qb_status st = qb_palette_matrices(ctx, pose_in(&m, scale), pose_in(&ib, scale), J, mat);
            if (st != QB_OK) fail_msg("%s", qb_context_last_error(ctx));
            for (size_t j = 0; j < J; j++) {
                long double c[8];
                oracle_compose(&m, &ib, j, scale, c);
                long double x = c[0], y = c[1], z = c[2], w = c[3];
                long double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                                    2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                                    2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
                for (int r = 0; r < 3; r++)
                    for (int k = 0; k < 4; k++) {
                        long double ref = k < 3 ? c[7] * R[3 * r + k] : c[4 + r];
                        float got = mat[12 * j + 4 * (size_t)r + (size_t)k];
                        if (!(fabsl(got - ref) <= 4e-7L * (1 + fabsl(ref))))
                            fail_msg("matrices J=%zu%s joint %zu entry (%d, %d): %.9g vs %.9Lg", J,
                                     scale ? " scaled" : "", j, r, k, (double)got, ref);
                    }
            }
            if (scale) continue;
            st = qb_palette_dual_quats(ctx, pose_in(&m, 0), pose_in(&ib, 0), J, dq);
            if (st != QB_OK) fail_msg("%s", qb_context_last_error(ctx));
            for (size_t j = 0; j < J; j++) {
                long double c[8], ref[8];
                oracle_compose(&m, &ib, j, 0, c);
                const long double *q = c, *t = c + 4;
                for (int e = 0; e < 4; e++) ref[e] = q[e];
                ref[4] = 0.5L * (t[0] * q[3] + t[1] * q[2] - t[2] * q[1]);
                ref[5] = 0.5L * (t[1] * q[3] + t[2] * q[0] - t[0] * q[2]);
                ref[6] = 0.5L * (t[2] * q[3] + t[0] * q[1] - t[1] * q[0]);
                ref[7] = -0.5L * (t[0] * q[0] + t[1] * q[1] + t[2] * q[2]);
                for (int e = 0; e < 8; e++)
                    if (!(fabsl(dq[8 * j + (size_t)e] - ref[e]) <= 4e-7L))
                        fail_msg("dual quats J=%zu joint %zu component %d: %.9g vs %.9Lg", J, j, e,
                                 (double)dq[8 * j + (size_t)e], ref[e]);
            }
            /* unit scale arrays are no scale */
            qb_const_pose_soa m1 = pose_in(&m, 0), ib1 = pose_in(&ib, 0);
            m1.scale = unit.s, ib1.scale = unit.s;
            assert_int_equal(qb_palette_dual_quats(ctx, m1, ib1, J, dq1), QB_OK);
            if (!same_bits(dq, dq1, 8 * J)) fail_msg("dual quats J=%zu: unit scales change the result", J);
        }
    free(mat), free(dq), free(dq1);
    free(m.block), free(ib.block), free(unit.block);
    qb_context_destroy(ctx);
}

/* dual quaternion palette refuses scale, naming the joint */
static void test_palette_validation(void **state)
{
    (void)state;
    qb_context *ctx = make_ctx(QB_BACKEND_AUTO, QB_ACCURACY_HIGH, 1);
    float z[8] = {0, 0, 0, 0, 0, 0, 0, 0}, one[2] = {1, 1};
    float sc[1] = {2};
    qb_const_pose_soa mp1 = {{z, z, z, one}, {z, z, z}, sc}, ib = {{z, z, z, one}, {z, z, z}, NULL};
    float dqo[8];
    expect(ctx, qb_palette_dual_quats(ctx, mp1, ib, 1, dqo), QB_ERR_INVALID_INPUT, "joint 0: composed scale");
    qb_context_destroy(ctx);
}

/* argv[1], optional: a cmocka test-name filter (meson's anim-palette-opencl-copy-path runs
 * "*opencl"). Palettes have no OpenCL kernel: an OpenCL context computes them on the CPU. */
int main(int argc, char **argv)
{
    static const qbt_case cases[] = {
        {"palette", test_palette, 1},
    };
    const struct CMUnitTest plain[] = {cmocka_unit_test(test_palette_validation)};
    return qbt_run_cases("palette", cases, sizeof cases / sizeof cases[0], plain, 1, argc, argv);
}
