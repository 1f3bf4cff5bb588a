/*
 * Double-precision quaternion helpers (x, y, z, w; Hamilton) for the C reference and for the
 * production code that builds its tables in double once (palettes, spline records).
 */
#ifndef QBATCH_REF_QUAT_DOUBLE_H
#define QBATCH_REF_QUAT_DOUBLE_H

#include <math.h>

/* o = a b (Hamilton product: R(a b) = R(a) R(b)) */
static inline void qb_dquat_mul(const double *a, const double *b, double *o)
{
    double x = a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1];
    double y = a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0];
    double z = a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3];
    double w = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
    o[0] = x, o[1] = y, o[2] = z, o[3] = w;
}

/* o = R(q) v for unit q: v + w u + v_q x u with u = 2 v_q x v (docs/maths.md, item 3). */
static inline void qb_dquat_rot(const double *q, const double *v, double *o)
{
    double ux = 2.0 * (q[1] * v[2] - q[2] * v[1]);
    double uy = 2.0 * (q[2] * v[0] - q[0] * v[2]);
    double uz = 2.0 * (q[0] * v[1] - q[1] * v[0]);
    o[0] = v[0] + q[3] * ux + (q[1] * uz - q[2] * uy);
    o[1] = v[1] + q[3] * uy + (q[2] * ux - q[0] * uz);
    o[2] = v[2] + q[3] * uz + (q[0] * uy - q[1] * ux);
}

/* q / |q| in place, ((q0 q0 + q1 q1) + q2 q2) + q3 q3 under the root; a zero or non-finite
 * norm reads as the identity (the affine local to model's rule) */
static inline void qb_dquat_unit_or_identity(double *q)
{
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (n > 0 && n < INFINITY)
        for (int k = 0; k < 4; k++) q[k] /= n;
    else
        q[0] = q[1] = q[2] = 0, q[3] = 1;
}

/* R(q) of unit q, row-major */
static inline void qb_dquat_to_mat3(const double *q, double *R)
{
    const double x = q[0], y = q[1], z = q[2], w = q[3];
    R[0] = 1 - 2 * (y * y + z * z), R[1] = 2 * (x * y - w * z), R[2] = 2 * (x * z + w * y);
    R[3] = 2 * (x * y + w * z), R[4] = 1 - 2 * (x * x + z * z), R[5] = 2 * (y * z - w * x);
    R[6] = 2 * (x * z - w * y), R[7] = 2 * (y * z + w * x), R[8] = 1 - 2 * (x * x + y * y);
}

/* the conjugate (the inverse of a unit quaternion) */
static inline void qb_dquat_conj(const double *q, double *o)
{
    o[0] = -q[0], o[1] = -q[1], o[2] = -q[2], o[3] = q[3];
}

/* exp of the rotation vector r: the turn by |r| about r, (sin(|r|/2) r/|r|, cos(|r|/2)) */
static inline void qb_dquat_exp(const double *r, double *q)
{
    double th = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    double k = th > 1e-12 ? sin(0.5 * th) / th : 0.5 - th * th / 48.0;
    q[0] = k * r[0], q[1] = k * r[1], q[2] = k * r[2], q[3] = cos(0.5 * th);
}

/* log: the rotation vector of unit q, the shorter way round (q and -q are one rotation) */
static inline void qb_dquat_log(const double *q, double *r)
{
    double s = q[3] < 0 ? -1.0 : 1.0, w = s * q[3];
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    double k = n > 1e-12 ? 2.0 * atan2(n, w) / n : 2.0 / w;
    for (int e = 0; e < 3; e++) r[e] = s * k * q[e];
}

/*
 * The quaternion of a rotation matrix m (row-major), not normalised: Shepperd ("Quaternion
 * from rotation matrix", J. Guidance and Control 1(3), 1978; docs/maths.md item 7). Of
 * 4w^2 = 1 + tr, 4x^2 = 1 + m00 - m11 - m22 (and y, z alike) take the largest, so the square
 * root never sees a small argument and 180-degree turns are exact; the other three
 * components come from the off-diagonal sums and differences (m21 - m12 = 4wx,
 * m01 + m10 = 4xy, ...).
 */
static inline void qb_dmat3_to_quat(const double *m, double *q)
{
    double tr = m[0] + m[4] + m[8];
    if (tr >= m[0] && tr >= m[4] && tr >= m[8]) {
        double r = sqrt(1 + tr), s = 0.5 / r;
        q[3] = 0.5 * r;
        q[0] = (m[7] - m[5]) * s;
        q[1] = (m[2] - m[6]) * s;
        q[2] = (m[3] - m[1]) * s;
    } else if (m[0] >= m[4] && m[0] >= m[8]) {
        double r = sqrt(1 + m[0] - m[4] - m[8]), s = 0.5 / r;
        q[0] = 0.5 * r;
        q[1] = (m[1] + m[3]) * s;
        q[2] = (m[2] + m[6]) * s;
        q[3] = (m[7] - m[5]) * s;
    } else if (m[4] >= m[8]) {
        double r = sqrt(1 - m[0] + m[4] - m[8]), s = 0.5 / r;
        q[1] = 0.5 * r;
        q[0] = (m[1] + m[3]) * s;
        q[2] = (m[5] + m[7]) * s;
        q[3] = (m[2] - m[6]) * s;
    } else {
        double r = sqrt(1 - m[0] - m[4] + m[8]), s = 0.5 / r;
        q[2] = 0.5 * r;
        q[0] = (m[2] + m[6]) * s;
        q[1] = (m[5] + m[7]) * s;
        q[3] = (m[3] - m[1]) * s;
    }
}

#endif /* QBATCH_REF_QUAT_DOUBLE_H */
