/*
 * Clip sampling, the per-lane maths, written once against the vector layer: src/simd/anim/sample.c
 * builds the CPU kernels from it per ISA (lanes are tracks, times or instances), and the
 * OpenCL animation program embeds it (kernels/sample.cl, one lane a work-item). The key search
 * and the record loads are each backend's own; what is computed from the keys is here.
 */
#ifndef QBATCH_SIMD_SAMPLE_H
#define QBATCH_SIMD_SAMPLE_H

#include "../quat_mul.h"
#include "../trig.h"
#include "../vec.h"

QB_INLINE vm v_le_(vf a, vf b) { return v_mor(v_lt(a, b), v_eq(a, b)); }

/* The time a lane samples at, as qb_anim_wrap_time (src/anim_jobs.h) computes it, the same
 * operations each rounded once: loop: u = t - D floor(t / D), u == D taken as 0; then clamped
 * to the track's first and last key times. */
QB_INLINE vf sample_wrap(vf t, vf lo, vf hi, int loop, float duration)
{
    if (loop) {
        vf D = v_set1(duration);
        vf u = v_sub(t, v_mul(v_floor(v_div(t, D)), D));
        t = v_sel(v_le_(D, u), v_set1(0.0f), u);
    }
    t = v_sel(v_lt(t, lo), lo, t);
    return v_sel(v_gt(t, hi), hi, t);
}

/* nlerp: the keys are pre-flipped into one hemisphere at build time */
QB_INLINE void sample_nlerp(vf a, const vf *q0, const vf *q1, vf *r)
{
    QB_UNROLL for (int k = 0; k < 4; k++) r[k] = v_fma(a, v_sub(q1[k], q0[k]), q0[k]);
    vf inv = v_rsqrt(v_dot4(r, r));
    QB_UNROLL for (int k = 0; k < 4; k++) r[k] = v_mul(r[k], inv);
}

/* translations and scales between two keys */
QB_INLINE vf sample_lerp(vf a, vf x0, vf x1) { return v_fma(a, v_sub(x1, x0), x0); }

/* exp(r), the turn by |r| about r, for |r| <= pi (a little beyond is fine): the half turn
 * exp(r/2) = (sinc(|r|/4) r/4, cos(|r|/4)) from the polynomials of trig.h, squared,
 * (v, w)^2 = (2 w v, w^2 - |v|^2): no square root, no division, no branch */
QB_INLINE void v_exp_rotvec(const vf *r, vf *q)
{
    vf h[3], quarter = v_set1(0.25f);
    for (int e = 0; e < 3; e++) h[e] = v_mul(r[e], quarter);
    vf z = v_max(v_fma(h[0], h[0], v_fma(h[1], h[1], v_mul(h[2], h[2]))), v_set1(1e-16f));
    vf sc = v_sinc_r(z), w = v_cos_r(z), w2 = v_add(w, w);
    vf vv = v_mul(v_mul(sc, sc), z); /* |v|^2 of the half turn */
    for (int e = 0; e < 3; e++) q[e] = v_mul(w2, v_mul(sc, h[e]));
    q[3] = v_sub(v_mul(w, w), vv);
}

/* QB_INTERP_SPLINE at fraction u of the segment whose records are A (w1 w2 w3 P1) and B (P2
 * S1 S2), from key records k0, k1 (src/anim/spline.c has the maths): the rotation r (unit),
 * translation t (0 without translations) and scale s (1 without scales) */
QB_INLINE void sample_spline(vf u, const vf *k0, const vf *k1, const vf *A, const vf *B, int has_t, int has_s,
                             vf *r, vf *t, vf *s)
{
    vf one = v_set1(1.0f), v = v_sub(one, u), u2 = v_mul(u, u), v2 = v_mul(v, v);
    vf b[3] = {v_fnma(v2, v, one), v_mul(u2, v_fnma(v_set1(2.0f), u, v_set1(3.0f))), v_mul(u2, u)};
    vf q[8];
    QB_UNROLL for (int e = 0; e < 4; e++) q[e] = k0[e];
    QB_UNROLL for (int k = 0; k < 3; k++) {
        vf w[3];
        QB_UNROLL for (int e = 0; e < 3; e++) w[e] = v_mul(b[k], A[3 * k + e]);
        v_exp_rotvec(w, q + 4);
        vf p[4];
        quat_mul_body(q, p);
        QB_UNROLL for (int e = 0; e < 4; e++) q[e] = p[e];
    }
    vf inv = v_rsqrt(v_dot4(q, q));
    QB_UNROLL for (int e = 0; e < 4; e++) r[e] = v_mul(q[e], inv);
    /* Bernstein weights of the translation and scale cubics */
    vf three = v_set1(3.0f);
    vf B0 = v_mul(v2, v), B1 = v_mul(three, v_mul(u, v2)), B2 = v_mul(three, v_mul(u2, v)), B3 = v_mul(u2, u);
    QB_UNROLL for (int e = 0; e < 3; e++)
        t[e] = has_t ? v_fma(B0, k0[4 + e], v_fma(B1, A[9 + e], v_fma(B2, B[e], v_mul(B3, k1[4 + e])))) : v_set1(0.0f);
    *s = has_s ? v_fma(B0, k0[7], v_fma(B1, B[3], v_fma(B2, B[4], v_mul(B3, k1[7])))) : one;
}

#endif /* QBATCH_SIMD_SAMPLE_H */
