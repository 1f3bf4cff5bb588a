/*
 * SIMD slerp, HIGH and FAST, SoA and AoS. Written once against vec.h; compiled per ISA.
 *
 * HIGH works from the midpoint frame: with q1 flipped to dot(q0, q1) >= 0, a = q0 + q1 and
 * b = q1 - q0 are orthogonal, |a| = 2 cos A, |b| = 2 sin A, A = theta / 2 <= pi/4, and
 *     slerp(q0, q1, t) = cos(phi) a/|a| + sin(phi) b/|b|,   phi = (t - 1/2) theta = u A,
 * u = 2t - 1. Only well-conditioned pieces are used (docs/accuracy.md has the error budget):
 *   - A = atan(x): x = |b|/|a| while A <= pi/8; beyond, A = pi/4 + atan(x) with
 *     x = tan(A - pi/4) = -cos(theta) / (1 + sin(theta)) from the dot product alone (an
 *     accurate one, v_dot4_accurate), which avoids the cancellation of |b| - |a|.
 *   - phi is reduced by k pi/2 before it is rounded, with the rounding error of u = 2t - 1
 *     and of w pi/4 carried separately (FMA error-free products), so |phi| up to 3 pi/4
 *     (t in [-1, 2]) costs no accuracy.
 *   - sin(phi)/|b| is written sinc(phi) u atan(x)/x / |a| near theta = 0, so identical and
 *     opposite pairs need no special case.
 * FAST is Eberly's polynomial from the midpoint (src/poly.h): multiplies and adds only.
 */
/*
 * The maths only, written against the vector layer (src/simd/vec.h): src/simd/slerp.c builds
 * the CPU kernels from it once per ISA, and the OpenCL program embeds the same text
 * (src/opencl/embed_kernels.py, with kernels/common.cl as its vector layer).
 */
#ifndef QBATCH_SIMD_SLERP_H
#define QBATCH_SIMD_SLERP_H

#include "vec.h"
#include "trig.h"

/* Flips q1 onto q0's hemisphere: returns |dot| and writes sign(dot) q1 to p. */
QB_INLINE vf hemisphere(const vf *q0, const vf *q1, vf *p)
{
    vf d = v_dot4(q0, q1);
    vf sg = v_and(d, v_signmask());
    QB_UNROLL for (int k = 0; k < 4; k++) p[k] = v_xor(q1[k], sg);
    return v_xor(d, sg);
}

