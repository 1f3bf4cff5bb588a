/*
 * SIMD slerp, HIGH and FAST, SoA and AoS. Written once against vec.h; compiled per ISA.
 *
 * HIGH works from the midpoint frame: with q1 flipped to dot(q0, q1) >= 0, a = q0 + q1 and
 * b = q1 - q0 are orthogonal, |a| = 2 cos A, |b| = 2 sin A, A = theta / 2 <= pi/4, and
 *     slerp(q0, q1, t) = cos(phi) a/|a| + sin(phi) b/|b|,   phi = (t - 1/2) theta = u A,
 * u = 2t - 1, computed as r = cos(phi) a + sin(phi) |a|/|b| b and renormalised (only the ratio
 * of the coefficients matters). Only well-conditioned pieces are used (docs/accuracy.md has
 * the error budget):
 *   - A = atan(x): x = |b|/|a| while A <= pi/8; beyond, A = pi/4 + atan(x) with
 *     x = tan(A - pi/4) = -cos(theta) / (1 + sin(theta)) from the dot product alone (an
 *     accurate one, v_dot4_accurate), which avoids the cancellation of |b| - |a|.
 *   - phi is reduced by k pi/2 before it is rounded, with the rounding error of u = 2t - 1
 *     and of w pi/4 carried separately (FMA error-free products), so |phi| up to 3 pi/4
 *     (t in [-1, 2]) costs no accuracy.
 *   - sin(phi) |a|/|b| is written sinc(phi) u atan(x)/x near theta = 0, so identical and
 *     opposite pairs need no special case.
 * That path serves extrapolation (t outside [0, 1]). For t in [0, 1] HIGH takes FAST's
 * polynomial from the accurate dot, renormalised, with exact keyframes (slerp_interior_*,
 * below): as accurate there at about FAST's cost. Lane by lane, so an element's result
 * depends on that element alone. HIGH comes in three phases (angle, trigonometry,
 * combination) that the SoA driver pipelines (src/simd/map.h); slerp_high_body composes them
 * for the other drivers.
 * FAST is Eberly's polynomial from the midpoint with refitted coefficients (src/poly.h):
 * multiplies and adds, one square root and one division; two phases likewise.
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

/*
 * HIGH, phase one a: from q0 and q1 the half angle's state S: x (tan A, or tan(A - pi/4)
 * beyond pi/8), its square, that branch (1 or 0), |a|/|b| and the hemisphere's sign. With
 * phase one b the result is the coefficients (c[0], c[1]) of a = q0 + q1' and b = q1' - q0
 * (q1' = q1 with the sign c[2]) in the unnormalised
 *     r = cos(phi) a + (sin(phi) |a| / |b|) b,   |r| = |a|,
 * which phase two renormalises: neither 1/|a| nor 1/|b| is ever formed.
 */
QB_INLINE void slerp_high_angle(const vf *in, vf *S)
{
    const vf *q0 = in, *q1 = in + 4;
    vf one = v_set1(1.0f), zero = v_set1(0.0f);
    /* the dot to within half an ulp: its rounding would be tripled by t = 2 where the angle
     * comes from it (below); it also picks the hemisphere */
    vf d = v_dot4_accurate(q0, q1);
    vf sg = v_and(d, v_signmask());
    d = v_xor(d, sg);
    vf b[4];
    QB_UNROLL for (int k = 0; k < 4; k++) b[k] = v_sub(v_xor(q1[k], sg), q0[k]);
    /* |b|^2 from b itself (exact differences where the angle is small); |a|^2 = 2 + 2d, which
     * carries no cancellation. The floor keeps 0 * inf out where b = 0. */
    vf bb = v_max(v_dot4(b, b), v_set1(1e-30f));
    vf aa = v_fma(d, v_set1(2.0f), v_set1(2.0f));
    vf ab = v_sqrt(v_mul(aa, bb)); /* |a||b| = 2 sin(theta) */

    /* A = theta / 2 = c pi/4 + atan(x), c in {0, 1}:
     *   A <= pi/8:  x = tan A = |a||b| / |a|^2
     *   A >  pi/8:  x = tan(A - pi/4) = -cos(theta) / (1 + sin(theta)), from the dot alone,
     *               which avoids the cancellation of |b| - |a| (sin(theta) from |a||b| instead
     *               doubles x's error there). Correctly rounded sqrt and divide. */
    vm big = v_gt(bb, v_mul(v_set1(QB_TAN_PI_8 * QB_TAN_PI_8), aa));
    vf st = v_sqrt(v_fnma(d, d, one));
    vf x = v_div(v_sel(big, v_xor(d, v_signmask()), ab), v_sel(big, v_add(one, st), aa));
    /* squares are floored at 1e-16 (invisible next to 1 in float) so that the polynomials'
     * z^2 never goes subnormal (a subnormal operand takes a microcode assist, ~100 cycles a
     * lane, on identical pairs) */
    S[0] = x;
    S[1] = v_max(v_mul(x, x), v_set1(1e-16f));
    S[2] = v_sel(big, one, zero);
    S[3] = v_div(aa, ab); /* |a|/|b|, for the coefficient of b away from b = 0 */
    S[4] = sg;
}

