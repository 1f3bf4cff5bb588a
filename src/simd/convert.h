/* SIMD conversions: quaternion <-> matrix (Shepperd, branch-free), axis-angle, normalise. */
/*
 * The maths only, written against the vector layer (src/simd/vec.h): src/simd/convert.c builds
 * the CPU kernels from it once per ISA, and the OpenCL program embeds the same text
 * (src/opencl/embed_kernels.py, with kernels/common.cl as its vector layer).
 */
#ifndef QBATCH_SIMD_CONVERT_H
#define QBATCH_SIMD_CONVERT_H

#include "vec.h"
#include "trig.h"

/* R(q) for unit q (scalar-last, docs/maths.md item 1), in FMA form. */
QB_INLINE void quat_to_mat3_body(const vf *in, vf *m)
{
    vf x = in[0], y = in[1], z = in[2], w = in[3], one = v_set1(1.0f);
    vf x2 = v_add(x, x), y2 = v_add(y, y), z2 = v_add(z, z);
    m[0] = v_fnma(y2, y, v_fnma(z2, z, one));
    m[1] = v_fms(x2, y, v_mul(z2, w));
    m[2] = v_fma(x2, z, v_mul(y2, w));
    m[3] = v_fma(x2, y, v_mul(z2, w));
    m[4] = v_fnma(x2, x, v_fnma(z2, z, one));
    m[5] = v_fms(y2, z, v_mul(x2, w));
    m[6] = v_fms(x2, z, v_mul(y2, w));
    m[7] = v_fma(y2, z, v_mul(x2, w));
    m[8] = v_fnma(x2, x, v_fnma(y2, y, one));
}

/*
 * Shepperd's method without branches: all four pivots' 4c^2 arguments are formed, the
 * largest diagonal term picks one lane by lane, s = 1 / (4c) = 0.5 / sqrt(4c^2), and each
 * component is selected among pivot value and off-diagonal sum/difference times s.
 */
QB_INLINE void mat3_to_quat_body(const vf *m, vf *out)
{
    vf one = v_set1(1.0f);
    vf tr = v_add(v_add(m[0], m[4]), m[8]);
    vm pw = v_mand(v_mnot(v_lt(tr, m[0])), v_mand(v_mnot(v_lt(tr, m[4])), v_mnot(v_lt(tr, m[8]))));
    vm px = v_mand(v_mnot(pw), v_mand(v_mnot(v_lt(m[0], m[4])), v_mnot(v_lt(m[0], m[8]))));
    vm py = v_mand(v_mnot(v_mor(pw, px)), v_mnot(v_lt(m[4], m[8])));
    vf rw = v_add(one, tr);
    vf rx = v_add(one, v_sub(v_sub(m[0], m[4]), m[8]));
    vf ry = v_add(one, v_sub(v_sub(m[4], m[0]), m[8]));
    vf rz = v_add(one, v_sub(v_sub(m[8], m[0]), m[4]));
    vf r = v_sel(pw, rw, v_sel(px, rx, v_sel(py, ry, rz)));
    vf s = v_mul(v_rsqrt(r), v_set1(0.5f));
    vf piv = v_mul(r, s);
    vf dx = v_mul(v_sub(m[7], m[5]), s), dy = v_mul(v_sub(m[2], m[6]), s);
    vf dz = v_mul(v_sub(m[3], m[1]), s);
    vf sxy = v_mul(v_add(m[1], m[3]), s), sxz = v_mul(v_add(m[2], m[6]), s);
    vf syz = v_mul(v_add(m[5], m[7]), s);
    vf q[4];
    q[0] = v_sel(pw, dx, v_sel(px, piv, v_sel(py, sxy, sxz)));
    q[1] = v_sel(pw, dy, v_sel(px, sxy, v_sel(py, piv, syz)));
    q[2] = v_sel(pw, dz, v_sel(px, sxz, v_sel(py, syz, piv)));
    q[3] = v_sel(pw, piv, v_sel(px, dx, v_sel(py, dy, dz)));
    vf inv = v_rsqrt(v_dot4(q, q));
    inv = v_xor(inv, v_and(q[3], v_signmask())); /* w >= 0 */
    QB_UNROLL for (int k = 0; k < 4; k++) out[k] = v_mul(q[k], inv);
}

/* q = (sin(a/2) n, cos(a/2)), n = axis / |axis|; a zero axis gives NaN (0 * inf). */
QB_INLINE void axis_angle_to_quat_body(const vf *in, vf *out)
{
    vf inv = v_rsqrt(v_fma(in[0], in[0], v_fma(in[1], in[1], v_mul(in[2], in[2]))));
    vf s, c;
    v_sincos(v_mul(in[3], v_set1(0.5f)), &s, &c);
    vf si = v_mul(s, inv);
    out[0] = v_mul(in[0], si);
    out[1] = v_mul(in[1], si);
    out[2] = v_mul(in[2], si);
    out[3] = v_fma(v_set1(0.0f), inv, c);
}

QB_INLINE void quat_normalize_body(const vf *in, vf *out)
{
    vf inv = v_rsqrt(v_dot4(in, in));
    QB_UNROLL for (int k = 0; k < 4; k++) out[k] = v_mul(in[k], inv);
}

#endif /* QBATCH_SIMD_CONVERT_H */
