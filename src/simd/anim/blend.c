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

/* the layer weight lw and w = lw x max(joint weight, 0) (or lw) of lanes [l, l + m) of `row`;
 * nojw, a constant: the caller knows that the layer has no joint weights */
QB_INLINE vf weights(const qb_blend_src *s, size_t row, size_t l, size_t m, vf *lw, const int crowd, const int nojw)
{
    *lw = crowd ? ldm(s->w, l, m) : v_set1(s->w[0]);
    if (nojw || !s->jw) return *lw;
    vf jw = crowd ? v_set1(s->jw[row]) : ldm(s->jw, l, m);
    return v_mul(*lw, v_max(jw, v_set1(0.0f)));
}

/* layer s at element e into acc (qb_blend_acc), each component loaded where it is used */
QB_INLINE void add_layer(const qb_blend_src *s, size_t e, size_t row, size_t lane, size_t m, qb_bxf *acc, vf *accw,
                         vm *any, const int first, const int crowd, const int TS, const int UNI)
{
    const vf zero = v_set1(0.0f);
    vf lw, w = weights(s, row, lane, m, &lw, crowd, UNI);
    const vm c = v_gt(lw, zero);
    const int mk = crowd == 1; /* lanes may skip the layer */
    vf q[4];
    QB_UNROLL for (int k = 0; k < 4; k++) q[k] = ldm(s->r[k], e, m);
    qb_blend_acc_rot(acc->r, q, w, c, first, mk);
    if (TS || s->t[0]) {
        QB_UNROLL for (int k = 0; k < 3; k++)
            acc->t[k] = qb_blend_acc_lin(acc->t[k], ldm(s->t[k], e, m), w, c, first, mk);
    } else {
        QB_UNROLL for (int k = 0; k < 3; k++) acc->t[k] = qb_blend_acc_lin(acc->t[k], zero, w, c, first, mk);
    }
    acc->s = qb_blend_acc_lin(acc->s, TS || s->s ? ldm(s->s, e, m) : v_set1(1.0f), w, c, first, mk);
    vf aw = first ? w : v_add(*accw, w);
    *accw = mk ? v_sel(c, aw, *accw) : aw;
    *any = first ? (mk ? c : v_eq(zero, zero)) : (mk ? v_mor(*any, c) : *any);
}

/* ots, a constant: the caller knows that out has translations and scales */
QB_INLINE void out_store(const qb_blend_job *j, size_t e, size_t m, const qb_bxf *o, const int ots)
{
    for (int k = 0; k < 4; k++) stm(j->out_r[k], e, m, o->r[k]);
    if (ots || j->out_t[0])
        for (int k = 0; k < 3; k++) stm(j->out_t[k], e, m, o->t[k]);
    if (ots || j->out_s) stm(j->out_s, e, m, o->s);
}

/*
 * One block: m lanes from element e, in row `row` from lane `lane`: every layer accumulated in
 * registers, then the rest pose's share, the normalisation, the additive layers and one store.
 * Blocks are independent of one another, so the core overlaps one block's chain (a dot, a flip
 * and an FMA a layer, then a square root and a division) with the next block's loads. The
 * constants: NL, the layer count (0: j->layers at run time), so that the layer loop unrolls;
 * ADD 0 where there are no additive layers, so that the sums stay in registers; TS 1 where
 * every layer has translations and scales, which the blocks then need not test for; crowd 0,
 * one character, whose layers all contribute in every lane (the API drops the others), 1, a
 * crowd, whose lanes may skip a layer (masks), 2, a crowd whose every lane has every layer (no
 * masks, the weights still per lane). rwu, for one character without joint weights whose
 * weights reach the threshold: 1 / accw, the same in every lane, made once (the bits of the
 * per-lane division). UNI, rwu's case known to the compiler with its kin: no joint weights, and
 * out has translations and scales, so that no block tests for them. An element's arithmetic is
 * the same whatever n, the lanes' position or the threads.
 */
