/*
 * SIMD Euler angles, in a canonical frame: the API (src/euler_seq.c) maps any of scipy's 24
 * sequences onto it by choosing which input and output arrays play the axes i, j, k, so one
 * body serves every order. Extrinsic axes (i, j, k) with angles (a, b, c) mean
 *     q = q_k(c) q_j(b) q_i(a),    q_e(x) = (sin(x/2) e, cos(x/2)),
 * Tait-Bryan when i, j, k are distinct, proper (i, j, i) otherwise, k then being the third
 * axis; e = eps_ijk (+1 or -1) is the permutation's sign. Intrinsic sequences are the
 * extrinsic ones reversed, with the angles reversed (the API swaps the angle arrays).
 * Quaternion slots: (q_i, q_j, q_k, w); angle slots: (a, b, c).
 *
 * The maths only, written against the vector layer (src/simd/vec.h): src/simd/euler.c builds
 * the CPU kernels once per ISA, and the OpenCL program embeds the same text.
 */
#ifndef QBATCH_SIMD_EULER_H
#define QBATCH_SIMD_EULER_H

#include "rotvec.h"

/*
 * The product of the three elementary rotations written out (e_j e_i = -e e_k, e_k e_i = e e_j,
 * e_k e_j = -e e_i; for proper sequences e_i e_k = -e e_j):
 *   Tait-Bryan: w = ca cb cc + e sa sb sc,  q_i = sa cb cc - e ca sb sc,
 *               q_j = ca sb cc + e sa cb sc, q_k = ca cb sc - e sa sb cc;
 *   proper:     w = cb (ca cc - sa sc),  q_i = cb (sa cc + ca sc),
 *               q_j = sb (ca cc + sa sc), q_k = e sb (ca sc - sa cc),
 * with (sx, cx) = (sin, cos)(x/2).
 */
QB_INLINE void euler_from_body(const vf *in, vf *out, int proper, float e)
{
    vf s[3], c[3], h = v_set1(0.5f), ve = v_set1(e);
    QB_UNROLL for (int k = 0; k < 3; k++) v_sincos(v_mul(in[k], h), &s[k], &c[k]);
    vf sa = s[0], ca = c[0], sb = s[1], cb = c[1], sc = s[2], cc = c[2];
    if (proper) {
        vf cc_ = v_fnma(sa, sc, v_mul(ca, cc)), sp = v_fma(sa, cc, v_mul(ca, sc));
        vf cm = v_fma(sa, sc, v_mul(ca, cc)), sm = v_fnma(sa, cc, v_mul(ca, sc));
        out[0] = v_mul(cb, sp);
        out[1] = v_mul(sb, cm);
        out[2] = v_mul(v_mul(sb, sm), ve);
        out[3] = v_mul(cb, cc_);
    } else {
        vf cacb = v_mul(ca, cb), sasb = v_mul(sa, sb), sacb = v_mul(sa, cb), casb = v_mul(ca, sb);
        vf esc = v_mul(sc, ve);
        out[0] = v_fnma(casb, esc, v_mul(sacb, cc));
        out[1] = v_fma(sacb, esc, v_mul(casb, cc));
        out[2] = v_fnma(v_mul(sasb, ve), cc, v_mul(cacb, sc));
        out[3] = v_fma(sasb, esc, v_mul(cacb, cc));
    }
}

/* x wrapped into [-pi, pi] in whole turns (8 eighths), x = m pi/4 + c as v_atan2_parts gives */
QB_INLINE vf euler_wrap(vf m, vf c)
{
    vf approx = v_fma(m, v_set1(QB_PI_4_HI), c), pi = v_set1(3.14159265358979f);
    m = v_sel(v_gt(approx, pi), v_sub(m, v_set1(8.0f)), m);
    m = v_sel(v_lt(approx, v_xor(pi, v_signmask())), v_add(m, v_set1(8.0f)), m);
    return v_eighths(m, c);
}

/*
 * Angles of a unit quaternion by Bernardes and Viollet, "Quaternion to Euler angles
 * conversion: a direct, general and computationally efficient method", PLoS ONE 17 (2022),
 * the algorithm of scipy's Rotation.as_euler, including its conventions:
 *   proper: (A, B, C, D) = (w, q_i, q_j, e q_k); Tait-Bryan: (w - q_j, q_i + e q_k, q_j + w,
 *   e q_k - q_i) (a rotation of the frame by pi/2 about j that makes it proper);
 *   b = 2 atan2(|(C, D)|, |(A, B)|), s = atan2(B, A), d = atan2(D, C), a = s - d, c = s + d;
 *   where b lies within 1e-7 of 0 or pi (gimbal lock) the extrinsic third angle is 0 and the
 *   first 2s or -2d (intrinsic: its third, i.e. a here, is 0, and c 2s or 2d);
 *   Tait-Bryan: c = e c, b = b - pi/2; every angle wrapped into [-pi, pi].
 * b comes out in [0, pi] (proper) or [-pi/2, pi/2]. The sums stay in eighths of a turn and
 * small parts until the end, so the offsets and the wrap add no rounding.
 */
