/*
 * SIMD skinning, written once against vec.h and compiled per ISA; lanes are vertices.
 *
 * A block of QB_W vertices blends its palette records lane by lane (v_blend_records in the
 * vec layer: each lane's record is summed in registers, then the block is transposed into lane
 * order once) instead of gathering every matrix entry, the records found through a table of
 * offsets made for a chunk of vertices at a time (v_rec_offsets: indices clamped to the last
 * joint, so that no input makes it read outside the palette). 1, 2 and 4 influences are
 * specialised (the influence loop is unrolled with a constant count); 3 and 5..8 run the
 * generic loop. SoA attributes (stride 4) use plain vector loads and stores; interleaved (AoS)
 * ones masked field loads and stores with an in-register transpose (ld_attr3, st_attr3).
 *
 * The maths (src/simd/skin.h) is shared with the OpenCL animation kernels.
 */
#include <stdint.h>
#include <string.h>

#include "../anim/anim.h"
#include "skin.h"
#include "vec.h"

#define AT(p, v, stride) ((const float *)((const char *)(p) + (v) * (stride)))

static const float qb_iota[16] __attribute__((aligned(64))) = {0, 1, 2, 3, 4, 5, 6, 7,
                                                               8, 9, 10, 11, 12, 13, 14, 15};

QB_INLINE vf ld_attr(const float *p, size_t stride, size_t v, size_t m)
{
    if (stride == sizeof(float)) {
        const float *q = p + v;
        return m == QB_W ? v_load(q) : v_load_n(q, m);
    }
    return v_gather_n(AT(p, v, stride), v_mul(v_load(qb_iota), v_set1((float)(stride / sizeof(float)))), m);
}

QB_INLINE void st_attr(float *p, size_t stride, size_t v, size_t m, vf a, int nt)
{
    if (stride == sizeof(float)) {
        if (m == QB_W && nt) v_stream(p + v, a); /* the API checked the alignment */
        else if (m == QB_W) v_store(p + v, a);
        else v_store_n(p + v, a, m);
        return;
    }
    float b[QB_W] __attribute__((aligned(64)));
    v_store(b, a);
    for (size_t l = 0; l < m; l++) *(float *)((char *)p + (v + l) * stride) = b[l];
}

/* An attribute's three components: SoA streams (vector loads), interleaved x, y, z (fields of
 * an AoS vertex: v_load_fields, one masked load a vertex and an in-register transpose), or three
 * strided fields anywhere (gathers, element-by-element stores) */
QB_INLINE int xyz_adjacent(const float *const *p, size_t stride)
{
    return stride != sizeof(float) && p[1] == p[0] + 1 && p[2] == p[0] + 2;
}
QB_INLINE void ld_attr3(const float *const *p, size_t stride, size_t v, size_t m, vf *o)
{
    if (xyz_adjacent(p, stride)) v_load_fields(AT(p[0], v, stride), stride, m, 3, o);
    else
        for (int c = 0; c < 3; c++) o[c] = ld_attr(p[c], stride, v, m);
}
QB_INLINE void st_attr3(float *const *p, size_t stride, size_t v, size_t m, const vf *a, int nt)
{
    if (xyz_adjacent((const float *const *)p, stride)) v_store_xyz((float *)AT(p[0], v, stride), stride, m, a[0], a[1], a[2]);
    else
        for (int c = 0; c < 3; c++) st_attr(p[c], stride, v, m, a[c], nt);
}

/* Software prefetch of the streams SKIN_AHEAD vertices ahead of block v (every line of that
 * block's span in each stream; a prefetch never faults, past the end included). With AoS
 * vertices the span of one field covers the others only roughly (their lines may differ by
 * one at the ends); the hardware prefetcher covers that much. */
