/* SIMD Hamilton product (v0, w0)(v1, w1) = (w0 v1 + w1 v0 + v0 x v1, w0 w1 - v0 . v1). */
/*
 * The maths only, written against the vector layer (src/simd/vec.h): src/simd/quat_mul.c builds
 * the CPU kernels from it once per ISA, and the OpenCL program embeds the same text
 * (src/opencl/embed_kernels.py, with kernels/common.cl as its vector layer).
 */
#ifndef QBATCH_SIMD_QUAT_MUL_H
#define QBATCH_SIMD_QUAT_MUL_H

#include "vec.h"

/* out = a b, a and b four vectors each (out may not alias them) */
QB_INLINE void quat_mul_ab(const vf *a, const vf *b, vf *out)
{
    vf ax = a[0], ay = a[1], az = a[2], aw = a[3];
    vf bx = b[0], by = b[1], bz = b[2], bw = b[3];
    out[0] = v_fma(aw, bx, v_fma(bw, ax, v_fms(ay, bz, v_mul(az, by))));
    out[1] = v_fma(aw, by, v_fma(bw, ay, v_fms(az, bx, v_mul(ax, bz))));
    out[2] = v_fma(aw, bz, v_fma(bw, az, v_fms(ax, by, v_mul(ay, bx))));
    out[3] = v_fnma(ax, bx, v_fnma(ay, by, v_fnma(az, bz, v_mul(aw, bw))));
}

QB_INLINE void quat_mul_body(const vf *in, vf *out) { quat_mul_ab(in, in + 4, out); }

#endif /* QBATCH_SIMD_QUAT_MUL_H */
