/* SIMD nlerp: normalize(q0 + t (q1' - q0)), q1' = ±q1 on q0's hemisphere; SoA and AoS. */
/*
 * The maths only, written against the vector layer (src/simd/vec.h): src/simd/nlerp.c builds
 * the CPU kernels from it once per ISA, and the OpenCL program embeds the same text
 * (src/opencl/embed_kernels.py, with kernels/common.cl as its vector layer).
 */
#ifndef QBATCH_SIMD_NLERP_H
#define QBATCH_SIMD_NLERP_H

#include "vec.h"


QB_INLINE void nlerp_body(const vf *in, vf *out)
{
    const vf *q0 = in, *q1 = in + 4;
    vf t = in[8], r[4];
    vf d = v_dot4(q0, q1);
    vf sg = v_and(d, v_signmask());
    QB_UNROLL for (int k = 0; k < 4; k++) r[k] = v_fma(t, v_sub(v_xor(q1[k], sg), q0[k]), q0[k]);
    vf inv = v_rsqrt(v_dot4(r, r));
    QB_UNROLL for (int k = 0; k < 4; k++) out[k] = v_mul(r[k], inv);
}

#endif /* QBATCH_SIMD_NLERP_H */
