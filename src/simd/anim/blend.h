/*
 * Pose blending, the maths of one lane (ozz-animation's BlendingJob with exact
 * normalisation; include/qbatch/qbatch_anim.h has the formulas). Written once against the
 * vector layer: src/simd/anim/blend.c builds the CPU kernels from it per ISA, and the OpenCL
 * animation program embeds it (kernels/blend.cl, one element a work-item). Every decision is
 * a per-lane mask, so lanes that are joints of one character and lanes that are instances of
 * a crowd run the same arithmetic.
 */
#ifndef QBATCH_SIMD_BLEND_H
#define QBATCH_SIMD_BLEND_H

#include "../vec.h"

typedef struct {
    vf r[4], t[3], s;
} qb_bxf;

/* where c: acc += w q, q the rotation negated where its dot with acc is < 0. Constants the
 * callers pass: first, acc still zero (no dot, nothing to flip: w q exactly); masked, c may
 * be false in some lanes (a crowd's per-instance weights, the rest pose's share); without it
 * c is true in every lane and the selects go. */
QB_INLINE void qb_blend_acc_rot(vf acc[4], const vf q[4], vf w, vm c, int first, int masked)
{
    /* the flip as a sign bit where the dot is < 0 (one select), then four xors */
    const vf zero = v_set1(0.0f), fs = first ? zero : v_sel(v_lt(v_dot4(acc, q), zero), v_signmask(), zero);
    QB_UNROLL for (int k = 0; k < 4; k++) {
        vf f = first ? q[k] : v_xor(q[k], fs);
        vf a = first ? v_mul(w, f) : v_fma(w, f, acc[k]);
        acc[k] = masked ? v_sel(c, a, acc[k]) : a;
    }
}

/* where c: acc += w x, for a translation or scale component */
QB_INLINE vf qb_blend_acc_lin(vf acc, vf x, vf w, vm c, int first, int masked)
{
    vf a = first ? v_mul(w, x) : v_fma(w, x, acc);
    return masked ? v_sel(c, a, acc) : a;
}

/* where c: acc += w x (its rotation flipped to acc's side), accw += w */
QB_INLINE void qb_blend_acc(qb_bxf *acc, vf *accw, const qb_bxf *x, vf w, vm c, int first, int masked)
{
    qb_blend_acc_rot(acc->r, x->r, w, c, first, masked);
    QB_UNROLL for (int k = 0; k < 3; k++) acc->t[k] = qb_blend_acc_lin(acc->t[k], x->t[k], w, c, first, masked);
    acc->s = qb_blend_acc_lin(acc->s, x->s, w, c, first, masked);
    vf aw = first ? w : v_add(*accw, w);
    *accw = masked ? v_sel(c, aw, *accw) : aw;
}

/* the rest pose with weight max(threshold - accw, 0), then the normalisation: rotation /
 * |rotation|, translation and scale / max(threshold, accw); lanes without any contributing
 * layer (any false) take the rest pose as it is. with_rest 0 (a constant) when the caller
 * knows that no lane needs the rest pose (accw >= thr and any in every lane): the same bits
 * without reading it. */
QB_INLINE qb_bxf qb_blend_finish(qb_bxf acc, vf accw, const qb_bxf *rest, vf thr, vm any, const int with_rest)
{
    vf zero = v_set1(0.0f);
    if (with_rest) {
        vf bp = v_sub(thr, accw);
        vm need = v_gt(bp, zero);
        qb_blend_acc(&acc, &accw, rest, bp, need, 0, 1);
        accw = v_sel(need, thr, accw);
    }
    /* two reciprocals and eight multiplies where eight divides would queue on the divider:
     * x (1/n) is within 1.5 ulp of x / n */
    vf one = v_set1(1.0f), rn = v_div(one, v_sqrt(v_dot4(acc.r, acc.r))), rw = v_div(one, accw);
    qb_bxf o;
    QB_UNROLL for (int k = 0; k < 4; k++) o.r[k] = v_mul(acc.r[k], rn);
    QB_UNROLL for (int k = 0; k < 3; k++) o.t[k] = v_mul(acc.t[k], rw);
    o.s = v_mul(acc.s, rw);
    if (with_rest) {
        QB_UNROLL for (int k = 0; k < 4; k++) o.r[k] = v_sel(any, o.r[k], rest->r[k]);
        QB_UNROLL for (int k = 0; k < 3; k++) o.t[k] = v_sel(any, o.t[k], rest->t[k]);
        o.s = v_sel(any, o.s, rest->s);
    }
    return o;
}

