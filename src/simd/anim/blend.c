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

/* the layer weight lw and w = lw x max(joint weight, 0) (or lw) of lanes [l, l + m) of `row` */
QB_INLINE vf weights(const qb_blend_job *j, const qb_blend_src *s, size_t row, size_t l, size_t m, vf *lw)
{
    *lw = j->crowd ? ldm(s->w, l, m) : v_set1(s->w[0]);
    if (!s->jw) return *lw;
    vf jw = j->crowd ? v_set1(s->jw[row]) : ldm(s->jw, l, m);
    return v_mul(*lw, v_max(jw, v_set1(0.0f)));
}

/*
 * The job runs in chunks of BLEND_CHUNK lanes, one pass a layer over the chunk, the running
 * sums in a scratch of the chunk's size (L1-resident): a block's whole blend is one long chain
 * (each layer's dot with the sum, the flip, then the normalisation's square root and
 * division), too long for the core to overlap with the next block's, while a pass's blocks
 * are independent of one another. crowd is a constant at each call: one character's layers
 * contribute in every lane or are skipped whole, so its accumulation needs no masks. An
 * element's arithmetic is the same whatever the chunking, n or the lanes' position.
 */
#define BLEND_CHUNK 128
enum { SR = 0, ST = 4, SS = 7, SW = 8, S_ROWS = 9 }; /* the scratch: rotation, translation, scale, weight */

QB_INLINE qb_bxf sc_load(float (*sc)[BLEND_CHUNK], size_t o)
{
    qb_bxf x;
    QB_UNROLL for (int k = 0; k < 4; k++) x.r[k] = v_load(&sc[SR + k][o]);
    QB_UNROLL for (int k = 0; k < 3; k++) x.t[k] = v_load(&sc[ST + k][o]);
    x.s = v_load(&sc[SS][o]);
    return x;
}

QB_INLINE void sc_store(float (*sc)[BLEND_CHUNK], size_t o, const qb_bxf *x)
{
    QB_UNROLL for (int k = 0; k < 4; k++) v_store(&sc[SR + k][o], x->r[k]);
    QB_UNROLL for (int k = 0; k < 3; k++) v_store(&sc[ST + k][o], x->t[k]);
    v_store(&sc[SS][o], x->s);
}

QB_INLINE void out_store(const qb_blend_job *j, size_t e, size_t m, const qb_bxf *o)
{
    for (int k = 0; k < 4; k++) stm(j->out_r[k], e, m, o->r[k]);
    if (j->out_t[0])
        for (int k = 0; k < 3; k++) stm(j->out_t[k], e, m, o->t[k]);
    if (j->out_s) stm(j->out_s, e, m, o->s);
}

/* elements [e0, e0 + n), n <= BLEND_CHUNK, block v (lanes [v QB_W, v QB_W + QB_W) of the
 * chunk) in row vrow[v] at lane vlane[v]: one row's lanes, or a crowd's whole rows */
