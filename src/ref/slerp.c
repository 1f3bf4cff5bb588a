/* Reference slerp: HIGH in double (textbook formula), FAST as the float Eberly polynomial. */
#include "ref.h"

#include "../poly.h"

/* sin(x) / x, exact to double rounding for all x (the series below 1e-4 avoids 0/0). */
static double sinc(double x)
{
    double x2 = x * x;
    return fabs(x) < 1e-4 ? 1.0 - x2 / 6.0 + x2 * x2 / 120.0 : sin(x) / x;
}

/*
 * slerp(q0, q1, t) = sin((1-t) theta) / sin(theta) q0 + sin(t theta) / sin(theta) q1
 * (Shoemake 1985), on the inputs normalised in double, with q1 negated when dot < 0 (the
 * shorter arc). theta = 2 atan2(|q1 - q0|, |q1 + q0|) is accurate for every angle, where
 * acos(dot) loses half the digits near dot = 1. sin(k theta) / sin(theta) is written as
 * k sinc(k theta) / sinc(theta) so that theta -> 0 needs no special case.
 */
static void slerp_high_1(const float *in, float *out)
{
    double a[4], b[4], s[4], d[4];
    qb_ref_unit4(in, a);
    qb_ref_unit4(in + 4, b);
    double t = in[8];
    if (qb_ref_dot4(a, b) < 0)
        for (int i = 0; i < 4; i++) b[i] = -b[i];
    for (int i = 0; i < 4; i++) {
        s[i] = b[i] + a[i];
        d[i] = b[i] - a[i];
    }
    double theta = 2.0 * atan2(sqrt(qb_ref_dot4(d, d)), sqrt(qb_ref_dot4(s, s)));
    double st = sinc(theta);
    double c0 = (1.0 - t) * sinc((1.0 - t) * theta) / st;
    double c1 = t * sinc(t * theta) / st;
    for (int i = 0; i < 4; i++) out[i] = (float)(c0 * a[i] + c1 * b[i]);
}

/* f(s, x) = sin(s A) / sin(A) with x = cos A, by the Eberly series of src/poly.h. */
static float eberly(float s, float xm1)
{
    float s2 = s * s;
    float acc = 1.0f + (QB_EB_U4 * s2 - QB_EB_V4) * xm1;
    acc = 1.0f + (QB_EB_U3 * s2 - QB_EB_V3) * xm1 * acc;
    acc = 1.0f + (QB_EB_U2 * s2 - QB_EB_V2) * xm1 * acc;
    acc = 1.0f + (QB_EB_U1 * s2 - QB_EB_V1) * xm1 * acc;
    return s * acc;
}

/*
 * FAST: from the midpoint. With a = q0 + q1 (|a| = 2 cos A, A = theta / 2),
 *     slerp = (f(2 - 2t, cos A) q0 + f(2t, cos A) q1) / |a|.
 * Multiplies and adds only, apart from one 1/sqrt; <= 1e-6 for t in [0, 1].
 */
static void slerp_fast_1(const float *in, float *out)
{
    const float *q0 = in, *q1 = in + 4;
    float t = in[8];
    float d = q0[0] * q1[0] + q0[1] * q1[1] + q0[2] * q1[2] + q0[3] * q1[3];
    float sg = d < 0.0f ? -1.0f : 1.0f;
    float aa = 0.0f;
    for (int i = 0; i < 4; i++) {
        float a = q0[i] + sg * q1[i];
        aa += a * a;
    }
    float ra = 1.0f / sqrtf(aa);
    float xm1 = 0.5f * aa * ra - 1.0f; /* cos A - 1 */
    float c0 = eberly(2.0f - 2.0f * t, xm1) * ra;
    float c1 = eberly(2.0f * t, xm1) * ra * sg;
    for (int i = 0; i < 4; i++) out[i] = c0 * q0[i] + c1 * q1[i];
}

QB_REF_KERNEL(slerp_high, QB_OP_SLERP, slerp_high_1)
QB_REF_KERNEL(slerp_fast, QB_OP_SLERP, slerp_fast_1)
QB_REF_KERNEL(slerp_aos_high, QB_OP_SLERP_AOS, slerp_high_1)
QB_REF_KERNEL(slerp_aos_fast, QB_OP_SLERP_AOS, slerp_fast_1)
