/* SIMD nlerp: normalize(q0 + t (q1' - q0)), q1' = ±q1 on q0's hemisphere; SoA and AoS. */
#include "map.h"

QB_INLINE void nlerp_body(const vf *in, vf *out)
{
    const vf *q0 = in, *q1 = in + 4;
    vf t = in[8], r[4];
    vf d = v_dot4(q0, q1);
    vf sg = v_and(d, v_signmask());
    for (int k = 0; k < 4; k++) r[k] = v_fma(t, v_sub(v_xor(q1[k], sg), q0[k]), q0[k]);
    vf inv = v_rsqrt(v_dot4(r, r));
    for (int k = 0; k < 4; k++) out[k] = v_mul(r[k], inv);
}

QB_SOA_KERNEL(nlerp, 9, 4, nlerp_body)
QB_AOS_QQT_KERNEL(nlerp_aos, nlerp_body)