QB_INLINE void blend_block(const qb_blend_job *j, size_t e, size_t row, size_t lane, size_t m, const int crowd,
                           const vf *rwu, const size_t NL, const int ADD, const int TS, const int UNI)
{
    const vf zero = v_set1(0.0f), thr = v_set1(j->threshold);
    qb_bxf acc = {{zero, zero, zero, zero}, {zero, zero, zero}, zero}, x;
    vf accw = zero;
    vm any = v_gt(zero, zero);
    const size_t nl = NL ? NL : j->layers;
    if (nl) /* the first layer: acc is still zero (lanes a crowd's layer skips keep it) */
        add_layer(&j->src[0], e, row, lane, m, &acc, &accw, &any, 1, crowd, TS, UNI);
    for (size_t k = 1; k < nl; k++) add_layer(&j->src[k], e, row, lane, m, &acc, &accw, &any, 0, crowd, TS, UNI);
    qb_bxf out;
    if (UNI || rwu) { /* every lane has the layers' weights and no rest pose */
        const vf rn = v_div(v_set1(1.0f), v_sqrt(v_dot4(acc.r, acc.r)));
        QB_UNROLL for (int k = 0; k < 4; k++) out.r[k] = v_mul(acc.r[k], rn);
        QB_UNROLL for (int k = 0; k < 3; k++) out.t[k] = v_mul(acc.t[k], *rwu);
        out.s = v_mul(acc.s, *rwu);
    } else if (qb_blend_rest_unneeded(accw, thr, any)) { /* the common case: the rest pose is not read */
        out = qb_blend_finish(acc, accw, NULL, thr, any, 0);
    } else { /* also no layer at all: the rest pose, exactly (any is false in every lane) */
        qb_bxf rest;
        load_src(&j->rest, crowd ? row : lane, m, crowd, &rest);
        out = qb_blend_finish(acc, accw, &rest, thr, any, 1);
    }
    for (size_t k = j->layers; ADD && k < j->layers + j->additive; k++) {
        const qb_blend_src *s = &j->src[k];
        if (!crowd && (s->w[0] == 0 || s->w[0] != s->w[0])) continue;
        vf lw, w = weights(s, row, lane, m, &lw, crowd, 0);
        const vm neg = v_lt(lw, zero), c = v_mor(neg, v_gt(lw, zero));
        w = v_sel(neg, v_xor(w, v_signmask()), w); /* |lw| x max(joint weight, 0) */
        load_src(s, e, m, 0, &x);
        if (crowd) qb_blend_add_s(&out, &x, w, neg, c, 0);
        else if (s->w[0] > 0) qb_blend_add_s(&out, &x, w, neg, c, 1);
        else qb_blend_add_s(&out, &x, w, neg, c, -1);
    }
    out_store(j, e, m, &out, UNI);
}

/*
 * The rows [r0, r1) x lanes [l0, l1) of one form (blend_block's constants), each form its own
 * function so that each call sets up only what its blocks use. uniform: rwu's case (one
 * character); the tail takes the general form.
 */
#define QB_BLEND_FORM(NAME, CROWD, NL, ADD, TS, UNI)                                                        \
    static __attribute__((noinline)) void NAME(const qb_blend_job *j, int uniform, size_t r0, size_t r1,    \
                                               size_t l0, size_t l1)                                        \
    {                                                                                                       \
        const size_t N = j->stride, lf = l0 + (l1 - l0) / QB_W * QB_W; /* full blocks below lf */          \
        const vf rwv = v_div(v_set1(1.0f), v_set1(j->wsum)), *rw = !(CROWD) && (UNI || uniform) ? &rwv : NULL; \
        for (size_t r = r0; r < r1; r++) {                                                                  \
            for (size_t l = l0; l < lf; l += QB_W) blend_block(j, r * N + l, r, l, QB_W, CROWD, rw, NL, ADD, TS, UNI); \
            if (lf < l1) blend_block(j, r * N + lf, r, lf, l1 - lf, CROWD, rw, 0, 1, 0, 0);                \
        }                                                                                                   \
    }
