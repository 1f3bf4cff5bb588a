/*
 * Skinning maths, written once against the vector layer (src/simd/vec.h) for the lanes of
 * one block, after each lane's palette records are in lane order: src/simd/skin.c builds the
 * CPU kernels from it once per ISA, and the OpenCL animation program embeds the same text
 * (kernels/skin.cl, one vertex a work-item, common.cl as its vector layer with QB_W = 1).
 *
 * LBS: M = sum_k w_k P[j_k] (3x4 rows), p' = M (p, 1), n' = M (n, 0).
 * DQS (Kavan, Collins, Zara, O'Sullivan 2007; 2008): b = sum_k s_k w_k D[j_k], s_k the sign of
 * dot(real_k, real_best), best the largest-weight influence (first on ties); with
 * c = b / |b_real| = (r, d), r = (v, w), d = (dv, dw):
 *     p' = R(r) p + 2 (w dv - dw v + v x dv),   n' = R(r) n.
 * Both terms are quadratic in c, so b is never normalised: with b = (r, d) unnormalised and
 * k = 2 / |r|^2 the same formulas take k where they had 2 (one division for eight multiplies).
 */
#ifndef QBATCH_SIMD_SKIN_H
#define QBATCH_SIMD_SKIN_H

#include "vec.h"

/* p' = M (p, 1), or with point == 0 n' = M (n, 0); M holds 3 rows of 4 */
QB_INLINE void skin_lbs_apply(const vf *M, const vf *p, int point, vf *o)
{
    QB_UNROLL for (int r = 0; r < 3; r++) {
        vf c = point ? v_fma(M[4 * r + 2], p[2], M[4 * r + 3]) : v_mul(M[4 * r + 2], p[2]);
        o[r] = v_fma(M[4 * r], p[0], v_fma(M[4 * r + 1], p[1], c));
    }
}

/* R(q / |q|) p = p + w u + q_v x u, u = k q_v x p, k = 2 / |q|^2 (2 for a unit q) */
QB_INLINE void skin_rotate(const vf *q, vf k, const vf *p, vf *o)
{
    vf x = q[0], y = q[1], z = q[2], w = q[3];
    vf ux = v_fms(y, p[2], v_mul(z, p[1])), uy = v_fms(z, p[0], v_mul(x, p[2]));
    vf uz = v_fms(x, p[1], v_mul(y, p[0]));
    ux = v_mul(ux, k), uy = v_mul(uy, k), uz = v_mul(uz, k);
    o[0] = v_add(v_fma(w, ux, p[0]), v_fms(y, uz, v_mul(z, uy)));
    o[1] = v_add(v_fma(w, uy, p[1]), v_fms(z, ux, v_mul(x, uz)));
    o[2] = v_add(v_fma(w, uz, p[2]), v_fms(x, uy, v_mul(y, ux)));
}

/* One influence of the dual-quaternion blend: b += s w D, with s the sign of
 * dot(real(D), B) and B the real part of the vertex's largest-weight influence (Kavan et al.
 * 2007, section 4.2: antipodality) */
QB_INLINE void skin_dqs_add(const vf *D, vf w, const vf *B, vf *b)
{
    vf d = v_add(v_fma(D[0], B[0], v_mul(D[1], B[1])), v_fma(D[2], B[2], v_mul(D[3], B[3])));
    vf sw = v_xor(w, v_sel(v_lt(d, v_set1(0.0f)), v_signmask(), v_set1(0.0f)));
    QB_UNROLL for (int e = 0; e < 8; e++) b[e] = v_fma(sw, D[e], b[e]);
}

/* From the blend b = (r, d), unnormalised: k = 2 / |r|^2 and the translation that
 * c = b / |r| applies, tr = 2 (w dv - dw v + v x dv) of c = k (w dv - dw v + v x dv) of b (the
 * vector part of 2 d r̄); the rotation is skin_rotate(b, k, ...) */
QB_INLINE vf skin_dqs_finish(const vf *b, vf *tr)
{
    const vf *r = b, *dq = b + 4;
    vf k = v_div(v_set1(2.0f), v_dot4(b, b));
    tr[0] = v_mul(k, v_add(v_fms(r[3], dq[0], v_mul(dq[3], r[0])), v_fms(r[1], dq[2], v_mul(r[2], dq[1]))));
    tr[1] = v_mul(k, v_add(v_fms(r[3], dq[1], v_mul(dq[3], r[1])), v_fms(r[2], dq[0], v_mul(r[0], dq[2]))));
    tr[2] = v_mul(k, v_add(v_fms(r[3], dq[2], v_mul(dq[3], r[2])), v_fms(r[0], dq[1], v_mul(r[1], dq[0]))));
    return k;
}

#endif /* QBATCH_SIMD_SKIN_H */
