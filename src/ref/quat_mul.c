/* Reference Hamilton product, in double from the float inputs (no normalisation). */
#include "ref.h"

/* (v0, w0)(v1, w1) = (w0 v1 + w1 v0 + v0 x v1, w0 w1 - v0 . v1): R(a b) = R(a) R(b). */
static void quat_mul_1(const float *in, float *out)
{
    double ax = in[0], ay = in[1], az = in[2], aw = in[3];
    double bx = in[4], by = in[5], bz = in[6], bw = in[7];
    out[0] = (float)(aw * bx + bw * ax + (ay * bz - az * by));
    out[1] = (float)(aw * by + bw * ay + (az * bx - ax * bz));
    out[2] = (float)(aw * bz + bw * az + (ax * by - ay * bx));
    out[3] = (float)(aw * bw - (ax * bx + ay * by + az * bz));
}

QB_REF_KERNEL(quat_mul, QB_OP_QUAT_MUL, quat_mul_1)