/* HIGH, phase one b: from the angle's state S and t, the coefficients c (see above) */
QB_INLINE void slerp_high_trig(const vf *in, const vf *S, vf *c)
{
    vf t = in[8], one = v_set1(1.0f), zero = v_set1(0.0f);
    vf x = S[0], z = S[1];
    vm big = v_gt(S[2], zero);

    /* u = 2t - 1 and its rounding error (exact sums: u + 1 is exact where u is not) */
    vf u = v_fms(v_set1(2.0f), t, one);
    vf eu = v_sel(v_lt(t, v_set1(0.25f)), v_fms(v_set1(2.0f), t, v_add(u, one)), zero);

    /* The quadrant k of phi = u A needs A only roughly: atan x ~ x (1 - x^2/3) is within
     * 0.003 of it, so psi may exceed pi/4 by 0.01 where the polynomials still hold; this
     * keeps k off the critical path of the atan polynomial. */
    vf A1 = v_add(v_sel(big, v_set1(QB_PI_4_HI), zero), v_mul(x, v_fnma(z, v_set1(1.0f / 3.0f), one)));
    vf k = v_round(v_mul(v_mul(u, A1), v_set1(QB_2_PI)));
    vf w = v_sub(v_sel(big, u, zero), v_add(k, k)); /* exact */
    vf wp = v_mul(w, v_set1(QB_PI_4_HI));
    vf lo = v_fma(eu, A1, v_fma(w, v_set1(QB_PI_4_LO), v_fms(w, v_set1(QB_PI_4_HI), wp)));

    /* psi = phi - k pi/2 = w pi/4 + u atan(x) + (eu A), with atan(x) = x + x z Q(z) kept as
     * that unevaluated sum: u x goes into one FMA with w pi/4, so only the small x z Q term
     * and the final sum are rounded (rounding atan(x) first would cost 3 ulp of it at t = 2) */
    vf q = v_atan_tail_r(z);
    vf g = v_mul(v_mul(x, z), q);  /* atan(x) - x */
    vf pa = v_fma(z, q, one);      /* atan(x) / x */
    vf psi = v_add(v_fma(u, g, v_fma(u, x, wp)), lo);

    vf z2 = v_max(v_mul(psi, psi), v_set1(1e-16f));
    vf sinc = v_sinc_r(z2);
    vf sp = v_mul(psi, sinc), cp = v_cos_r(z2);
    v_quadrant(k, &cp, &sp);

    /* coefficient of b: sin(phi) |a|/|b| = sin(phi) |a|^2 / (|a||b|), or, where b may vanish
     * (A <= pi/8 and k = 0), in sinc form: sin(phi) / tan(A) = sinc(phi) u atan(x)/x */
    vm near = v_mand(v_eq(k, zero), v_mnot(big));
    c[0] = cp;
    c[1] = v_sel(near, v_mul(sinc, v_mul(u, pa)), v_mul(sp, S[3]));
    c[2] = S[4];
}

/* HIGH, phase two: r = c0 a + c1 b, renormalised (the radial part of every rounding error
 * above goes away); t = 0 and t = 1 return the keyframes themselves, q0 and q1'. */