QB_INLINE void blend_chunk(const qb_blend_job *j, size_t e0, const size_t *vrow, const size_t *vlane, size_t n,
                           const int crowd)
{
    _Alignas(64) float sc[S_ROWS][BLEND_CHUNK];
    const vf zero = v_set1(0.0f);
    int first = 1; /* the scratch holds nothing until a layer has run */
    for (size_t k = 0; k < j->layers; k++) {
        const qb_blend_src *s = &j->src[k];
        if (!crowd && !(s->w[0] > 0)) continue; /* skipped in every lane */
        for (size_t o = 0; o < n; o += QB_W) {
            const size_t m = n - o < QB_W ? n - o : QB_W;
            vf lw, w = weights(j, s, vrow[o / QB_W], vlane[o / QB_W], m, &lw);
            qb_bxf x, acc = {{zero, zero, zero, zero}, {zero, zero, zero}, zero};
            load_src(s, e0 + o, m, 0, &x);
            vf accw = zero;
            if (first) { /* lanes a crowd's layer skips keep the zeros */
                qb_blend_acc(&acc, &accw, &x, w, v_gt(lw, zero), 1, crowd);
            } else {
                acc = sc_load(sc, o), accw = v_load(&sc[SW][o]);
                qb_blend_acc(&acc, &accw, &x, w, v_gt(lw, zero), 0, crowd);
            }
            sc_store(sc, o, &acc);
            v_store(&sc[SW][o], accw);
        }
        first = 0;
    }
    if (first) /* no layer at all: the rest pose, exactly (any is false in every lane) */
        for (size_t r = 0; r < S_ROWS; r++)
            for (size_t o = 0; o < n; o += QB_W) v_store(&sc[r][o], zero);
    const size_t na = j->additive;
    for (size_t o = 0; o < n; o += QB_W) {
        const size_t m = n - o < QB_W ? n - o : QB_W;
        vm any = v_gt(zero, zero);
        if (crowd) {
            for (size_t k = 0; k < j->layers; k++) any = v_mor(any, v_gt(ldm(j->src[k].w, vlane[o / QB_W], m), zero));
        } else if (!first) {
            any = v_eq(zero, zero);
        }
        const vf accw = v_load(&sc[SW][o]), thr = v_set1(j->threshold);
        qb_bxf out;
        if (qb_blend_rest_unneeded(accw, thr, any)) { /* the common case: the rest pose is not read */
            out = qb_blend_finish(sc_load(sc, o), accw, NULL, thr, any, 0);
        } else {
            qb_bxf rest;
            if (crowd) load_src(&j->rest, vrow[o / QB_W], m, 1, &rest);
            else load_src(&j->rest, vlane[o / QB_W], m, 0, &rest);
            out = qb_blend_finish(sc_load(sc, o), accw, &rest, thr, any, 1);
        }
        if (na) sc_store(sc, o, &out);
        else out_store(j, e0 + o, m, &out);
    }
    for (size_t k = j->layers; k < j->layers + na; k++) {
        const qb_blend_src *s = &j->src[k];
        const int last = k + 1 == j->layers + na;
        const int skip = !crowd && (s->w[0] == 0 || s->w[0] != s->w[0]);
        if (skip && !last) continue;
        for (size_t o = 0; o < n; o += QB_W) {
            const size_t m = n - o < QB_W ? n - o : QB_W;
            qb_bxf out = sc_load(sc, o), x;
            if (!skip) {
                vf lw, w = weights(j, s, vrow[o / QB_W], vlane[o / QB_W], m, &lw);
                vm neg = v_lt(lw, zero), c = v_mor(neg, v_gt(lw, zero));
                w = v_sel(neg, v_xor(w, v_signmask()), w); /* |lw| x max(joint weight, 0) */
                load_src(s, e0 + o, m, 0, &x);
                qb_blend_add(&out, &x, w, neg, c);
            }
            if (last) out_store(j, e0 + o, m, &out);
            else sc_store(sc, o, &out);
        }
    }
}

/* A crowd of fewer instances than a chunk, whole rows a call and the row a multiple of the
 * vector width, runs several rows a chunk, every block still within one row; otherwise a
 * chunk is part of one row. */
void QB_FN(anim_blend)(const qb_blend_job *j, size_t r0, size_t r1, size_t l0, size_t l1)
{
    size_t vrow[BLEND_CHUNK / QB_W], vlane[BLEND_CHUNK / QB_W];
    const size_t N = j->stride;
    if (j->crowd && l0 == 0 && l1 == N && N % QB_W == 0 && N < BLEND_CHUNK) {
        const size_t per = BLEND_CHUNK / N;
        for (size_t r = r0; r < r1; r += per) {
            const size_t n = (r1 - r < per ? r1 - r : per) * N;
            for (size_t v = 0; v < n / QB_W; v++) vrow[v] = r + v * QB_W / N, vlane[v] = v * QB_W % N;
            blend_chunk(j, r * N, vrow, vlane, n, 1);
        }
        return;
    }
    for (size_t r = r0; r < r1; r++)
        for (size_t l = l0; l < l1; l += BLEND_CHUNK) {
            const size_t n = l1 - l < BLEND_CHUNK ? l1 - l : BLEND_CHUNK;
            for (size_t v = 0; v < (n + QB_W - 1) / QB_W; v++) vrow[v] = r, vlane[v] = l + v * QB_W;
            if (j->crowd) blend_chunk(j, r * N + l, vrow, vlane, n, 1);
            else blend_chunk(j, r * N + l, vrow, vlane, n, 0);
        }
}
