/*
 * Vector helpers written with the vector layer's own operations, shared by every ISA and by
 * the OpenCL kernels (which embed this file after kernels/common.cl, their vector layer).
 */
#ifndef QBATCH_VEC_COMMON_H
#define QBATCH_VEC_COMMON_H

/* Polynomials c0 + c1 z + ..., highest coefficient first in the call, in Estrin's scheme:
 * pairs (c0 + c1 z) in parallel, joined by powers of z, so the dependency chain is log-deep
 * rather than one FMA per degree (the kernels are latency-bound, not port-bound). */
QB_INLINE vf v_poly3(vf z, float c3, float c2, float c1, float c0)
{
    vf z2 = v_mul(z, z);
    return v_fma(v_fma(v_set1(c3), z, v_set1(c2)), z2, v_fma(v_set1(c1), z, v_set1(c0)));
}
QB_INLINE vf v_poly4(vf z, float c4, float c3, float c2, float c1, float c0)
{
    vf z2 = v_mul(z, z);
    vf hi = v_fma(v_set1(c4), z2, v_fma(v_set1(c3), z, v_set1(c2)));
    return v_fma(hi, z2, v_fma(v_set1(c1), z, v_set1(c0)));
}
QB_INLINE vf v_poly5(vf z, float c5, float c4, float c3, float c2, float c1, float c0)
{
    vf z2 = v_mul(z, z);
    vf hi = v_fma(v_fma(v_set1(c5), z, v_set1(c4)), z2, v_fma(v_set1(c3), z, v_set1(c2)));
    return v_fma(hi, z2, v_fma(v_set1(c1), z, v_set1(c0)));
}
/* a . b over four components, as a tree: (a0 b0 + a1 b1) + (a2 b2 + a3 b3) */
QB_INLINE vf v_dot4(const vf *a, const vf *b)
{
    return v_add(v_fma(a[0], b[0], v_mul(a[1], b[1])), v_fma(a[2], b[2], v_mul(a[3], b[3])));
}

#ifndef QB_LAYER_DOT4_ACCURATE
/* a . b over four components to within ~0.5 ulp of the exact value: Ogita-Rump-Oishi Dot2,
 * products split exactly by FMA and the sums by TwoSum (Knuth), errors added at the end.
 * (A layer without FMA defines its own and QB_LAYER_DOT4_ACCURATE.) */
QB_INLINE vf v_dot4_accurate(const vf *a, const vf *b)
{
    vf h[4], l = v_set1(0.0f);
    QB_UNROLL for (int k = 0; k < 4; k++) {
        h[k] = v_mul(a[k], b[k]);
        l = v_add(l, v_fms(a[k], b[k], h[k]));
    }
    vf s = h[0];
    QB_UNROLL for (int k = 1; k < 4; k++) {
        vf t = v_add(s, h[k]), bv = v_sub(t, s);
        l = v_add(l, v_add(v_sub(s, v_sub(t, bv)), v_sub(h[k], bv)));
        s = t;
    }
    return v_add(s, l);
}
#endif

#endif /* QBATCH_VEC_COMMON_H */
