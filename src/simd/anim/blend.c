/*
 * SIMD pose blending, compiled per ISA: lanes are the joints of one character or the
 * instances of a crowd (src/anim_jobs.h's qb_blend_job), the maths src/simd/anim/blend.h,
 * shared with the OpenCL kernel. A layer's weight is broadcast (one character) or loaded per
 * lane (a crowd), its joint weights loaded per lane or broadcast: the same operations either
 * way, so a crowd's instance has the bits of the one-character call.
 */
#include "../../anim_jobs.h"
#include "blend.h"
#include "../vec.h"

QB_INLINE vf ldm(const float *p, size_t e, size_t m) { return m == QB_W ? v_load(p + e) : v_load_n(p + e, m); }
QB_INLINE void stm(float *p, size_t e, size_t m, vf a)
{
    if (m == QB_W) v_store(p + e, a);
    else v_store_n(p + e, a, m);
}

/* a source's pose at element e (m lanes), or broadcast element e when bc */
QB_INLINE void load_src(const qb_blend_src *s, size_t e, size_t m, int bc, qb_bxf *x)
{
    QB_UNROLL for (int k = 0; k < 4; k++) x->r[k] = bc ? v_set1(s->r[k][e]) : ldm(s->r[k], e, m);
    if (s->t[0]) {
        QB_UNROLL for (int k = 0; k < 3; k++) x->t[k] = bc ? v_set1(s->t[k][e]) : ldm(s->t[k], e, m);
    } else {
        x->t[0] = x->t[1] = x->t[2] = v_set1(0.0f);
    }
    x->s = s->s ? (bc ? v_set1(s->s[e]) : ldm(s->s, e, m)) : v_set1(1.0f);
}

/* the layer weight lw and w = lw x max(joint weight, 0) (or lw) of lanes [l, l + m) */
QB_INLINE vf weights(const qb_blend_job *j, const qb_blend_src *s, size_t row, size_t l, size_t m, vf *lw)
{
    *lw = j->crowd ? ldm(s->w, l, m) : v_set1(s->w[0]);
    if (!s->jw) return *lw;
    vf jw = j->crowd ? v_set1(s->jw[row]) : ldm(s->jw, l, m);
    return v_mul(*lw, v_max(jw, v_set1(0.0f)));
}

/*
 * U blocks side by side (lanes [l, l + U m)): each block's result is one long chain (the
 * dots, the flip, the square root and division of the normalisation), so a block alone leaves
 * the core waiting; U of them interleaved give it independent work. crowd and U are constants
 * at each call: one character's layers contribute in every lane or are skipped whole, so its
 * accumulation needs no masks. Each block's arithmetic is the same whatever U.
 */
QB_INLINE void blend_blocks(const qb_blend_job *j, size_t row, size_t l, size_t m, const int crowd, const int U)
{
    const size_t e = row * j->stride + l;
    const vf zero = v_set1(0.0f);
    const qb_bxf z = {{zero, zero, zero, zero}, {zero, zero, zero}, zero};
    qb_bxf acc[2] = {z, z}, x[2];
    vf accw[2] = {zero, zero};
    vm any[2] = {v_gt(zero, zero), v_gt(zero, zero)};
    int first = 1; /* acc is zero in every lane until a layer has run */
    for (size_t k = 0; k < j->layers; k++) {
        const qb_blend_src *s = &j->src[k];
        if (!crowd && !(s->w[0] > 0)) continue; /* skipped in every lane */
        vm c[2];
        vf lw, w[2];
        QB_UNROLL for (int u = 0; u < U; u++) {
            w[u] = weights(j, s, row, l + (size_t)u * m, m, &lw);
            c[u] = v_gt(lw, zero);
            load_src(s, e + (size_t)u * m, m, 0, &x[u]);
        }
        QB_UNROLL for (int u = 0; u < U; u++) {
            if (first) qb_blend_acc(&acc[u], &accw[u], &x[u], w[u], c[u], 1, crowd);
            else qb_blend_acc(&acc[u], &accw[u], &x[u], w[u], c[u], 0, crowd);
            any[u] = v_mor(any[u], c[u]);
        }
        first = 0;
    }
    qb_bxf o[2];
    QB_UNROLL for (int u = 0; u < U; u++) {
        qb_bxf rest;
        if (crowd) load_src(&j->rest, row, m, 1, &rest);
        else load_src(&j->rest, l + (size_t)u * m, m, 0, &rest);
        o[u] = qb_blend_finish(acc[u], accw[u], &rest, v_set1(j->threshold), any[u]);
    }
    for (size_t k = j->layers; k < j->layers + j->additive; k++) {
        const qb_blend_src *s = &j->src[k];
        if (!crowd && (s->w[0] == 0 || s->w[0] != s->w[0])) continue;
        QB_UNROLL for (int u = 0; u < U; u++) {
            vf lw, w = weights(j, s, row, l + (size_t)u * m, m, &lw);
            vm neg = v_lt(lw, zero), c = v_mor(neg, v_gt(lw, zero));
            w = v_sel(neg, v_xor(w, v_signmask()), w); /* |lw| x max(joint weight, 0) */
            load_src(s, e + (size_t)u * m, m, 0, &x[u]);
            qb_blend_add(&o[u], &x[u], w, neg, c);
        }
    }
    QB_UNROLL for (int u = 0; u < U; u++) {
        const size_t eu = e + (size_t)u * m;
        for (int k = 0; k < 4; k++) stm(j->out_r[k], eu, m, o[u].r[k]);
        if (j->out_t[0])
            for (int k = 0; k < 3; k++) stm(j->out_t[k], eu, m, o[u].t[k]);
        if (j->out_s) stm(j->out_s, eu, m, o[u].s);
    }
}

void QB_FN(anim_blend)(const qb_blend_job *j, size_t row, size_t l0, size_t l1)
{
    size_t l = l0;
    if (j->crowd) {
        for (; l + 2 * QB_W <= l1; l += 2 * QB_W) blend_blocks(j, row, l, QB_W, 1, 2);
        for (; l + QB_W <= l1; l += QB_W) blend_blocks(j, row, l, QB_W, 1, 1);
        if (l < l1) blend_blocks(j, row, l, l1 - l, 1, 1);
    } else {
        for (; l + 2 * QB_W <= l1; l += 2 * QB_W) blend_blocks(j, row, l, QB_W, 0, 2);
        for (; l + QB_W <= l1; l += QB_W) blend_blocks(j, row, l, QB_W, 0, 1);
        if (l < l1) blend_blocks(j, row, l, l1 - l, 0, 1);
    }
}