/*
 * The uniform form (UNI) a component at a time where no input array lies inside the hull of
 * out's (j->apart): a pass for the rotations, then one for the translations and scales, each
 * with its arrays' pointers in registers rather than reloaded in every block, and the
 * rotations' chain (dots, flip, square root, division) in a loop short enough that the core
 * keeps several blocks of it in flight. The operations, and so the bits, are blend_block's.
 */
/* additive layer k (one character, no joint weights) into o at lane l, where its weight is not 0:
 * blend_block's step; a caller passes only the components it keeps, the rest are dead */
QB_INLINE void split_add(const qb_blend_job *j, size_t k, size_t l, qb_bxf *o, const int rot)
{
    const qb_blend_src *s = &j->src[j->layers + k];
    const float a = s->w[0];
    if (a == 0 || a != a) return;
    const vf zero = v_set1(0.0f), lw = v_set1(a);
    const vm neg = v_lt(lw, zero), c = v_mor(neg, v_gt(lw, zero));
    const vf w = v_sel(neg, v_xor(lw, v_signmask()), lw);
    qb_bxf x;
    QB_UNROLL for (int q = 0; q < 4; q++) x.r[q] = rot ? v_load(s->r[q] + l) : zero;
    QB_UNROLL for (int q = 0; q < 3; q++) x.t[q] = rot ? zero : v_load(s->t[q] + l);
    x.s = rot ? zero : v_load(s->s + l);
    if (a > 0) qb_blend_add_s(o, &x, w, neg, c, 1);
    else qb_blend_add_s(o, &x, w, neg, c, -1);
}