#define SKIN_AHEAD 512
QB_INLINE void pf_span(const void *p, size_t stride, size_t v)
{
    const char *a = (const char *)p + (v + SKIN_AHEAD) * stride;
    for (size_t o = 0; o < QB_W * stride; o += 64) __builtin_prefetch(a + o, 0, 3);
}
QB_INLINE void skin_prefetch(const qb_skin_job *j, size_t v)
{
    /* packed index and weight streams; in an interleaved vertex they share the positions' lines */
    if (j->jstride == 2 * (size_t)j->k) pf_span(j->jidx, j->jstride, v);
    if (j->wstride == 4 * (size_t)j->k) pf_span(j->w, j->wstride, v);
    /* SoA: three streams an attribute; interleaved: the x stream's lines hold y and z */
    for (int c = 0; c < (j->pstride == sizeof(float) ? 3 : 1); c++) pf_span(j->p[c], j->pstride, v);
    if (j->nrm[0])
        for (int c = 0; c < (j->nstride == sizeof(float) ? 3 : 1); c++) pf_span(j->nrm[c], j->nstride, v);
}

QB_INLINE void lbs_block(const qb_skin_job *j, size_t v, size_t m, const int K, const uint32_t *off)
{
    vf M[12];
    if (K < 1 || K > 8) return; /* the API allows 1..8 */
    if (j->prefetch) skin_prefetch(j, v);
    /* palette offsets from the chunk's table, weights straight from the vertex stream */
    v_blend_records(j->palette, off, (size_t)K, AT(j->w, v, j->wstride), j->wstride / sizeof(float), K, 12, m, M);
    vf p[3], o[3];
    ld_attr3(j->p, j->pstride, v, m, p);
    skin_lbs_apply(M, p, 1, o);
    st_attr3(j->op, j->opstride, v, m, o, j->stream);
    if (j->nrm[0]) {
        ld_attr3(j->nrm, j->nstride, v, m, p);
        skin_lbs_apply(M, p, 0, o);
        st_attr3(j->on, j->onstride, v, m, o, j->stream);
    }
}

/* whole blocks from v to e (a multiple of QB_W apart): one after the other (running the loads
 * of the next block beside this one's maths, as DQS does below, made LBS 10-20 % slower) */
QB_INLINE void lbs_blocks(const qb_skin_job *j, size_t v, size_t e, const int K, const uint32_t *off)
{
    for (; v < e; v += QB_W, off += QB_W * (size_t)K) lbs_block(j, v, QB_W, K, off);
}

/* DQS in two halves, so that the loop can run the record loads and transposes of one block
 * beside the maths of the blocks before it, one long dependency chain (DQS 4.2 -> 3.7 ns a
 * vertex on AVX-512 one block deep, alternating runs; docs/skinning.md) */
QB_INLINE void dqs_load(const qb_skin_job *j, size_t v, size_t m, const int K, const uint32_t *off, vf (*D)[8], vf *w)
{
    if (j->prefetch) skin_prefetch(j, v);
    const float *wt = AT(j->w, v, j->wstride);
    const size_t wsd = j->wstride / sizeof(float);
    /* each influence's dual quaternion in lane order (an unweighted record load, 9 % faster
     * than a blend with weight 1), and its weight */
    for (int k = 0; k < K; k++) v_blend_records(j->palette, off + k, (size_t)K, NULL, 0, 1, 8, m, D[k]);
    if (K == 4 && wsd == 4) {
        /* four packed weights a vertex: the deinterleaving load of AoS quaternions */
        v_load_aos4(wt, m, &w[0], &w[1], &w[2], &w[3]);
    } else {
        /* strided (fields of interleaved vertices) or fewer: up to four a vertex a masked load
         * (a 16-lane gather costs about 14 cycles on Zen 5, four of them ~1 ns a vertex) */
        v_load_fields(wt, j->wstride, m, K < 4 ? K : 4, w);
        if (K > 4) v_load_fields(wt + 4, j->wstride, m, K - 4, w + 4);
    }
}

QB_INLINE void dqs_apply(const qb_skin_job *j, size_t v, size_t m, const int K, vf (*D)[8], const vf *w)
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
    vf p[3], o[3];
    ld_attr3(j->p, j->pstride, v, m, p);
    skin_transform(b, kq, p, tr, o);
    st_attr3(j->op, j->opstride, v, m, o, j->stream);
    if (j->nrm[0]) {
        ld_attr3(j->nrm, j->nstride, v, m, p);
        skin_rotate(b, kq, p, o);
        st_attr3(j->on, j->onstride, v, m, o, j->stream);
    }
}