QB_INLINE void slerp_high_apply(const vf *in, const vf *c, vf *out)
{
    const vf *q0 = in;
    vf p[4], r[4], t = in[8];
    QB_UNROLL for (int j = 0; j < 4; j++) {
        p[j] = v_xor(in[4 + j], c[2]);
        r[j] = v_fma(c[0], v_add(q0[j], p[j]), v_mul(c[1], v_sub(p[j], q0[j])));
    }
    vf rn = v_div(v_set1(1.0f), v_sqrt(v_dot4(r, r))); /* sqrt and divide run beside the FMAs */
    vm t0 = v_eq(t, v_set1(0.0f)), t1 = v_eq(t, v_set1(1.0f));
    QB_UNROLL for (int j = 0; j < 4; j++) out[j] = v_sel(t0, q0[j], v_sel(t1, p[j], v_mul(r[j], rn)));
}


/* f(s, x) / s = sin(s A) / (s sin A) from x - 1 = cos A - 1: the refitted nested series of
 * src/poly.h (the factor s is folded into the caller's scale) */
QB_INLINE vf eberly_over_s(vf s, vf xm1)
{
    vf s2 = v_mul(s, s), one = v_set1(1.0f);
    vf acc = v_fma(v_fms(v_set1(QB_EB_U4), s2, v_set1(QB_EB_V4)), xm1, one);
    acc = v_fma(v_mul(v_fms(v_set1(QB_EB_U3), s2, v_set1(QB_EB_V3)), xm1), acc, one);
    acc = v_fma(v_mul(v_fms(v_set1(QB_EB_U2), s2, v_set1(QB_EB_V2)), xm1), acc, one);
    return v_fma(v_mul(v_fms(v_set1(QB_EB_U1), s2, v_set1(QB_EB_V1)), xm1), acc, one);
}

/*
 * slerp = (f(2 - 2t, cos A) q0 + f(2t, cos A) q1') / (2 cos A), with cos A = sqrt((1 + d) / 2)
 * from the dot alone (|q0 + q1'|^2 = 2 + 2d for unit inputs; their rounding-level departures
 * from unit length move the result by as much, far inside FAST's 1e-6). A correctly rounded
 * sqrt and divide cost less than the 1/sqrt estimate with its Newton step: on AVX-512 they run
 * beside the FMA pipes, which bound this kernel. The sign that takes q1 to q1' goes on its
 * coefficient, and s / (2 cos A) is shared: (2 - 2t) r = 2r - 2t r.
 */
QB_INLINE void slerp_fast_coef(const vf *in, vf *c)
{
    const vf *q0 = in, *q1 = in + 4;
    vf d = v_dot4(q0, q1);
    vf sg = v_and(d, v_signmask());
    d = v_xor(d, sg);
    vf x = v_sqrt(v_fma(d, v_set1(0.5f), v_set1(0.5f)));
    vf r = v_div(v_set1(1.0f), x);                 /* 2 / |q0 + q1'| */
    vf xm1 = v_sub(x, v_set1(1.0f));
    vf s1 = v_add(in[8], in[8]), s0 = v_sub(v_set1(2.0f), s1);
    vf r1 = v_mul(in[8], r), r0 = v_sub(r, r1);    /* s1 / (2 cos A), s0 / (2 cos A) */
    c[0] = v_mul(eberly_over_s(s0, xm1), r0);
    c[1] = v_xor(v_mul(eberly_over_s(s1, xm1), r1), sg);
}
QB_INLINE void slerp_fast_apply(const vf *in, const vf *c, vf *out)
{
    QB_UNROLL for (int j = 0; j < 4; j++) out[j] = v_fma(c[0], in[j], v_mul(c[1], in[4 + j]));
}
QB_INLINE void slerp_fast_body(const vf *in, vf *out)
{
    vf c[2];
    slerp_fast_coef(in, c);
    slerp_fast_apply(in, c, out);
}

/*
 * HIGH for t in [0, 1], the interpolation nearly every caller asks for: FAST's coefficients
 * (below) from the accurate dot, r = c0 q0 + c1 q1' renormalised, the keyframes exact at t = 0
 * and 1. That stays inside HIGH's bound on every input class (docs/accuracy.md) at about
 * FAST's cost; only extrapolation (t outside [0, 1]) needs the path above, whose angle is
 * accurate for |phi| up to 3 pi/4.
 */