QB_INLINE void uni_split(const qb_blend_job *j, const size_t NL, const int ADD, size_t l0, size_t l1)
{
    const size_t lf = l0 + (l1 - l0) / QB_W * QB_W;
    const vf zero = v_set1(0.0f), one = v_set1(1.0f), rwu = v_div(one, v_set1(j->wsum));
    vf w[4];
    QB_UNROLL for (size_t k = 0; k < NL; k++) w[k] = v_set1(j->src[k].w[0]);
    {
        const float *r[4][4];
        QB_UNROLL for (size_t k = 0; k < NL; k++) QB_UNROLL for (int c = 0; c < 4; c++) r[k][c] = j->src[k].r[c];
        float *o[4] = {j->out_r[0], j->out_r[1], j->out_r[2], j->out_r[3]};
        /* four layers: the first two's sum parked in out (exact: a float stored and loaded),
         * so that each pass holds 12 pointers rather than 20 */
        const size_t NH = NL == 4 ? 2 : NL;
        if (NL == 4)
            for (size_t l = l0; l < lf; l += QB_W) {
                vf acc[4], q[4];
                QB_UNROLL for (int c = 0; c < 4; c++) q[c] = v_load(r[0][c] + l);
                qb_blend_acc_rot(acc, q, w[0], v_eq(zero, zero), 1, 0);
                QB_UNROLL for (int c = 0; c < 4; c++) q[c] = v_load(r[1][c] + l);
                qb_blend_acc_rot(acc, q, w[1], v_eq(zero, zero), 0, 0);
                QB_UNROLL for (int c = 0; c < 4; c++) v_store(o[c] + l, acc[c]);
            }
        for (size_t l = l0; l < lf; l += QB_W) {
            vf acc[4], q[4];
            if (NL == 4) {
                QB_UNROLL for (int c = 0; c < 4; c++) acc[c] = v_load(o[c] + l);
            } else {
                QB_UNROLL for (int c = 0; c < 4; c++) q[c] = v_load(r[0][c] + l);
                qb_blend_acc_rot(acc, q, w[0], v_eq(zero, zero), 1, 0);
            }
            QB_UNROLL for (size_t k = NL == 4 ? NH : 1; k < NL; k++) {
                QB_UNROLL for (int c = 0; c < 4; c++) q[c] = v_load(r[k][c] + l);
                qb_blend_acc_rot(acc, q, w[k], v_eq(zero, zero), 0, 0);
            }
            const vf rn = v_div(one, v_sqrt(v_dot4(acc, acc)));
            if (!ADD) {
                QB_UNROLL for (int c = 0; c < 4; c++) v_store(o[c] + l, v_mul(acc[c], rn));
                continue;
            }
            qb_bxf ob = {{v_mul(acc[0], rn), v_mul(acc[1], rn), v_mul(acc[2], rn), v_mul(acc[3], rn)},
                         {zero, zero, zero}, zero};
            for (size_t k = 0; k < j->additive; k++) split_add(j, k, l, &ob, 1);
            QB_UNROLL for (int c = 0; c < 4; c++) v_store(o[c] + l, ob.r[c]);
        }
    }
    {
        const float *x[4][4];
        QB_UNROLL for (size_t k = 0; k < NL; k++) {
            QB_UNROLL for (int c = 0; c < 3; c++) x[k][c] = j->src[k].t[c];
            x[k][3] = j->src[k].s;
        }
        float *o[4] = {j->out_t[0], j->out_t[1], j->out_t[2], j->out_s};
        for (size_t l = l0; !ADD && l < lf; l += QB_W)
            QB_UNROLL for (int c = 0; c < 4; c++) {
                vf a = qb_blend_acc_lin(zero, v_load(x[0][c] + l), w[0], v_eq(zero, zero), 1, 0);
                QB_UNROLL for (size_t k = 1; k < NL; k++)
                    a = qb_blend_acc_lin(a, v_load(x[k][c] + l), w[k], v_eq(zero, zero), 0, 0);
                v_store(o[c] + l, v_mul(a, rwu));
            }
        for (size_t l = l0; ADD && l < lf; l += QB_W) {
            vf ts[4];
            QB_UNROLL for (int c = 0; c < 4; c++) {
                vf a = qb_blend_acc_lin(zero, v_load(x[0][c] + l), w[0], v_eq(zero, zero), 1, 0);
                QB_UNROLL for (size_t k = 1; k < NL; k++)
                    a = qb_blend_acc_lin(a, v_load(x[k][c] + l), w[k], v_eq(zero, zero), 0, 0);
                ts[c] = v_mul(a, rwu);
            }
            {
                qb_bxf ob = {{zero, zero, zero, zero}, {ts[0], ts[1], ts[2]}, ts[3]};
                for (size_t k = 0; k < j->additive; k++) split_add(j, k, l, &ob, 0);
                ts[0] = ob.t[0], ts[1] = ob.t[1], ts[2] = ob.t[2], ts[3] = ob.s;
            }
            QB_UNROLL for (int c = 0; c < 4; c++) v_store(o[c] + l, ts[c]);
        }
    }
    if (lf < l1) blend_block(j, lf, 0, lf, l1 - lf, 0, &rwu, 0, 1, 0, 0);
}

#define QB_SPLIT_FORM(NAME, NL, ADD)                                                                          \
    static __attribute__((noinline)) void NAME(const qb_blend_job *j, int uniform, size_t r0, size_t r1,     \
                                               size_t l0, size_t l1)                                         \
    {                                                                                                        \
        (void)uniform, (void)r0, (void)r1;                                                                   \
        uni_split(j, NL, ADD, l0, l1);                                                                       \
    }
QB_SPLIT_FORM(one_nl2_split, 2, 0)
QB_SPLIT_FORM(one_nl4_split, 4, 0)
QB_SPLIT_FORM(one_nl2_split_add, 2, 1)
QB_SPLIT_FORM(one_nl4_split_add, 4, 1)
#undef QB_SPLIT_FORM

