/* Reference rotation p' = q p q̄, in double on q normalised. */
#include "ref.h"

/*
 * With q = (v, w) unit: q p q̄ = p + w t + v x t, where t = 2 v x p (expanding the
 * Hamilton products of item 3 in docs/maths.md; 18 multiplies instead of the 27 of R(q) p).
 */
static void rotate_1(const float *in, float *out)
{
    double q[4];
    qb_ref_unit4(in, q);
    double px = in[4], py = in[5], pz = in[6];
    double tx = 2.0 * (q[1] * pz - q[2] * py);
    double ty = 2.0 * (q[2] * px - q[0] * pz);
    double tz = 2.0 * (q[0] * py - q[1] * px);
    out[0] = (float)(px + q[3] * tx + (q[1] * tz - q[2] * ty));
    out[1] = (float)(py + q[3] * ty + (q[2] * tx - q[0] * tz));
    out[2] = (float)(pz + q[3] * tz + (q[0] * ty - q[1] * tx));
}

QB_REF_KERNEL(rotate, QB_OP_ROTATE, rotate_1)
QB_REF_KERNEL(rotate_aos, QB_OP_ROTATE_AOS, rotate_1)
