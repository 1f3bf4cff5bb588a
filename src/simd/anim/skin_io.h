/*
 * The skinning kernels' shared parts (src/simd/anim/skin_lbs.c, skin_dqs.c), written once against
 * vec.h and compiled per ISA; lanes are vertices.
 *
 * A block of QB_W vertices finds its palette records through a table of offsets made for a
 * chunk of vertices at a time (v_rec_offsets: indices clamped to the last joint, so that no
 * input makes it read outside the palette; SKIN_LOOP below), and blends them lane by lane
 * (v_blend_records in the vec layer: each lane's record is summed in registers, then the
 * block is transposed into lane order once) instead of gathering every matrix entry. 1, 2 and
 * 4 influences are specialised (the influence loop is unrolled with a constant count); 3 and
 * 5..8 run the generic loop. SoA attributes (stride 4) use plain vector loads and stores;
 * interleaved (AoS) ones masked field loads and stores with an in-register transpose
 * (ld_attr3, st_attr3).
 *
 * The maths (src/simd/anim/skin.h) is shared with the OpenCL animation kernels.
 */
#ifndef QBATCH_SIMD_SKIN_IO_H
#define QBATCH_SIMD_SKIN_IO_H

#include <stdint.h>
#include <string.h>

#include "../../anim_jobs.h"
#include "skin.h"
#include "../vec.h"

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

/* A block's output positions o[0..2] and normals o[3..5]: one 6-float store a vertex where
 * the normal follows the position in one interleaved vertex (j->pn_out), else each apart */
QB_INLINE void st_pn(const qb_skin_job *j, size_t v, size_t m, const vf *o)
{
    if (j->pn_out == 2 && m == QB_W) {
        v_store_aos6((float *)AT(j->op[0], v, j->opstride), o);
    } else if (j->pn_out) {
        v_store_xyz2((float *)AT(j->op[0], v, j->opstride), j->opstride, m, o);
    } else {
        st_attr3(j->op, j->opstride, v, m, o, j->stream);
        st_attr3(j->on, j->onstride, v, m, o + 3, j->stream);
    }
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

#endif /* QBATCH_SIMD_SKIN_IO_H */