QB_BLEND_FORM(one_nl2, 0, 2, 0, 0, 0)
QB_BLEND_FORM(one_nl4, 0, 4, 0, 0, 0)
QB_BLEND_FORM(one_nl2_ts, 0, 2, 0, 1, 0)
QB_BLEND_FORM(one_nl4_ts, 0, 4, 0, 1, 0)
QB_BLEND_FORM(one_nl2_uni, 0, 2, 0, 1, 1)
QB_BLEND_FORM(one_nl4_uni, 0, 4, 0, 1, 1)
QB_BLEND_FORM(one_any, 0, 0, 1, 0, 0)
QB_BLEND_FORM(crowd_nl2, 1, 2, 0, 0, 0)
QB_BLEND_FORM(crowd_nl4, 1, 4, 0, 0, 0)
QB_BLEND_FORM(crowd_nl2_ts, 1, 2, 0, 1, 0)
QB_BLEND_FORM(crowd_nl4_ts, 1, 4, 0, 1, 0)
QB_BLEND_FORM(crowd_any, 1, 0, 1, 0, 0)
QB_BLEND_FORM(full_nl2_ts, 2, 2, 0, 1, 0)
QB_BLEND_FORM(full_nl4_ts, 2, 4, 0, 1, 0)
#undef QB_BLEND_FORM

/* every layer's weight > 0 in lanes [l0, l1) of a crowd */
static __attribute__((noinline)) int all_positive(const qb_blend_job *j, size_t l0, size_t l1)
{
    int full = 1;
    for (size_t k = 0; k < j->layers; k++)
        for (size_t l = l0; l < l1; l++) full &= j->src[k].w[l] > 0;
    return full;
}

typedef void form_fn(const qb_blend_job *, int, size_t, size_t, size_t, size_t);

/* a crowd's form: full, one of the unmasked form's shapes whose every layer has weight > 0 in
 * each of these lanes, so no lane skips one (the masks' selects would keep every sum); the
 * weights are read only for those shapes */
static __attribute__((noinline)) void crowd_blend(const qb_blend_job *j, size_t r0, size_t r1, size_t l0, size_t l1)
{
    static form_fn *const crowd[] = {crowd_nl2, crowd_nl4, crowd_nl2_ts, crowd_nl4_ts};
    const size_t nl = j->layers;
    const int ts = j->ts, shape = !j->additive && (nl == 2 || nl == 4);
    form_fn *f;
    if (shape && ts && all_positive(j, l0, l1)) f = nl == 2 ? full_nl2_ts : full_nl4_ts;
    else if (!shape) f = crowd_any;
    else f = crowd[nl / 4 + 2 * ts];
    f(j, j->uniform, r0, r1, l0, l1);
}

void QB_FN(anim_blend)(const qb_blend_job *j, size_t r0, size_t r1, size_t l0, size_t l1)
{
    if (j->crowd) {
        crowd_blend(j, r0, r1, l0, l1);
        return;
    }
    /* one character: the forms by layer count (unrolled for 2 and 4), ts and uni, uniform
     * weights (rwu) with every layer's translations and scales, and out's */
    static form_fn *const one[] = {one_nl2, one_nl4, one_nl2_ts, one_nl4_ts, one_nl2_uni, one_nl4_uni};
    const size_t nl = j->layers;
    const int ts = j->ts, uni = j->uniform && ts && j->out_t[0] && j->out_s, shape = nl == 2 || nl == 4;
    /* additive layers without joint weights, with translations and scales, go with the uniform
     * split (split_add) */
    int add_ok = uni && j->apart;
    for (size_t k = 0; add_ok && k < j->additive; k++) {
        const qb_blend_src *s = &j->src[nl + k];
        add_ok = !s->jw && s->t[0] && s->s;
    }
    form_fn *f;
    if (add_ok && shape)
        f = j->additive ? (nl == 2 ? one_nl2_split_add : one_nl4_split_add) : (nl == 2 ? one_nl2_split : one_nl4_split);
    else if (j->additive || !shape) f = one_any;
    else f = one[nl / 4 + 2 * ts + 2 * uni];
    f(j, j->uniform, r0, r1, l0, l1);
}

int QB_FN(anim_blend_take)(const qb_blend_args *a, qb_blend_job *jb, qb_blend_src *src)
{
    return qb_blend_take_lanes(a, jb, src);
}
