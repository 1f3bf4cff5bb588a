/*
 * Reference Euler angles in the canonical frame of src/simd/euler.h (slots (q_i, q_j, q_k, w),
 * angles (a, b, c), extrinsic), in double. Every sequence of one kind and one sign e is a
 * relabelling of the axes by a rotation, so the slot values are those of one representative:
 * i = x, j = y (e = +1) or z (e = -1), k the third axis.
 */
#include "ref.h"

static void mul_d(const double *a, const double *b, double *o)
{
    o[0] = a[3] * b[0] + b[3] * a[0] + a[1] * b[2] - a[2] * b[1];
    o[1] = a[3] * b[1] + b[3] * a[1] + a[2] * b[0] - a[0] * b[2];
    o[2] = a[3] * b[2] + b[3] * a[2] + a[0] * b[1] - a[1] * b[0];
    o[3] = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
}

/* q_k(c) q_j(b) q_i(a) (proper: q_i(c) q_j(b) q_i(a)) as the product of the three rotations */
static void from_euler(const float *in, float *out, int proper, int e)
{
    int i = 0, j = e > 0 ? 1 : 2, k = 3 - i - j, axis[3] = {i, j, proper ? i : k};
    double q[3][4] = {{0}}, p[4], r[4];
    for (int n = 0; n < 3; n++) {
        double h = 0.5 * (double)in[n];
        q[n][axis[n]] = sin(h), q[n][3] = cos(h);
    }
    mul_d(q[1], q[0], p);
    mul_d(q[2], p, r);
    out[0] = (float)r[i], out[1] = (float)r[j], out[2] = (float)r[k], out[3] = (float)r[3];
}

/* x wrapped into [-pi, pi] */
static double wrap(double x)
{
    return x > M_PI ? x - 2 * M_PI : x < -M_PI ? x + 2 * M_PI : x;
}

/* Bernardes and Viollet (2022) on the slots, with scipy's gimbal-lock conventions (euler.h) */
static void to_euler(const float *in, float *out, int proper, int e, int intrinsic)
{
    double qi = in[0], qj = in[1], qk = e * (double)in[2], w = in[3];
    double A = proper ? w : w - qj, B = proper ? qi : qi + qk;
    double C = proper ? qj : qj + w, D = proper ? qk : qk - qi;
    double b = 2 * atan2(hypot(C, D), hypot(A, B)), s = atan2(B, A), d = atan2(D, C);
    double a = s - d, c = s + d;
    int lock0 = b < 1e-7, lockpi = b - M_PI > -1e-7;
    if (lock0 || lockpi) {
        double free = lock0 ? 2 * s : (intrinsic ? 2 : -2) * d;
        a = intrinsic ? 0 : free;
        c = intrinsic ? free : 0;
    }
    if (!proper) c *= e, b -= M_PI / 2;
    out[0] = (float)wrap(a), out[1] = (float)b, out[2] = (float)wrap(c);
}

#define FROM(name, proper, e)                                                                   \
    static void name##_1(const float *in, float *out) { from_euler(in, out, proper, e); }
#define TO(name, proper, e, intrinsic)                                                          \
    static void name##_1(const float *in, float *out) { to_euler(in, out, proper, e, intrinsic); }
FROM(from_tb_p, 0, 1) FROM(from_tb_n, 0, -1) FROM(from_pr_p, 1, 1) FROM(from_pr_n, 1, -1)
TO(to_tb_p, 0, 1, 0) TO(to_tb_n, 0, -1, 0) TO(to_pr_p, 1, 1, 0) TO(to_pr_n, 1, -1, 0)
TO(to_tb_pi, 0, 1, 1) TO(to_tb_ni, 0, -1, 1) TO(to_pr_pi, 1, 1, 1) TO(to_pr_ni, 1, -1, 1)

QB_REF_KERNEL(from_euler_tb_p, QB_OP_FROM_EULER + 0, from_tb_p_1)
QB_REF_KERNEL(from_euler_tb_n, QB_OP_FROM_EULER + 1, from_tb_n_1)
QB_REF_KERNEL(from_euler_pr_p, QB_OP_FROM_EULER + 2, from_pr_p_1)
QB_REF_KERNEL(from_euler_pr_n, QB_OP_FROM_EULER + 3, from_pr_n_1)
QB_REF_KERNEL(to_euler_tb_p, QB_OP_TO_EULER + 0, to_tb_p_1)
QB_REF_KERNEL(to_euler_tb_n, QB_OP_TO_EULER + 1, to_tb_n_1)
QB_REF_KERNEL(to_euler_pr_p, QB_OP_TO_EULER + 2, to_pr_p_1)
QB_REF_KERNEL(to_euler_pr_n, QB_OP_TO_EULER + 3, to_pr_n_1)
QB_REF_KERNEL(to_euler_tb_pi, QB_OP_TO_EULER + 4, to_tb_pi_1)
QB_REF_KERNEL(to_euler_tb_ni, QB_OP_TO_EULER + 5, to_tb_ni_1)
QB_REF_KERNEL(to_euler_pr_pi, QB_OP_TO_EULER + 6, to_pr_pi_1)
QB_REF_KERNEL(to_euler_pr_ni, QB_OP_TO_EULER + 7, to_pr_ni_1)
