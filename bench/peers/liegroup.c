/*
 * Peer: interpolation in the Lie group SO(3), in double precision,
 *     R(a) = exp(a log(R1 R0^T)) R0,
 * with rotation matrices only: quaternions are converted to matrices on input and the result
 * back to a quaternion (Shepperd) on output. It follows the same geodesic as slerp along the
 * shortest arc (log picks the angle in [0, pi]), so --compare shows agreement, and its speed
 * row shows what the quaternion route saves.
 */
#include <math.h>

#include "../bench.h"

static void mat_of_quat(const double *q, double *m)
{
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double x = q[0] / n, y = q[1] / n, z = q[2] / n, w = q[3] / n;
    m[0] = 1 - 2 * (y * y + z * z), m[1] = 2 * (x * y - w * z), m[2] = 2 * (x * z + w * y);
    m[3] = 2 * (x * y + w * z), m[4] = 1 - 2 * (x * x + z * z), m[5] = 2 * (y * z - w * x);
    m[6] = 2 * (x * z - w * y), m[7] = 2 * (y * z + w * x), m[8] = 1 - 2 * (x * x + y * y);
}

/* log of a rotation matrix: unit axis u and angle th in [0, pi]; robust near pi, where the
 * axis comes from the symmetric part instead of the (vanishing) skew part */
static void so3_log(const double *r, double *u, double *th)
{
    double v[3] = {0.5 * (r[7] - r[5]), 0.5 * (r[2] - r[6]), 0.5 * (r[3] - r[1])}; /* sin(th) u */
    double c = 0.5 * (r[0] + r[4] + r[8] - 1), s = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (c > 1) c = 1;
    if (c < -1) c = -1;
    *th = atan2(s, c);
    if (c > 0) {
        if (s < 1e-300) {
            u[0] = 1, u[1] = u[2] = 0;
            return;
        }
        for (int i = 0; i < 3; i++) u[i] = v[i] / s;
        return;
    }
    /* R = c I + s [u]x + (1 - c) u u^T: the diagonal gives u_i^2, the largest is the pivot */
    double d[3] = {r[0], r[4], r[8]};
    int p = d[1] > d[0] ? 1 : 0;
    if (d[2] > d[p]) p = 2;
    double up = sqrt(fmax((d[p] - c) / (1 - c), 0));
    double sym[3][3];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) sym[i][j] = 0.5 * (r[3 * i + j] + r[3 * j + i]);
    for (int i = 0; i < 3; i++) u[i] = i == p ? up : sym[p][i] / ((1 - c) * up);
    if (v[p] < 0) /* orient u with the skew part: sin(th) u_p = v_p >= 0 */
        for (int i = 0; i < 3; i++) u[i] = -u[i];
    double n = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (int i = 0; i < 3; i++) u[i] /= n;
}

/* Rodrigues: exp(th [u]x) */
static void so3_exp(const double *u, double th, double *e)
{
    double s = sin(th), k = 1 - cos(th), x = u[0], y = u[1], z = u[2];
    e[0] = 1 - k * (y * y + z * z), e[1] = -s * z + k * x * y, e[2] = s * y + k * x * z;
    e[3] = s * z + k * x * y, e[4] = 1 - k * (x * x + z * z), e[5] = -s * x + k * y * z;
    e[6] = -s * y + k * x * z, e[7] = s * x + k * y * z, e[8] = 1 - k * (x * x + y * y);
}

static void mul3(const double *a, const double *b, double *r)
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) r[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

static void mul3_bt(const double *a, const double *b, double *r) /* a b^T */
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            r[3 * i + j] = a[3 * i] * b[3 * j] + a[3 * i + 1] * b[3 * j + 1] + a[3 * i + 2] * b[3 * j + 2];
}

static void quat_of_mat(const double *m, double *q)
{
    double c[4] = {1 + m[0] - m[4] - m[8], 1 - m[0] + m[4] - m[8], 1 - m[0] - m[4] + m[8], 1 + m[0] + m[4] + m[8]};
    int p = 0;
    for (int i = 1; i < 4; i++)
        if (c[i] > c[p]) p = i;
    double r = 0.5 * sqrt(c[p]), s = 0.25 / r;
    double dx = m[7] - m[5], dy = m[2] - m[6], dz = m[3] - m[1];
    double sxy = m[1] + m[3], sxz = m[2] + m[6], syz = m[5] + m[7];
    switch (p) {
    case 0: q[0] = r, q[1] = sxy * s, q[2] = sxz * s, q[3] = dx * s; break;
    case 1: q[1] = r, q[0] = sxy * s, q[2] = syz * s, q[3] = dy * s; break;
    case 2: q[2] = r, q[0] = sxz * s, q[1] = syz * s, q[3] = dz * s; break;
    default: q[3] = r, q[0] = dx * s, q[1] = dy * s, q[2] = dz * s; break;
    }
}

void peer_lie_slerp(const float *const *in, float *const *out, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        double q0[4] = {in[0][i], in[1][i], in[2][i], in[3][i]}, q1[4] = {in[4][i], in[5][i], in[6][i], in[7][i]};
        double r0[9], r1[9], d[9], e[9], r[9], u[3], th, q[4];
        mat_of_quat(q0, r0);
        mat_of_quat(q1, r1);
        mul3_bt(r1, r0, d);
        so3_log(d, u, &th);
        double a = in[8][i];
        so3_exp(u, a * th, e);
        mul3(e, r0, r);
        quat_of_mat(r, q);
        /* A matrix fixes a quaternion up to sign; slerp's is the one continuous from q0 along
         * the arc: q(a) = (u sin(a th / 2), cos(a th / 2)) q0, so dot(q(a), q0) has the sign of
         * cos(a th / 2) (|q0| = 1). */
        double n0 = sqrt(q0[0] * q0[0] + q0[1] * q0[1] + q0[2] * q0[2] + q0[3] * q0[3]);
        double dot = (q[0] * q0[0] + q[1] * q0[1] + q[2] * q0[2] + q[3] * q0[3]) / n0;
        double want = cos(0.5 * a * th);
        double sg = (dot < 0) != (want < 0) ? -1 : 1;
        out[0][i] = (float)(sg * q[0]), out[1][i] = (float)(sg * q[1]);
        out[2][i] = (float)(sg * q[2]), out[3][i] = (float)(sg * q[3]);
    }
}