QB_INLINE void dqs_block(const qb_skin_job *j, size_t v, size_t m, const int K, const uint32_t *off)
{
    vf D[8][8], w[8];
    if (K < 1 || K > 8) return; /* the API allows 1..8 */
    dqs_load(j, v, m, K, off, D, w);
    dqs_apply(j, v, m, K, D, w);
}

/* whole blocks from v to e (a multiple of QB_W apart), pipelined two blocks deep: the loads of
 * block i + 2 are issued before the maths of block i, three buffers in turn (one block deep,
 * 2.97 -> 2.90 ns a vertex AVX-512, 4.84 -> 4.42 AVX2, 9.95 -> 9.32 SSE4.1; a ring indexed
 * at run time instead of the unrolled turn was slower than one block deep). Every buffer is
 * loaded under the same condition as it is used, which gcc cannot see. */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
QB_INLINE void dqs_blocks(const qb_skin_job *j, size_t v, size_t e, const int K, const uint32_t *off)
{
    vf D0[8][8], w0[8], D1[8][8], w1[8], D2[8][8], w2[8];
    const size_t ob = QB_W * (size_t)K, nb = (e - v) / QB_W;
    if (K < 1 || K > 8 || v >= e) return;
#define DQS_LD(b, D, w) if ((b) < nb) dqs_load(j, v + (b) * QB_W, QB_W, K, off + (b) * ob, D, w)
#define DQS_AP(b, D, w) if ((b) < nb) dqs_apply(j, v + (b) * QB_W, QB_W, K, D, w)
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

/* Chunks of SKIN_CHUNK vertices: the palette offsets of a whole chunk first (v_rec_offsets),
 * then its whole blocks of QB_W vertices (blocks) and its last, partial one (block) */
#define SKIN_CHUNK 256
#define SKIN_LOOP(blocks, block, K, rstride)                                                          \
    do {                                                                                              \
        uint32_t off[SKIN_CHUNK * 8];                                                                 \
        const size_t is = j->jstride / sizeof(uint16_t);                                              \
        for (size_t c = v0; c < v1; c += SKIN_CHUNK) {                                                \
            const size_t ce = v1 - c < SKIN_CHUNK ? v1 : c + SKIN_CHUNK;                              \
            v_rec_offsets((const char *)j->jidx + c * j->jstride, is, 0, (unsigned)(j->joints - 1), K, \
                          rstride, ce - c, off);                                                      \
            const size_t v = c + (ce - c) / QB_W * QB_W;                                              \
            blocks(j, c, v, K, off);                                                                  \
            if (v < ce) block(j, v, ce - v, K, off + (v - c) * (size_t)(K));                          \
        }                                                                                             \
        if (j->stream) v_sfence();                                                                    \
    } while (0)

void QB_FN(anim_skin_lbs)(const qb_skin_job *j, size_t v0, size_t v1)
{
    switch (j->k) {
    case 1: SKIN_LOOP(lbs_blocks, lbs_block, 1, j->pal_stride); break;
    case 2: SKIN_LOOP(lbs_blocks, lbs_block, 2, j->pal_stride); break;
    case 4: SKIN_LOOP(lbs_blocks, lbs_block, 4, j->pal_stride); break;
    default: SKIN_LOOP(lbs_blocks, lbs_block, j->k, j->pal_stride); break;
    }
}

void QB_FN(anim_skin_dqs)(const qb_skin_job *j, size_t v0, size_t v1)
{
    switch (j->k) {
    case 1: SKIN_LOOP(dqs_blocks, dqs_block, 1, 8); break;
    case 2: SKIN_LOOP(dqs_blocks, dqs_block, 2, 8); break;
    case 4: SKIN_LOOP(dqs_blocks, dqs_block, 4, 8); break;
    default: SKIN_LOOP(dqs_blocks, dqs_block, j->k, 8); break;
    }
}
