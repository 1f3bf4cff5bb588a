/*
 * Linear blend skinning, written once against vec.h and compiled per ISA (src/meson.build
 * builds this file without gcc's pre-allocation instruction scheduler: see there). The shared
 * parts, block loop and attribute loads and stores are in skin_io.h.
 */
#include "skin_io.h"

QB_INLINE void lbs_block_(const qb_skin_job *j, size_t v, size_t m, const int K, const uint32_t *off, const int pn)
{
    vf M[12];
    if (K < 1 || K > 8) return; /* the API allows 1..8 */
    if (j->prefetch) skin_prefetch(j, v);
    /* palette offsets from the chunk's table, weights straight from the vertex stream */
    v_blend_records(j->palette, off, (size_t)K, AT(j->w, v, j->wstride), j->wstride / sizeof(float), K, 12, m, M);
    vf p[6], o[6];
    if (pn && m == QB_W) { /* 24-byte position + normal vertices, a whole block */
        v_load_aos6(AT(j->p[0], v, j->pstride), p);
        skin_lbs_apply(M, p, 1, o);
        skin_lbs_apply(M, p + 3, 0, o + 3);
        st_pn(j, v, m, o);
    } else if (j->nrm[0]) {
        ld_attr3(j->p, j->pstride, v, m, p);
        skin_lbs_apply(M, p, 1, o);
        ld_attr3(j->nrm, j->nstride, v, m, p + 3);
        skin_lbs_apply(M, p + 3, 0, o + 3);
        st_pn(j, v, m, o);
    } else {
        ld_attr3(j->p, j->pstride, v, m, p);
        skin_lbs_apply(M, p, 1, o);
        st_attr3(j->op, j->opstride, v, m, o, j->stream);
    }
}

QB_INLINE void lbs_block(const qb_skin_job *j, size_t v, size_t m, const int K, const uint32_t *off)
{
    lbs_block_(j, v, m, K, off, 0);
}

/* whole blocks from v to e (a multiple of QB_W apart): one after the other (LBS is bound by
 * its loads, so running the next block's beside this one's maths, as skin_dqs.c does, only
 * adds registers to spill; docs/skinning.md); 24-byte position + normal vertices (j->pn_in)
 * in a loop of their own, so that the other layouts' blocks keep their code */
QB_INLINE void lbs_blocks(const qb_skin_job *j, size_t v, size_t e, const int K, const uint32_t *off)
{
    if (j->pn_in && j->nrm[0])
        for (; v < e; v += QB_W, off += QB_W * (size_t)K) lbs_block_(j, v, QB_W, K, off, 1);
    else
        for (; v < e; v += QB_W, off += QB_W * (size_t)K) lbs_block_(j, v, QB_W, K, off, 0);
}

void QB_FN(anim_skin_lbs)(const qb_skin_job *j, size_t v0, size_t v1)
{
    switch (j->k) {
    case 1: SKIN_LOOP(lbs_blocks, lbs_block, 1, j->pal_stride); break;
    case 2: SKIN_LOOP(lbs_blocks, lbs_block, 2, j->pal_stride); break;
    case 4: SKIN_LOOP(lbs_blocks, lbs_block, 4, j->pal_stride); break;
    default: SKIN_LOOP(lbs_blocks, lbs_block, j->k, j->pal_stride); break;
    }
}