QB_INLINE vm slerp_interior(vf t)
{
    return v_mand(v_mnot(v_lt(t, v_set1(0.0f))), v_mnot(v_gt(t, v_set1(1.0f))));
}
/* t in [-1, 2]: the interior form's weights reach t outside [0, 1] (slerp_beyond_coef) */
QB_INLINE vm slerp_within(vf t)
{
    return v_mand(v_mnot(v_lt(t, v_set1(-1.0f))), v_mnot(v_gt(t, v_set1(2.0f))));
}

/* the interior weights at u in [0, 1], unsigned and renormalised (w0 of q0, w1 of q1'), and
 * the absolute dot d and the sign sg that takes q1 to q1' */
QB_INLINE void slerp_mid_weights(const vf *in, vf u, vf *w0, vf *w1, vf *dd, vf *sgn)
{
    const vf *q0 = in, *q1 = in + 4;
    vf one = v_set1(1.0f);
    vf d = v_dot4(q0, q1);
    vf sg = v_and(d, v_signmask());
    d = v_xor(d, sg);
    /* cos A = h / sqrt(h) and 1 / cos A = 1 / sqrt(h), h = (1 + d) / 2, from one refined
     * reciprocal square root (no divide, no square root instruction) */
    vf h = v_fma(d, v_set1(0.5f), v_set1(0.5f));
    vf x = v_sqrt(h), y = v_div(one, x);
    vf xm1 = v_sub(x, one);
    vf s1 = v_add(u, u), s0 = v_sub(v_set1(2.0f), s1);
    vf r1 = v_mul(u, y), r0 = v_sub(y, r1); /* s1 / (2 cos A), s0 / (2 cos A) */
    vf a0 = v_mul(eberly_over_s(s0, xm1), r0), a1 = v_mul(eberly_over_s(s1, xm1), r1);
    /* |a0 q0 + a1 q1'|^2 = a0^2 + a1^2 + 2 a0 a1 d = 1 + e for unit inputs, e a few ulp:
     * both scaled by 1 / sqrt(1 + e) ~ (3 - (1 + e)) / 2 */
    vf n2 = v_fma(a0, a0, v_fma(a1, a1, v_mul(v_add(a0, a0), v_mul(a1, d))));
    vf rn = v_fnma(v_set1(0.5f), n2, v_set1(1.5f));
    /* the keyframes themselves at u = 0 and 1: weights (1, 0) and (0, 1) exactly */
    *w0 = v_sel(v_eq(u, v_set1(0.0f)), one, v_mul(a0, rn));
    *w1 = v_sel(v_eq(u, one), one, v_mul(a1, rn));
    *dd = d, *sgn = sg;
}
QB_INLINE void slerp_interior_coef(const vf *in, vf *c)
{
    vf d, sg;
    slerp_mid_weights(in, in[8], &c[0], &c[1], &d, &sg);
    c[1] = v_xor(c[1], sg);
}
/*
 * t in (1, 2] and [-1, 0) from the interior weights at u = t - 1 or -t (both exact): with
 * w0 = sin((1 - u) theta) / sin theta, w1 = sin(u theta) / sin theta and d = cos theta,
 * sin((1 + u) theta) / sin theta = w0 + 2 d w1 (angle addition), so t > 1 takes
 * (-w1, w0 + 2 d w1) and t < 0 (w0 + 2 d w1, -w1): no cancellation (w0, w1, d >= 0), and for
 * unit inputs the result's length is the interior one's.
 */
QB_INLINE void slerp_beyond_coef(const vf *in, vf *c)
{
    vf t = in[8], one = v_set1(1.0f), w0, w1, d, sg;
    vm hi = v_gt(t, one);
    slerp_mid_weights(in, v_sel(hi, v_sub(t, one), v_xor(t, v_signmask())), &w0, &w1, &d, &sg);
    vf big = v_fma(v_add(d, d), w1, w0), neg = v_xor(w1, v_signmask());
    c[0] = v_sel(hi, neg, big);
    c[1] = v_xor(v_sel(hi, big, neg), sg);
}

QB_INLINE void slerp_interior_apply(const vf *in, const vf *c, vf *out)
{
    QB_UNROLL for (int j = 0; j < 4; j++) out[j] = v_fma(c[0], in[j], v_mul(c[1], in[4 + j]));
}

