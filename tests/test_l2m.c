/*
 * Local to model (qb_local_to_model, qb_local_to_model_batch) on every backend: against a
 * long-double oracle for every batch size, with and without scales, parents in an earlier
 * chunk, in place; and the parent-order check.
 */
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "support/anim.h"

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
    qb_backend b = qbt_case_backend(state);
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

/* a parent that does not precede its joint is refused, naming the joint */
static void test_l2m_validation(void **state)
{
    (void)state;
    qb_context *ctx = make_ctx(QB_BACKEND_AUTO, QB_ACCURACY_HIGH, 1);
    float z[8] = {0, 0, 0, 0, 0, 0, 0, 0}, one[2] = {1, 1}, mo[8][2];
    qb_const_pose_soa lp = {{z, z, z, one}, {z, z, z}, NULL};
    qb_pose_soa mp = {{mo[0], mo[1], mo[2], mo[3]}, {mo[4], mo[5], mo[6]}, NULL};
    int16_t bad[2] = {-1, 1};
    expect(ctx, qb_local_to_model(ctx, bad, 2, lp, mp), QB_ERR_INVALID_INPUT, "joint 1: parent 1");
    qb_context_destroy(ctx);
}

/* argv[1], optional: a cmocka test-name filter (meson's anim-l2m-opencl-copy-path runs
 * "*opencl"). On OpenCL, batches run on the device (kernels/l2m.cl) and a single instance on
 * the best CPU kernel (documented); skips without one. */
int main(int argc, char **argv)
{
    static const qbt_case cases[] = {
        {"local_to_model", test_l2m, 1},
    };
    const struct CMUnitTest plain[] = {cmocka_unit_test(test_l2m_validation)};
    return qbt_run_cases("l2m", cases, sizeof cases / sizeof cases[0], plain, 1, argc, argv);
}