QB_INLINE void euler_to_body(const vf *in, vf *out, int proper, float e, int intrinsic)
{
    vf ve = v_set1(e), qi = in[0], qj = in[1], qk = v_mul(in[2], ve), w = in[3];
    vf A = proper ? w : v_sub(w, qj), B = proper ? qi : v_add(qi, qk);
    vf C = proper ? qj : v_add(qj, w), D = proper ? qk : v_sub(qk, qi);
    vf hab = v_sqrt(v_fma(A, A, v_mul(B, B))), hcd = v_sqrt(v_fma(C, C, v_mul(D, D)));
    vf mb, cb, eb, ms, cs, md, cd;
    v_atan2_pos(hcd, hab, &mb, &cb, &eb);
    v_atan2_parts(B, A, &ms, &cs);
    v_atan2_parts(D, C, &md, &cd);
    vf two = v_set1(2.0f), zero = v_set1(0.0f);
    mb = v_mul(mb, two), cb = v_mul(cb, two);
    /* b and b - pi, each without rounding the eighths */
    vm lock0 = v_lt(v_eighths(mb, cb), v_set1(1e-7f));
    vm lockpi = v_gt(v_eighths(v_sub(mb, v_set1(4.0f)), cb), v_set1(-1e-7f));
    vf ma = v_sub(ms, md), ca = v_sub(cs, cd), mc = v_add(ms, md), cc = v_add(cs, cd);
    /* the lock's one free angle: 2s at b = 0, -2d (extrinsic) or 2d (intrinsic) at b = pi */
    vf dsign = v_set1(intrinsic ? 2.0f : -2.0f);
    vf ml = v_sel(lock0, v_mul(ms, two), v_mul(md, dsign));
    vf cl = v_sel(lock0, v_mul(cs, two), v_mul(cd, dsign));
    vm lock = v_mor(lock0, lockpi);
    if (intrinsic) {
        ma = v_sel(lock, zero, ma), ca = v_sel(lock, zero, ca);
        mc = v_sel(lock, ml, mc), cc = v_sel(lock, cl, cc);
    } else {
        ma = v_sel(lock, ml, ma), ca = v_sel(lock, cl, ca);
        mc = v_sel(lock, zero, mc), cc = v_sel(lock, zero, cc);
    }
    if (!proper) {
        mc = v_mul(mc, ve), cc = v_mul(cc, ve);
        mb = v_sub(mb, two);
    }
    out[0] = euler_wrap(ma, ca);
    out[1] = v_eighths(mb, cb);
    out[2] = euler_wrap(mc, cc);
}

/* The instances the kernels are built from (src/simd/euler.c, kernels/euler.cl): Tait-Bryan
 * (tb) or proper (pr), e = +1 (p) or -1 (n), and for the angles extrinsic or intrinsic (i). */
#define QB_EULER_FROM_BODY(name, proper, e) \
    QB_INLINE void name(const vf *in, vf *out) { euler_from_body(in, out, proper, e); }
#define QB_EULER_TO_BODY(name, proper, e, intrinsic) \
    QB_INLINE void name(const vf *in, vf *out) { euler_to_body(in, out, proper, e, intrinsic); }
QB_EULER_FROM_BODY(from_euler_tb_p_body, 0, 1.0f)
QB_EULER_FROM_BODY(from_euler_tb_n_body, 0, -1.0f)
QB_EULER_FROM_BODY(from_euler_pr_p_body, 1, 1.0f)
QB_EULER_FROM_BODY(from_euler_pr_n_body, 1, -1.0f)
QB_EULER_TO_BODY(to_euler_tb_p_body, 0, 1.0f, 0)
QB_EULER_TO_BODY(to_euler_tb_n_body, 0, -1.0f, 0)
QB_EULER_TO_BODY(to_euler_pr_p_body, 1, 1.0f, 0)
QB_EULER_TO_BODY(to_euler_pr_n_body, 1, -1.0f, 0)
QB_EULER_TO_BODY(to_euler_tb_pi_body, 0, 1.0f, 1)
QB_EULER_TO_BODY(to_euler_tb_ni_body, 0, -1.0f, 1)
QB_EULER_TO_BODY(to_euler_pr_pi_body, 1, 1.0f, 1)
QB_EULER_TO_BODY(to_euler_pr_ni_body, 1, -1.0f, 1)

#endif /* QBATCH_SIMD_EULER_H */
