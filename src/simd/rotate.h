/* SIMD point rotation p' = q p q̄ = p + w t + v x t with t = 2 v x p (q = (v, w) unit). */
/*
 * The maths only, written against the vector layer (src/simd/vec.h): src/simd/rotate.c builds
 * the CPU kernels from it once per ISA, and the OpenCL program embeds the same text
 * (src/opencl/embed_kernels.py, with kernels/common.cl as its vector layer).
 */
#ifndef QBATCH_SIMD_ROTATE_H
#define QBATCH_SIMD_ROTATE_H

#include "vec.h"


QB_INLINE void rotate_body(const vf *in, vf *out)
{
    vf x = in[0], y = in[1], z = in[2], w = in[3];
    vf px = in[4], py = in[5], pz = in[6];
    vf tx = v_fms(y, pz, v_mul(z, py)), ty = v_fms(z, px, v_mul(x, pz));
    vf tz = v_fms(x, py, v_mul(y, px));
    tx = v_add(tx, tx), ty = v_add(ty, ty), tz = v_add(tz, tz);
    out[0] = v_add(v_fma(w, tx, px), v_fms(y, tz, v_mul(z, ty)));
    out[1] = v_add(v_fma(w, ty, py), v_fms(z, tx, v_mul(x, tz)));
    out[2] = v_add(v_fma(w, tz, pz), v_fms(x, ty, v_mul(y, tx)));
}

#endif /* QBATCH_SIMD_ROTATE_H */