QB_INLINE void slerp_high_body(const vf *in, vf *out)
{
    const vf *q0 = in;
    vf p[4], a[4], b[4];
    vf d = hemisphere(q0, in + 4, p);
    vf t = in[8];
    QB_UNROLL for (int k = 0; k < 4; k++) {
        a[k] = v_add(q0[k], p[k]);
        b[k] = v_sub(p[k], q0[k]);
    }
    vf one = v_set1(1.0f), zero = v_set1(0.0f);
    vf aa = v_dot4(a, a);
    /* floor: |b| = 0 must not give 0 * inf; below it only the sinc path uses |b| */
    vf bb = v_max(v_dot4(b, b), v_set1(1e-30f));
    vf ab = v_mul(aa, bb);
    vf ra = v_rsqrt(aa), rab = v_rsqrt(ab); /* 1/|a| (|a| >= sqrt 2) and 1/(|a||b|) */

    /* A = c pi/4 + atan(x), c in {0, 1}:
     *   A <= pi/8:  x = tan A = |b|/|a| = bb / (|a||b|)
     *   A >  pi/8:  x = tan(A - pi/4) = -cos(theta) / (1 + sin(theta)), from the dot alone:
     *               cos(theta) = d, sin(theta) = sqrt(1 - d^2) (d <= cos(pi/4) here), and
     *               the quotient refined by its FMA residual. Taking sin(theta) from |a||b|
     *               instead doubles x's error, which t = -1 or 2 triples in phi. */
    vm big = v_gt(bb, v_mul(v_set1(QB_TAN_PI_8 * QB_TAN_PI_8), aa));
    /* here the dot's own rounding (a few 1e-8 from the float products and sums) would be
     * tripled by t = 2: recompute it to within half an ulp */
    vf da = v_dot4_accurate(q0, p);
    d = v_xor(da, v_and(da, v_signmask()));
    vf m = v_fnma(d, d, one);
    vf den = v_add(one, v_mul(m, v_rsqrt(m)));
    vf y = v_rcp(den), nd = v_xor(d, v_signmask());
    vf xb = v_mul(nd, y);
    xb = v_fma(v_fnma(den, xb, nd), y, xb);
    vf x = v_sel(big, xb, v_mul(bb, rab));
    vf c = v_sel(big, one, zero);
    /* squares are floored at 1e-16 (invisible next to 1 in float) so that the polynomials'
     * z^2 never goes subnormal: microcode assists, ~100 cycles a lane, made identical pairs
     * 4x slower than random ones */
    vf z = v_max(v_mul(x, x), v_set1(1e-16f));

    /* u = 2t - 1 and its rounding error (exact sums: u + 1 is exact where u is not) */
    vf u = v_fms(v_set1(2.0f), t, one);
    vf eu = v_sel(v_lt(t, v_set1(0.25f)), v_fms(v_set1(2.0f), t, v_add(u, one)), zero);

    /* The quadrant k of phi = u A needs A only roughly: atan x ~ x (1 - x^2/3) is within
     * 0.003 of it, so psi may exceed pi/4 by 0.01 where the polynomials still hold; this
     * keeps k off the critical path of the atan polynomial. */
    vf A1 = v_fma(c, v_set1(QB_PI_4_HI), v_mul(x, v_fnma(z, v_set1(1.0f / 3.0f), one)));
    vf k = v_round(v_mul(v_mul(u, A1), v_set1(QB_2_PI)));
    vf w = v_fms(c, u, v_add(k, k));                /* exact */
    vf wp = v_mul(w, v_set1(QB_PI_4_HI));
    vf lo = v_fma(eu, A1, v_fma(w, v_set1(QB_PI_4_LO), v_fms(w, v_set1(QB_PI_4_HI), wp)));

    /* psi = phi - k pi/2 = w pi/4 + u atan(x) + (eu A), with atan(x) = x + x z Q(z) kept as
     * that unevaluated sum: u x goes into one FMA with w pi/4, so only the small x z Q term
     * and the final sum are rounded (rounding atan(x) first would cost 3 ulp of it at t = 2) */
    vf g = v_mul(v_mul(x, z), v_atan_tail_r(z)); /* atan(x) - x */
    vf pa = v_fma(z, v_atan_tail_r(z), one);      /* atan(x) / x */
    vf psi = v_add(v_fma(u, g, v_fma(u, x, wp)), lo);

    vf z2 = v_max(v_mul(psi, psi), v_set1(1e-16f));
    vf sinc = v_sinc_r(z2);
    vf sp = v_mul(psi, sinc), cp = v_cos_r(z2);
    v_quadrant(k, &cp, &sp);

    /* coefficient of b: sin(phi)/|b|, in sinc form where b may vanish:
     * sin(phi)/|b| = sinc(phi) u atan(x)/x / |a| for A <= pi/8, k = 0 */
    vm near = v_mand(v_eq(k, zero), v_mnot(big));
    vf rb = v_mul(v_mul(aa, ra), rab); /* 1/|b| = |a| / (|a||b|) */
    vf cb = v_sel(near, v_mul(v_mul(sinc, v_mul(u, pa)), ra), v_mul(sp, rb));
    vf ca = v_mul(cp, ra), r[4];
    QB_UNROLL for (int j = 0; j < 4; j++) r[j] = v_fma(ca, a[j], v_mul(cb, b[j]));
    /* renormalised: the radial part of the rounding errors above goes away (the norm error
     * drops from ~2.9e-7 to ~1.3e-7, the component error by ~10 %) */
    vf rn = v_rsqrt(v_dot4(r, r));
    /* t = 0 and t = 1 are the keyframes themselves: exactly q0 and q1' (on q0's side) */
    vm t0 = v_eq(t, zero), t1 = v_eq(t, one);
    QB_UNROLL for (int j = 0; j < 4; j++) out[j] = v_sel(t0, q0[j], v_sel(t1, p[j], v_mul(r[j], rn)));
}

/* f(s, x) = sin(s A) / sin A from x - 1 = cos A - 1, Eberly's nested series (src/poly.h). */
QB_INLINE vf eberly(vf s, vf xm1)
{
    vf s2 = v_mul(s, s), one = v_set1(1.0f);
    vf acc = v_fma(v_fms(v_set1(QB_EB_U5), s2, v_set1(QB_EB_V5)), xm1, one);
    acc = v_fma(v_mul(v_fms(v_set1(QB_EB_U4), s2, v_set1(QB_EB_V4)), xm1), acc, one);
    acc = v_fma(v_mul(v_fms(v_set1(QB_EB_U3), s2, v_set1(QB_EB_V3)), xm1), acc, one);
    acc = v_fma(v_mul(v_fms(v_set1(QB_EB_U2), s2, v_set1(QB_EB_V2)), xm1), acc, one);
    acc = v_fma(v_mul(v_fms(v_set1(QB_EB_U1), s2, v_set1(QB_EB_V1)), xm1), acc, one);
    return v_mul(s, acc);
}

/* slerp = (f(2 - 2t, cos A) q0 + f(2t, cos A) q1) / |q0 + q1| */
QB_INLINE void slerp_fast_body(const vf *in, vf *out)
{
    const vf *q0 = in;
    vf p[4], a[4];
    hemisphere(q0, in + 4, p);
    QB_UNROLL for (int k = 0; k < 4; k++) a[k] = v_add(q0[k], p[k]);
    vf aa = v_dot4(a, a);
    vf ra = v_rsqrt(aa);
    vf xm1 = v_fms(v_mul(aa, ra), v_set1(0.5f), v_set1(1.0f));
    vf s1 = v_add(in[8], in[8]);
    vf c0 = v_mul(eberly(v_sub(v_set1(2.0f), s1), xm1), ra);
    vf c1 = v_mul(eberly(s1, xm1), ra);
    QB_UNROLL for (int j = 0; j < 4; j++) out[j] = v_fma(c0, q0[j], v_mul(c1, p[j]));
}

#endif /* QBATCH_SIMD_SLERP_H */
