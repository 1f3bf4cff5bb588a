/* Reference conversions: quaternion <-> matrix, axis-angle, normalisation; in double. */
#include "quat_double.h"
#include "ref.h"

/* R(q) for unit q, scalar-last (docs/maths.md, item 1); q is normalised first. */
static void quat_to_mat3_1(const float *in, float *m)
{
    double q[4];
    qb_ref_unit4(in, q);
    double x = q[0], y = q[1], z = q[2], w = q[3];
    m[0] = (float)(1 - 2 * (y * y + z * z));
    m[1] = (float)(2 * (x * y - w * z));
    m[2] = (float)(2 * (x * z + w * y));
    m[3] = (float)(2 * (x * y + w * z));
    m[4] = (float)(1 - 2 * (x * x + z * z));
    m[5] = (float)(2 * (y * z - w * x));
    m[6] = (float)(2 * (x * z - w * y));
    m[7] = (float)(2 * (y * z + w * x));
    m[8] = (float)(1 - 2 * (x * x + y * y));
}

/* Shepperd's method (quat_double.h, docs/maths.md item 7), normalised and given w >= 0. */
static void mat3_to_quat_1(const float *in, float *out)
{
    double m[9], q[4];
    for (int i = 0; i < 9; i++) m[i] = in[i];
    qb_dmat3_to_quat(m, q);
    double inv = 1.0 / sqrt(qb_ref_dot4(q, q));
    if (q[3] < 0) inv = -inv;
    for (int i = 0; i < 4; i++) out[i] = (float)(q[i] * inv);
}

/* q = (sin(a/2) n, cos(a/2)) with n = axis / |axis|. */
static void axis_angle_to_quat_1(const float *in, float *out)
{
    double ax = in[0], ay = in[1], az = in[2], h = 0.5 * (double)in[3];
    double inv = 1.0 / sqrt(ax * ax + ay * ay + az * az);
    double s = sin(h) * inv;
    out[0] = (float)(ax * s);
    out[1] = (float)(ay * s);
    out[2] = (float)(az * s);
    out[3] = (float)cos(h);
    if (!(inv < INFINITY)) out[3] = NAN; /* zero axis: no rotation is defined */
}

static void quat_normalize_1(const float *in, float *out)
{
    double q[4];
    qb_ref_unit4(in, q);
    for (int i = 0; i < 4; i++) out[i] = (float)q[i];
}

QB_REF_KERNEL(quat_to_mat3, QB_OP_QUAT_TO_MAT3, quat_to_mat3_1)
QB_REF_KERNEL(mat3_to_quat, QB_OP_MAT3_TO_QUAT, mat3_to_quat_1)
QB_REF_KERNEL(axis_angle_to_quat, QB_OP_AXIS_ANGLE_TO_QUAT, axis_angle_to_quat_1)
QB_REF_KERNEL(quat_normalize, QB_OP_QUAT_NORMALIZE, quat_normalize_1)
