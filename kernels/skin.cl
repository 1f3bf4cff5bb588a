/*
 * Skinning on OpenCL: one vertex a work-item. These kernels make up the animation program,
 * built with QB_W = 1 (common.cl's vector layer on plain floats), so that a GPU runs one
 * vertex a thread and PoCL vectorises across a work-group; the maths after the records are
 * read is src/simd/anim/skin.h, the CPU kernels' own.
 *
 * Streams are byte offsets into the buffers the host made of the caller's arrays (an AoS
 * vertex array is one buffer, its fields three offsets), each with its byte stride: `s` is
 * (offset x, offset y, offset z, stride); jx and wt are (offset, stride). Joint indices are
 * clamped to maxj, so that no input reads outside the palette; a work-item past n does
 * nothing.
 */
#define QB_AT(b, off, v, stride) ((global const float *)((b) + (off) + (v) * (stride)))
#define QB_OUT(b, off, v, stride) ((global float *)((b) + (off) + (v) * (stride)))

QB_INLINE void skin_load3(global const char *b0, global const char *b1, global const char *b2, ulong4 s,
                          size_t v, vf *p)
{
    p[0] = *QB_AT(b0, s.x, v, s.w), p[1] = *QB_AT(b1, s.y, v, s.w), p[2] = *QB_AT(b2, s.z, v, s.w);
}
QB_INLINE void skin_store3(global char *b0, global char *b1, global char *b2, ulong4 s, size_t v, const vf *o)
{
    *QB_OUT(b0, s.x, v, s.w) = o[0], *QB_OUT(b1, s.y, v, s.w) = o[1], *QB_OUT(b2, s.z, v, s.w) = o[2];
}

#define QB_SKIN_ARGS                                                                                    \
    global const float *pal, uint pal_stride, uint maxj, int K, ulong n, global const char *jb, ulong2 jx, \
        global const char *wb, ulong2 wt, global const char *p0, global const char *p1,               \
        global const char *p2, ulong4 ps, global const char *n0, global const char *n1,              \
        global const char *n2, ulong4 ns, int has_n, global char *o0, global char *o1, global char *o2, \
        ulong4 os, global char *m0, global char *m1, global char *m2, ulong4 ms

kernel void qb_skin_lbs(QB_SKIN_ARGS)
{
    size_t v = get_global_id(0);
    if (v >= n) return;
    global const ushort *ix = (global const ushort *)(jb + jx.x + v * jx.y);
    global const float *w = QB_AT(wb, wt.x, v, wt.y);
    /* M = sum_k w_k P[j_k], in the CPU kernels' order (one FMA an influence from 0) */
    vf M[12];
    QB_UNROLL for (int e = 0; e < 12; e++) M[e] = 0.0f;
    for (int k = 0; k < K; k++) {
        global const float *P = pal + (size_t)min((uint)ix[k], maxj) * pal_stride;
        float wk = w[k];
        QB_UNROLL for (int e = 0; e < 12; e++) M[e] = fma(wk, P[e], M[e]);
    }
    vf p[3], o[3];
    skin_load3(p0, p1, p2, ps, v, p);
    skin_lbs_apply(M, p, 1, o);
    skin_store3(o0, o1, o2, os, v, o);
    if (has_n) {
        skin_load3(n0, n1, n2, ns, v, p);
        skin_lbs_apply(M, p, 0, o);
        skin_store3(m0, m1, m2, ms, v, o);
    }
}

kernel void qb_skin_dqs(QB_SKIN_ARGS)
{
    size_t v = get_global_id(0);
    if (v >= n) return;
    global const ushort *ix = (global const ushort *)(jb + jx.x + v * jx.y);
    global const float *w = QB_AT(wb, wt.x, v, wt.y);
    /* best: the largest-weight influence (the first on ties); then one influence at a time,
     * so that no array of records is kept (a work-item's registers stay few) */
    int best = 0;
    for (int k = 1; k < K; k++)
        if (w[k] > w[best]) best = k;
    global const float *P = pal + (size_t)min((uint)ix[best], maxj) * pal_stride;
    vf B[4] = {P[0], P[1], P[2], P[3]}, b[8], D[8], tr[3];
    QB_UNROLL for (int e = 0; e < 8; e++) b[e] = 0.0f;
    for (int k = 0; k < K; k++) {
        P = pal + (size_t)min((uint)ix[k], maxj) * pal_stride;
        QB_UNROLL for (int e = 0; e < 8; e++) D[e] = P[e];
        skin_dqs_add(D, w[k], B, b);
    }
    const vf kq = skin_dqs_finish(b, tr);
    vf p[3], o[3];
    skin_load3(p0, p1, p2, ps, v, p);
    skin_transform(b, kq, p, tr, o);
    skin_store3(o0, o1, o2, os, v, o);
    if (has_n) {
        skin_load3(n0, n1, n2, ns, v, p);
        skin_rotate(b, kq, p, o);
        skin_store3(m0, m1, m2, ms, v, o);
    }
}