/* no lane of the block needs the rest pose: every one has a contributing layer and the
 * threshold's worth of weight */
QB_INLINE int qb_blend_rest_unneeded(vf accw, vf thr, vm any)
{
    return v_all(any) && !v_any(v_gt(v_sub(thr, accw), v_set1(0.0f)));
}

/*
 * One additive layer where c (its weight lw != 0), w = |lw| x max(joint weight, 0):
 *   t += sign(lw) w t_a;  q_a fixed to w >= 0, iq = normalise(w x, w y, w z, w (qw - 1) + 1),
 *   conjugated where lw < 0, q = iq q;  s *= (1 - w) + w s_a, or s /= it where lw < 0.
 * sgn, a constant: 0, the lanes as neg and c say; 1 (-1), every lane adds (subtracts), so
 * that the masks, and for 1 the division, go.
 */
QB_INLINE void qb_blend_add_s(qb_bxf *o, const qb_bxf *x, vf w, vm neg, vm c, const int sgn)
{
    vf sm = v_signmask(), one = v_set1(1.0f), zero = v_set1(0.0f);
    vf ws = sgn > 0 ? w : sgn < 0 ? v_xor(w, sm) : v_sel(neg, v_xor(w, sm), w);
    QB_UNROLL for (int k = 0; k < 3; k++) {
        vf t = v_fma(ws, x->t[k], o->t[k]);
        o->t[k] = sgn ? t : v_sel(c, t, o->t[k]);
    }
    vm fix = v_lt(x->r[3], zero);
    vf a[4];
    QB_UNROLL for (int k = 0; k < 4; k++) a[k] = v_sel(fix, v_xor(x->r[k], sm), x->r[k]);
    vf iq[4] = {v_mul(w, a[0]), v_mul(w, a[1]), v_mul(w, a[2]), v_fma(w, v_sub(a[3], one), one)};
    vf rn = v_div(one, v_sqrt(v_dot4(iq, iq)));
    QB_UNROLL for (int k = 0; k < 4; k++) iq[k] = v_mul(iq[k], rn);
    QB_UNROLL for (int k = 0; k < 3; k++)
        iq[k] = sgn > 0 ? iq[k] : sgn < 0 ? v_xor(iq[k], sm) : v_sel(neg, v_xor(iq[k], sm), iq[k]);
    /* Hamilton product iq q */
    const vf *p = iq, *l = o->r;
    vf m0 = v_add(v_fma(p[3], l[0], v_mul(p[0], l[3])), v_fms(p[1], l[2], v_mul(p[2], l[1])));
    vf m1 = v_add(v_fms(p[3], l[1], v_mul(p[0], l[2])), v_fma(p[1], l[3], v_mul(p[2], l[0])));
    vf m2 = v_add(v_fma(p[3], l[2], v_mul(p[0], l[1])), v_fms(p[2], l[3], v_mul(p[1], l[0])));
    vf m3 = v_sub(v_fms(p[3], l[3], v_mul(p[0], l[0])), v_fma(p[1], l[1], v_mul(p[2], l[2])));
    if (sgn) {
        o->r[0] = m0, o->r[1] = m1, o->r[2] = m2, o->r[3] = m3;
    } else {
        o->r[0] = v_sel(c, m0, o->r[0]), o->r[1] = v_sel(c, m1, o->r[1]);
        o->r[2] = v_sel(c, m2, o->r[2]), o->r[3] = v_sel(c, m3, o->r[3]);
    }
    vf sc = v_fma(w, x->s, v_sub(one, w));
    if (sgn > 0) o->s = v_mul(o->s, sc);
    else if (sgn < 0) o->s = v_div(o->s, sc);
    else o->s = v_sel(c, v_sel(neg, v_div(o->s, sc), v_mul(o->s, sc)), o->s);
}

QB_INLINE void qb_blend_add(qb_bxf *o, const qb_bxf *x, vf w, vm neg, vm c) { qb_blend_add_s(o, x, w, neg, c, 0); }

#endif /* QBATCH_SIMD_BLEND_H */
