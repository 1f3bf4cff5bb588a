/* Reference nlerp: normalize((1 - t) q0 + t q1'), q1' = -q1 when dot < 0; in double. */
#include "ref.h"

static void nlerp_1(const float *in, float *out)
{
    double a[4], b[4], r[4];
    qb_ref_unit4(in, a);
    qb_ref_unit4(in + 4, b);
    double t = in[8];
    double sg = qb_ref_dot4(a, b) < 0 ? -1.0 : 1.0;
    for (int i = 0; i < 4; i++) r[i] = (1.0 - t) * a[i] + t * sg * b[i];
    double inv = 1.0 / sqrt(qb_ref_dot4(r, r));
    for (int i = 0; i < 4; i++) out[i] = (float)(r[i] * inv);
}

QB_REF_KERNEL(nlerp, QB_OP_NLERP, nlerp_1)
QB_REF_KERNEL(nlerp_aos, QB_OP_NLERP_AOS, nlerp_1)