/* the beyond form's result renormalised once more: the inputs' own departures from unit
 * length grow with the weights past the keys; 1 / sqrt(n) ~ (3 - n) / 2 for n = 1 + a few ulp */
QB_INLINE vf slerp_beyond_rn(const vf *h) { return v_fnma(v_set1(0.5f), v_dot4(h, h), v_set1(1.5f)); }

/* t in [-1, 2] lane by lane: the interior coefficients, or the beyond ones with c[2] != 0
 * asking apply for the renormalisation; a vector takes only the forms its lanes need */
QB_INLINE void slerp_within_coef(const vf *in, vf *c)
{
    vm mid = slerp_interior(in[8]);
    if (v_all(mid)) {
        slerp_interior_coef(in, c);
        c[2] = v_set1(0.0f);
        return;
    }
    slerp_beyond_coef(in, c);
    if (v_any(mid)) {
        vf ci[2];
        slerp_interior_coef(in, ci);
        c[0] = v_sel(mid, ci[0], c[0]), c[1] = v_sel(mid, ci[1], c[1]);
    }
    c[2] = v_sel(mid, v_set1(0.0f), v_set1(1.0f));
}
QB_INLINE void slerp_within_apply(const vf *in, const vf *c, vf *out)
{
    slerp_interior_apply(in, c, out);
    vm beyond = v_gt(c[2], v_set1(0.0f));
    if (v_any(beyond)) {
        vf rn = v_sel(beyond, slerp_beyond_rn(out), v_set1(1.0f));
        QB_UNROLL for (int j = 0; j < 4; j++) out[j] = v_mul(out[j], rn);
    }
}

/*
 * HIGH's three phases, with the state S and coefficients c of the extrapolating path above
 * (5 and 3 vectors). Lane by lane, t in [0, 1] takes the interior form, t in [-1, 2] beyond it
 * the interior weights carried past the keys (both computed whole in phase three), and
 * any other t the extrapolating path, so an element's result depends on that element alone; a
 * vector takes only the forms its lanes need.
 */
QB_INLINE void slerp_high_p1(const vf *in, vf *S)
{
    if (!v_all(slerp_within(in[8]))) slerp_high_angle(in, S);
    else QB_UNROLL for (int k = 0; k < 5; k++) S[k] = v_set1(0.0f); /* unused: defined for the copies */
}
QB_INLINE void slerp_high_p2(const vf *in, const vf *S, vf *c)
{
    if (!v_all(slerp_within(in[8]))) slerp_high_trig(in, S, c);
    else QB_UNROLL for (int k = 0; k < 3; k++) c[k] = v_set1(0.0f);
}
QB_INLINE void slerp_high_p3(const vf *in, const vf *c, vf *out)
{
    vf ci[2], h[4];
    vm mid = slerp_interior(in[8]), wide = slerp_within(in[8]);
    if (!v_any(wide)) { /* extrapolation alone (every t outside [-1, 2]) */
        slerp_high_apply(in, c, out);
        return;
    }
    if (v_any(mid)) {
        slerp_interior_coef(in, ci);
        slerp_interior_apply(in, ci, out);
    } else QB_UNROLL for (int j = 0; j < 4; j++) out[j] = v_set1(0.0f); /* every lane replaced below */
    if (!v_all(mid) && v_any(v_mand(wide, v_mnot(mid)))) {
        slerp_beyond_coef(in, ci);
        slerp_interior_apply(in, ci, h);
        vf rn = slerp_beyond_rn(h);
        QB_UNROLL for (int j = 0; j < 4; j++) h[j] = v_mul(h[j], rn);
        QB_UNROLL for (int j = 0; j < 4; j++) out[j] = v_sel(mid, out[j], h[j]);
    }
    if (!v_all(wide)) {
        slerp_high_apply(in, c, h);
        QB_UNROLL for (int j = 0; j < 4; j++) out[j] = v_sel(wide, out[j], h[j]);
    }
}
QB_INLINE void slerp_high_body(const vf *in, vf *out)
{
    vf S[5], c[3];
    slerp_high_p1(in, S);
    slerp_high_p2(in, S, c);
    slerp_high_p3(in, c, out);
}

#endif /* QBATCH_SIMD_SLERP_H */
