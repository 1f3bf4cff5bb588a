/*
 * Dual-quaternion skinning, written once against vec.h and compiled per ISA. The shared parts,
 * block loop and attribute loads and stores are in skin_io.h; the maths in skin.h.
 */
#include "skin_io.h"

/* DQS in two halves, so that the loop can run the record loads and transposes of one block
 * beside the maths of the blocks before it, one long dependency chain (docs/skinning.md) */
QB_INLINE void dqs_load(const qb_skin_job *j, size_t v, size_t m, const int K, const uint32_t *off, vf (*D)[8], vf *w)
{
    if (j->prefetch) skin_prefetch(j, v);
    const float *wt = AT(j->w, v, j->wstride);
    const size_t wsd = j->wstride / sizeof(float);
    /* each influence's dual quaternion in lane order (an unweighted record load: no multiply
     * by a weight of 1), and its weight */
    for (int k = 0; k < K; k++) v_blend_records(j->palette, off + k, (size_t)K, NULL, 0, 1, 8, m, D[k]);
    if (K == 4 && wsd == 4) {
        /* four packed weights a vertex: the deinterleaving load of AoS quaternions */
        v_load_aos4(wt, m, &w[0], &w[1], &w[2], &w[3]);
    } else {
        /* strided (fields of interleaved vertices) or fewer: up to four a vertex a masked load
         * (where a 16-lane gather would cost about 14 cycles on Zen 5, four of them a vertex) */
        v_load_fields(wt, j->wstride, m, K < 4 ? K : 4, w);
        if (K > 4) v_load_fields(wt + 4, j->wstride, m, K - 4, w + 4);
    }
}

QB_INLINE void dqs_apply(const qb_skin_job *j, size_t v, size_t m, const int K, vf (*D)[8], const vf *w, const int pn)
{
    /* best: the largest-weight influence (strict >: the first wins ties, as in the reference) */
    vf B[4], bw = w[0], b[8], tr[3];
    for (int e = 0; e < 4; e++) B[e] = D[0][e];
    for (int k = 1; k < K; k++) {
        vm gt = v_gt(w[k], bw);
        bw = v_sel(gt, w[k], bw);
        for (int e = 0; e < 4; e++) B[e] = v_sel(gt, D[k][e], B[e]);
    }
    for (int e = 0; e < 8; e++) b[e] = v_set1(0.0f);
    for (int k = 0; k < K; k++) skin_dqs_add(D[k], w[k], B, b);
    const vf kq = skin_dqs_finish(b, tr);
    vf p[6], o[6];
    if (pn && m == QB_W) { /* 24-byte position + normal vertices (j->pn_in), a whole block */
        v_load_aos6(AT(j->p[0], v, j->pstride), p);
        skin_transform(b, kq, p, tr, o);
        skin_rotate(b, kq, p + 3, o + 3);
        st_pn(j, v, m, o);
    } else if (j->nrm[0]) {
        ld_attr3(j->p, j->pstride, v, m, p);
        skin_transform(b, kq, p, tr, o);
        ld_attr3(j->nrm, j->nstride, v, m, p + 3);
        skin_rotate(b, kq, p + 3, o + 3);
        st_pn(j, v, m, o);
    } else {
        ld_attr3(j->p, j->pstride, v, m, p);
        skin_transform(b, kq, p, tr, o);
        st_attr3(j->op, j->opstride, v, m, o, j->stream);
    }
}

QB_INLINE void dqs_block(const qb_skin_job *j, size_t v, size_t m, const int K, const uint32_t *off)
{
    vf D[8][8], w[8];
    if (K < 1 || K > 8) return; /* the API allows 1..8 */
    dqs_load(j, v, m, K, off, D, w);
    dqs_apply(j, v, m, K, D, w, 0);
}

/* whole blocks from v to e (a multiple of QB_W apart), pipelined two blocks deep: the loads of
 * block i + 2 are issued before the maths of block i, three buffers in turn, unrolled (a ring
 * indexed at run time defeats register allocation; docs/skinning.md). Every buffer is loaded
 * under the same condition as it is used, which gcc cannot see. */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
QB_INLINE void dqs_blocks(const qb_skin_job *j, size_t v, size_t e, const int K, const uint32_t *off)
{
    vf D0[8][8], w0[8], D1[8][8], w1[8], D2[8][8], w2[8];
    const size_t ob = QB_W * (size_t)K, nb = (e - v) / QB_W;
    const int pn = j->pn_in && j->nrm[0]; /* loop-invariant: one predicted branch a block */
    if (K < 1 || K > 8 || v >= e) return;
#define DQS_LD(b, D, w) if ((b) < nb) dqs_load(j, v + (b) * QB_W, QB_W, K, off + (b) * ob, D, w)
#define DQS_AP(b, D, w) if ((b) < nb) dqs_apply(j, v + (b) * QB_W, QB_W, K, D, w, pn)
    DQS_LD(0, D0, w0);
    DQS_LD(1, D1, w1);
    for (size_t b = 0; b < nb; b += 3) {
        DQS_LD(b + 2, D2, w2);
        DQS_AP(b, D0, w0);
        DQS_LD(b + 3, D0, w0);
        DQS_AP(b + 1, D1, w1);
        DQS_LD(b + 4, D1, w1);
        DQS_AP(b + 2, D2, w2);
    }
#undef DQS_LD
#undef DQS_AP
}
#pragma GCC diagnostic pop

void QB_FN(anim_skin_dqs)(const qb_skin_job *j, size_t v0, size_t v1)
{
    switch (j->k) {
    case 1: SKIN_LOOP(dqs_blocks, dqs_block, 1, 8); break;
    case 2: SKIN_LOOP(dqs_blocks, dqs_block, 2, 8); break;
    case 4: SKIN_LOOP(dqs_blocks, dqs_block, 4, 8); break;
    default: SKIN_LOOP(dqs_blocks, dqs_block, j->k, 8); break;
    }
}
