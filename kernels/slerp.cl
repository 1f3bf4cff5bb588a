/*
 * slerp (HIGH and FAST) and nlerp, SoA and AoS: the algorithms of src/simd/slerp.c and
 * src/simd/nlerp.c, line for line (see there for the derivations and error budget).
 */

/* Flips q1 onto q0's hemisphere: returns |dot| and writes sign(dot) q1 to p. */
QB_INLINE vf hemisphere(const vf *q0, const vf *q1, vf *p)
{
    vf d = v_dot4(q0, q1);
    vf sg = v_and(d, v_signmask());
    #pragma unroll
    for (int k = 0; k < 4; k++) p[k] = v_xor(q1[k], sg);
    return v_xor(d, sg);
}

QB_INLINE void slerp_high_body(const vf *in, vf *out)
{
    const vf *q0 = in;
    vf p[4], a[4], b[4];
    vf d = hemisphere(q0, in + 4, p);
    vf t = in[8];
    #pragma unroll
    for (int k = 0; k < 4; k++) {
        a[k] = v_add(q0[k], p[k]);
        b[k] = v_sub(p[k], q0[k]);
    }
    vf one = v_set1(1.0f);
    vf aa = v_dot4(a, a);
    vf bb = v_max(v_dot4(b, b), v_set1(1e-30f)); /* no 0 * inf, no subnormal x^2 */
    vf ra = v_rsqrt(aa), rb = v_rsqrt(bb);
    vf na = v_mul(aa, ra), nb = v_mul(bb, rb);

    /* A = c pi/4 + atan(x), c in {0, 1} */
    vm big = v_gt(nb, v_mul(v_set1(QB_TAN_PI_8), na));
    vf sin_theta = v_mul(v_mul(na, nb), v_set1(0.5f));
    vf x = v_div(v_sel(big, v_xor(d, v_signmask()), nb), v_sel(big, v_add(one, sin_theta), na));
    vf pa = v_atanc_r(v_mul(x, x));
    vf atn = v_mul(x, pa);
    vf c = v_sel(big, one, v_set1(0.0f));

    /* u = 2t - 1 and its rounding error */
    vf u = v_fms(v_set1(2.0f), t, one);
    vf eu = v_sel(v_lt(t, v_set1(0.25f)), v_fms(v_set1(2.0f), t, v_add(u, one)), v_set1(0.0f));

    /* psi = phi - k pi/2 = w pi/4 + u atan(x) + (eu A), w = c u - 2k exact */
    vf A = v_fma(c, v_set1(QB_PI_4_HI), atn);
    vf k = v_round(v_mul(v_mul(u, A), v_set1(QB_2_PI)));
    vf w = v_fms(c, u, v_add(k, k));
    vf wp = v_mul(w, v_set1(QB_PI_4_HI));
    vf wpe = v_fms(w, v_set1(QB_PI_4_HI), wp);
    vf lo = v_fma(eu, A, v_fma(w, v_set1(QB_PI_4_LO), wpe));
    vf psi = v_add(v_fma(u, atn, wp), lo);

    vf z = v_mul(psi, psi);
    vf sinc = v_sinc_r(z);
    vf sp = v_mul(psi, sinc), cp = v_cos_r(z);
    v_quadrant(k, &cp, &sp);

    /* coefficient of b: sin(phi)/|b|, in sinc form where b may vanish */
    vm near = v_mand(v_eq(k, v_set1(0.0f)), v_mnot(big));
    vf cb = v_sel(near, v_mul(v_mul(sinc, v_mul(u, pa)), ra), v_mul(sp, rb));
    vf ca = v_mul(cp, ra);
    #pragma unroll
    for (int j = 0; j < 4; j++) out[j] = v_fma(ca, a[j], v_mul(cb, b[j]));
}

/* f(s, x) = sin(s A) / sin A from x - 1 = cos A - 1, Eberly's nested series (src/poly.h) */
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
    #pragma unroll
    for (int k = 0; k < 4; k++) a[k] = v_add(q0[k], p[k]);
    vf aa = v_dot4(a, a);
    vf ra = v_rsqrt(aa);
    vf xm1 = v_fms(v_mul(aa, ra), v_set1(0.5f), v_set1(1.0f));
    vf s1 = v_add(in[8], in[8]);
    vf c0 = v_mul(eberly(v_sub(v_set1(2.0f), s1), xm1), ra);
    vf c1 = v_mul(eberly(s1, xm1), ra);
    #pragma unroll
    for (int j = 0; j < 4; j++) out[j] = v_fma(c0, q0[j], v_mul(c1, p[j]));
}

/* normalize(q0 + t (q1' - q0)), q1' = ±q1 on q0's hemisphere */
QB_INLINE void nlerp_body(const vf *in, vf *out)
{
    const vf *q0 = in, *q1 = in + 4;
    vf t = in[8], r[4];
    vf d = v_dot4(q0, q1);
    vf sg = v_and(d, v_signmask());
    #pragma unroll
    for (int k = 0; k < 4; k++) r[k] = v_fma(t, v_sub(v_xor(q1[k], sg), q0[k]), q0[k]);
    vf inv = v_rsqrt(v_dot4(r, r));
    #pragma unroll
    for (int k = 0; k < 4; k++) out[k] = v_mul(r[k], inv);
}

QB_SOA_KERNEL(qb_slerp_high, 9, 4, slerp_high_body)
QB_SOA_KERNEL(qb_slerp_fast, 9, 4, slerp_fast_body)
QB_SOA_KERNEL(qb_nlerp, 9, 4, nlerp_body)
QB_AOS_QQT_KERNEL(qb_slerp_aos_high, slerp_high_body)
QB_AOS_QQT_KERNEL(qb_slerp_aos_fast, slerp_fast_body)
QB_AOS_QQT_KERNEL(qb_nlerp_aos, nlerp_body)
