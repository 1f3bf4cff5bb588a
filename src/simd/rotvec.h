/*
 * SIMD rotation vectors: the conjugate, the logarithm and exponential maps between unit
 * quaternions and rotation vectors (axis times angle), and the Lie-group interpolation built
 * from them (docs/maths.md, items 9 and 12).
 *
 * The maths only, written against the vector layer (src/simd/vec.h): src/simd/rotvec.c builds
 * the CPU kernels from it once per ISA, and the OpenCL program embeds the same text.
 */
#ifndef QBATCH_SIMD_ROTVEC_H
#define QBATCH_SIMD_ROTVEC_H

#include "vec.h"
#include "trig.h"
#include "quat_mul.h"

QB_INLINE vf v_abs(vf a) { return v_xor(a, v_and(a, v_signmask())); }

/*
 * atan2(y, x) for y, x >= 0 as m pi/4 + c, m in {0, 1, 2} and |c| <= pi/8, so that callers
 * add offsets in whole eighths of a turn exactly (pi/4 in two parts, QB_PI_4_HI/LO):
 * r = min/max of the two; past tan(pi/8), atan r = pi/4 + atan((r - 1)/(r + 1)) (Cody &
 * Waite, "Software Manual for the Elementary Functions", 1980, ch. 11); past the diagonal,
 * atan2(y, x) = pi/2 - atan2(x, y). *e gets atan(r')/r' - 1 = z Q(z) for the caller that
 * divides by the argument (the rotation vector's scale near zero).
 */
QB_INLINE void v_atan2_pos(vf y, vf x, vf *m, vf *c, vf *e)
{
    vf one = v_set1(1.0f), zero = v_set1(0.0f);
    vm swap = v_gt(y, x);
    vf num = v_min(x, y), den = v_max(x, y);
    vm red = v_gt(num, v_mul(den, v_set1(QB_TAN_PI_8)));
    vf nn = v_sel(red, v_sub(num, den), num);
    vf dd = v_sel(red, v_add(num, den), den);
    vf r = v_div(nn, v_sel(v_eq(dd, zero), one, dd)); /* atan2(0, 0) = 0 */
    vf z = v_mul(r, r);
    vf q = v_mul(z, v_atan_tail_r(z));
    vf a = v_fma(r, q, r);
    vf m1 = v_sel(red, one, zero);
    *m = v_sel(swap, v_sub(v_set1(2.0f), m1), m1);
    *c = v_sel(swap, v_xor(a, v_signmask()), a);
    *e = q;
}

/* The full-range atan2(y, x) in (-pi, pi], in the same parts (m in [-4, 4]). */
QB_INLINE void v_atan2_parts(vf y, vf x, vf *m, vf *c)
{
    vf ay = v_abs(y), ax = v_abs(x), e;
    v_atan2_pos(ay, ax, m, c, &e);
    vm neg = v_lt(x, v_set1(0.0f)); /* pi - atan2(|y|, |x|) */
    *m = v_sel(neg, v_sub(v_set1(4.0f), *m), *m);
    *c = v_sel(neg, v_xor(*c, v_signmask()), *c);
    vf sy = v_and(y, v_signmask());
    *m = v_xor(*m, sy), *c = v_xor(*c, sy);
}

/* m pi/4 + c, with the small part added first */
QB_INLINE vf v_eighths(vf m, vf c)
{
    return v_fma(m, v_set1(QB_PI_4_HI), v_fma(m, v_set1(QB_PI_4_LO), c));
}

QB_INLINE void quat_conjugate_body(const vf *in, vf *out)
{
    QB_UNROLL for (int k = 0; k < 3; k++) out[k] = v_xor(in[k], v_signmask());
    out[3] = in[3];
}

/*
 * log: q = +-(sin(a/2) u, cos(a/2)) -> a u with a in [0, pi]. With s = |v| and w >= 0 (the
 * sign of q flipped where w < 0), a = 2 atan2(s, w) and the vector is v (a / s). Where
 * s <= tan(pi/8) w the scale is 2 (atan(r)/r) / w with r = s/w, which stays exact at s = 0;
 * elsewhere s >= sin(pi/8) |q| and a / s is well conditioned. Any non-zero length of q is
 * accepted: the angle comes from the ratio s/w.
 */
QB_INLINE void quat_log_body(const vf *in, vf *out)
{
    /* the flip where w < 0, not where its sign bit is set: w = -0 keeps (x, y, z) as scipy does */
    vf sg = v_sel(v_lt(in[3], v_set1(0.0f)), v_signmask(), v_set1(0.0f));
    vf w = v_abs(in[3]);
    vf s = v_sqrt(v_fma(in[0], in[0], v_fma(in[1], in[1], v_mul(in[2], in[2]))));
    vf m, c, e;
    v_atan2_pos(s, w, &m, &c, &e);
    vf two = v_set1(2.0f);
    vf small = v_div(v_fma(e, two, two), w);                /* 2 atan(r)/r / w */
    vf big = v_div(v_mul(v_eighths(m, c), two), s);         /* 2 atan2(s, w) / s */
    vf f = v_sel(v_eq(m, v_set1(0.0f)), small, big);
    f = v_xor(f, sg);
    QB_UNROLL for (int k = 0; k < 3; k++) out[k] = v_mul(in[k], f);
}

/*
 * exp: r = a u -> (sin(a/2) u, cos(a/2)), a = |r|. The vector part is r (sin(h) / (2h)),
 * h = a/2: from the sin(x)/x polynomial while h <= pi/4 (exact at r = 0), from the reduced
 * sine beyond.
 */
QB_INLINE void quat_exp_body(const vf *in, vf *out)
{
    vf a = v_sqrt(v_fma(in[0], in[0], v_fma(in[1], in[1], v_mul(in[2], in[2]))));
    vf h = v_mul(a, v_set1(0.5f));
    vf s, c;
    v_sincos(h, &s, &c);
    vf near = v_mul(v_sinc_r(v_mul(h, h)), v_set1(0.5f));
    vm inner = v_lt(h, v_set1(QB_PI_4_HI));
    vf f = v_sel(inner, near, v_div(s, v_sel(inner, v_set1(1.0f), a)));
    QB_UNROLL for (int k = 0; k < 3; k++) out[k] = v_mul(in[k], f);
    out[3] = c;
}

/*
 * Interpolation in the Lie group: q(t) = exp(t log(q1 q0^-1)) q0 (docs/maths.md), with the
 * sign of d = q1 q0^-1 chosen so that w >= 0, so the arc is the shorter one (log picks the
 * angle in [0, pi]); t outside [0, 1] extrapolates along it. The same curve as slerp.
 */
QB_INLINE void quat_interp_lie_body(const vf *in, vf *out)
{
    vf c0[4], d[4], r[4], e[4];
    quat_conjugate_body(in, c0);
    quat_mul_ab(in + 4, c0, d);
    quat_log_body(d, r);
    QB_UNROLL for (int k = 0; k < 3; k++) r[k] = v_mul(r[k], in[8]);
    quat_exp_body(r, e);
    quat_mul_ab(e, in, out);
}

#endif /* QBATCH_SIMD_ROTVEC_H */
