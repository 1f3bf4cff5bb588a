/* SIMD Hamilton product (v0, w0)(v1, w1) = (w0 v1 + w1 v0 + v0 x v1, w0 w1 - v0 . v1). */
/*
 * The maths only, written against the vector layer (src/simd/vec.h): src/simd/quat_mul.c builds
 * the CPU kernels from it once per ISA, and the OpenCL program embeds the same text
 * (src/opencl/embed_kernels.py, with kernels/common.cl as its vector layer).
 */
#ifndef QBATCH_SIMD_QUAT_MUL_H
#define QBATCH_SIMD_QUAT_MUL_H

#include "vec.h"


QB_INLINE void quat_mul_body(const vf *in, vf *out)
{
    vf ax = in[0], ay = in[1], az = in[2], aw = in[3];
    vf bx = in[4], by = in[5], bz = in[6], bw = in[7];
    out[0] = v_fma(aw, bx, v_fma(bw, ax, v_fms(ay, bz, v_mul(az, by))));
    out[1] = v_fma(aw, by, v_fma(bw, ay, v_fms(az, bx, v_mul(ax, bz))));
    out[2] = v_fma(aw, bz, v_fma(bw, az, v_fms(ax, by, v_mul(ay, bx))));
    out[3] = v_fnma(ax, bx, v_fnma(ay, by, v_fnma(az, bz, v_mul(aw, bw))));
}

#endif /* QBATCH_SIMD_QUAT_MUL_H */
