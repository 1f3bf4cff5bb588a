/*
 * Skinning maths, written once against the vector layer (src/simd/vec.h) for the lanes of
 * one block, after each lane's palette records are in lane order: src/simd/anim/skin_lbs.c and
 * skin_dqs.c build the CPU kernels from it once per ISA, and the OpenCL animation program
 * embeds the same text (kernels/skin.cl, one vertex a work-item, common.cl as its vector
 * layer with QB_W = 1).
 *
 * LBS: M = sum_k w_k P[j_k] (3x4 rows), p' = M (p, 1), n' = M (n, 0).
 * DQS (Kavan, Collins, Zara, O'Sullivan 2007; 2008): b = sum_k s_k w_k D[j_k], s_k the sign of
 * dot(real_k, real_best), best the largest-weight influence (first on ties); with
 * c = b / |b_real| = (r, d), r = (v, w), d = (dv, dw):
 *     p' = R(r) p + 2 (w dv - dw v + v x dv),   n' = R(r) n.
 * Both terms are quadratic in c, so b is never normalised: with b = (r, d) unnormalised and
 * k = 2 / |r|^2 the same formulas take k where they had 2 (one division for eight multiplies),
 * and k is taken out of both: p' = p + k (X + t), X the rotation's quadratic part
 * (skin_rot_x), t the translation's (skin_dqs_finish).
 */
#ifndef QBATCH_SIMD_SKIN_H
#define QBATCH_SIMD_SKIN_H

#include "../vec.h"

/* p' = M (p, 1), or with point == 0 n' = M (n, 0); M holds 3 rows of 4 */
QB_INLINE void skin_lbs_apply(const vf *M, const vf *p, int point, vf *o)
{
    QB_UNROLL for (int r = 0; r < 3; r++) {
        vf c = point ? v_fma(M[4 * r + 2], p[2], M[4 * r + 3]) : v_mul(M[4 * r + 2], p[2]);
        o[r] = v_fma(M[4 * r], p[0], v_fma(M[4 * r + 1], p[1], c));
    }
}

/* R(q / |q|) p = p + w u + q_v x u, u = k c, c = q_v x p, k = 2 / |q|^2 (2 for a unit q), is
 * p + k X with X = w c + q_v x c: k taken out of both terms, so that the division for k runs
 * beside the two cross products and meets them in the last multiply-add */
QB_INLINE void skin_rot_x(const vf *q, const vf *p, vf *X)
{
    vf x = q[0], y = q[1], z = q[2], w = q[3];
    vf cx = v_fms(y, p[2], v_mul(z, p[1])), cy = v_fms(z, p[0], v_mul(x, p[2]));
    vf cz = v_fms(x, p[1], v_mul(y, p[0]));
    X[0] = v_fma(w, cx, v_fms(y, cz, v_mul(z, cy)));
    X[1] = v_fma(w, cy, v_fms(z, cx, v_mul(x, cz)));
    X[2] = v_fma(w, cz, v_fms(x, cy, v_mul(y, cx)));
}

/* o = R(q / |q|) p (normals) */
QB_INLINE void skin_rotate(const vf *q, vf k, const vf *p, vf *o)
{
    vf X[3];
    skin_rot_x(q, p, X);
    QB_UNROLL for (int c = 0; c < 3; c++) o[c] = v_fma(k, X[c], p[c]);
}

/* o = R(q / |q|) p + k t (DQS positions: t the unscaled translation from skin_dqs_finish) */
QB_INLINE void skin_transform(const vf *q, vf k, const vf *p, const vf *t, vf *o)
{
    vf X[3];
    skin_rot_x(q, p, X);
    QB_UNROLL for (int c = 0; c < 3; c++) o[c] = v_fma(k, v_add(X[c], t[c]), p[c]);
}

/* One influence of the dual-quaternion blend: b += s w D, with s the sign of
 * dot(real(D), B) and B the real part of the vertex's largest-weight influence (Kavan et al.
 * 2007, section 4.2: antipodality). s w is w with the dot's sign bit: the dot's innermost
 * addend is +0, so an exact zero comes out +0 and is not flipped, as `dot < 0` would not. */
QB_INLINE void skin_dqs_add(const vf *D, vf w, const vf *B, vf *b)
{
    vf d = v_add(v_fma(D[0], B[0], v_mul(D[1], B[1])), v_fma(D[2], B[2], v_fma(D[3], B[3], v_set1(0.0f))));
    vf sw = v_xor(w, v_and(d, v_signmask()));
    QB_UNROLL for (int e = 0; e < 8; e++) b[e] = v_fma(sw, D[e], b[e]);
}

/* From the blend b = (r, d), unnormalised: k = 2 / |r|^2, and t with k t the translation that
 * c = b / |r| applies, 2 (w dv - dw v + v x dv) of c = k (w dv - dw v + v x dv) of b (the
 * vector part of 2 d r̄); skin_transform(b, k, p, t, ...) applies rotation and translation */
QB_INLINE vf skin_dqs_finish(const vf *b, vf *t)
{
    const vf *r = b, *dq = b + 4;
    t[0] = v_add(v_fms(r[3], dq[0], v_mul(dq[3], r[0])), v_fms(r[1], dq[2], v_mul(r[2], dq[1])));
    t[1] = v_add(v_fms(r[3], dq[1], v_mul(dq[3], r[1])), v_fms(r[2], dq[0], v_mul(r[0], dq[2])));
    t[2] = v_add(v_fms(r[3], dq[2], v_mul(dq[3], r[2])), v_fms(r[0], dq[1], v_mul(r[1], dq[0])));
    return v_div(v_set1(2.0f), v_dot4(b, b));
}

#endif /* QBATCH_SIMD_SKIN_H */
