/* Reference rotation vectors: conjugate, log, exp and the Lie-group interpolation; in double. */
#include "ref.h"

static void quat_conjugate_1(const float *in, float *out)
{
    out[0] = -in[0], out[1] = -in[1], out[2] = -in[2], out[3] = in[3];
}

/* a u of q = +-(sin(a/2) u, cos(a/2)), a = 2 atan2(|v|, |w|) in [0, pi] */
static void log_d(const double *q, double *r)
{
    double sg = q[3] < 0 ? -1 : 1, w = fabs(q[3]);
    double s = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
    double f = s > 0 ? 2 * atan2(s, w) / s : 2 / w;
    for (int k = 0; k < 3; k++) r[k] = sg * f * q[k];
}

/* (sin(a/2) r/a, cos(a/2)), a = |r| */
static void exp_d(const double *r, double *q)
{
    double a = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    double f = a > 1e-8 ? sin(0.5 * a) / a : 0.5 - a * a / 48;
    for (int k = 0; k < 3; k++) q[k] = f * r[k];
    q[3] = cos(0.5 * a);
}

static void mul_d(const double *a, const double *b, double *o)
{
    o[0] = a[3] * b[0] + b[3] * a[0] + a[1] * b[2] - a[2] * b[1];
    o[1] = a[3] * b[1] + b[3] * a[1] + a[2] * b[0] - a[0] * b[2];
    o[2] = a[3] * b[2] + b[3] * a[2] + a[0] * b[1] - a[1] * b[0];
    o[3] = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
}

static void quat_log_1(const float *in, float *out)
{
    double q[4] = {in[0], in[1], in[2], in[3]}, r[3];
    log_d(q, r);
    for (int k = 0; k < 3; k++) out[k] = (float)r[k];
}

static void quat_exp_1(const float *in, float *out)
{
    double r[3] = {in[0], in[1], in[2]}, q[4];
    exp_d(r, q);
    for (int k = 0; k < 4; k++) out[k] = (float)q[k];
}

/* exp(t log(q1 q0^-1)) q0, inputs normalised first */
static void quat_interp_lie_1(const float *in, float *out)
{
    double q0[4], q1[4], c0[4], d[4], r[3], e[4], o[4];
    qb_ref_unit4(in, q0);
    qb_ref_unit4(in + 4, q1);
    c0[0] = -q0[0], c0[1] = -q0[1], c0[2] = -q0[2], c0[3] = q0[3];
    mul_d(q1, c0, d);
    log_d(d, r);
    for (int k = 0; k < 3; k++) r[k] *= (double)in[8];
    exp_d(r, e);
    mul_d(e, q0, o);
    for (int k = 0; k < 4; k++) out[k] = (float)o[k];
}

QB_REF_KERNEL(quat_conjugate, QB_OP_QUAT_CONJUGATE, quat_conjugate_1)
QB_REF_KERNEL(quat_log, QB_OP_QUAT_LOG, quat_log_1)
QB_REF_KERNEL(quat_exp, QB_OP_QUAT_EXP, quat_exp_1)
QB_REF_KERNEL(quat_interp_lie, QB_OP_QUAT_INTERP_LIE, quat_interp_lie_1)
