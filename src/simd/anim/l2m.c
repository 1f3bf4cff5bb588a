/*
 * SIMD local-to-model, compiled per ISA. model[j] = model[parent] local[j] with
 *   q = qp ql (Hamilton), t = tp + sp R(qp) tl, s = sp sl,
 * R(q) v = v + w u + q_v x u, u = 2 q_v x v (docs/maths.md, as src/simd/rotate.c).
 * Batched (a crowd, element (j, i) at j * stride + i): lanes are instances, so every load and
 * store is contiguous and the joint loop carries the parent dependency; its link maths
 * (src/simd/anim/l2m.h) is shared with the OpenCL kernel. A single instance runs a joint at a time
 * in 4-lane registers (l2m_single_x4 below).
 */
#include "../../anim_jobs.h"
#include "l2m.h"
#include "../vec.h"

QB_INLINE vf ldm(const float *p, size_t e, size_t m) { return m == QB_W ? v_load(p + e) : v_load_n(p + e, m); }
QB_INLINE void stm(float *p, size_t e, size_t m, vf a)
{
    if (m == QB_W) v_store(p + e, a);
    else v_store_n(p + e, a, m);
}

/* instances [i, i + m) of every joint, m <= QB_W */
QB_INLINE void l2m_block(const qb_l2m_job *jb, size_t i, size_t m)
{
    vf one = v_set1(1.0f);
    for (size_t j = 0; j < jb->joints; j++) {
        size_t e = j * jb->stride + i;
        int p = jb->parents[j];
        xf l;
        for (int k = 0; k < 4; k++) l.r[k] = ldm(jb->lr[k], e, m);
        for (int k = 0; k < 3; k++) l.t[k] = ldm(jb->lt[k], e, m);
        l.s = jb->ls ? ldm(jb->ls, e, m) : one;
        xf o = l;
        if (p >= 0) {
            size_t pe = (size_t)p * jb->stride + i;
            xf pa;
            for (int k = 0; k < 4; k++) pa.r[k] = ldm(jb->mr[k], pe, m);
            for (int k = 0; k < 3; k++) pa.t[k] = ldm(jb->mt[k], pe, m);
            pa.s = jb->ms ? ldm(jb->ms, pe, m) : one;
            o = compose(pa, l);
        }
        for (int k = 0; k < 4; k++) stm(jb->mr[k], e, m, o.r[k]);
        for (int k = 0; k < 3; k++) stm(jb->mt[k], e, m, o.t[k]);
        if (jb->ms) stm(jb->ms, e, m, o.s);
    }
}

/*
 * One instance, a joint's quaternion and translation each in one 4-lane register (x86's
 * 128-bit registers, which every ISA here has): the serial chain of parents leaves no lanes
 * to fill across joints, and the scalar form of the same maths was bound by its ~31
 * multiplies and FMAs a joint on two FMA pipes; this one needs 11, the rest are shuffles on
 * other pipes (docs/skinning.md). The pose goes through 4-float
 * records (the layer's AoS stores: rotation; translation and scale), a chunk of joints at a
 * time; a parent in an earlier chunk is read back from the model arrays.
 *   p (x) l = pw l + px (lw, -lz, ly, -lx) + py (lz, lw, -lx, -ly) + pz (-ly, lx, lw, -lz),
 * the signed shuffles of l made before the parent is known (off the serial chain), summed as
 * two pairs so the chain is a multiply, an FMA and an add; a x b = (a b.yzx - a.yzx b).yzx.
 */
#define QB_L2M_X4_CHUNK 256
#if defined(QB_ISA_SSE41)
#define X4_FMA(a, b, c) _mm_add_ps(_mm_mul_ps(a, b), c)
#define X4_FMS(a, b, c) _mm_sub_ps(_mm_mul_ps(a, b), c)
#else
#define X4_FMA(a, b, c) _mm_fmadd_ps(a, b, c)
#define X4_FMS(a, b, c) _mm_fmsub_ps(a, b, c)
#endif
#define X4_SH(a, i) _mm_shuffle_ps(a, a, i)
#define X4_YZX _MM_SHUFFLE(3, 0, 2, 1)

QB_INLINE __m128 x4_cross(__m128 a, __m128 a_yzx, __m128 b) /* lane 3: 0 for finite inputs */
{
    return X4_SH(X4_FMS(a, X4_SH(b, X4_YZX), _mm_mul_ps(a_yzx, b)), X4_YZX);
}

static void l2m_single_x4(const qb_l2m_job *jb)
{
    enum { C = QB_L2M_X4_CHUNK };
    float lq[C][4] __attribute__((aligned(64))), lt[C][4] __attribute__((aligned(64)));
    float mq[C][4] __attribute__((aligned(64))), mt[C][4] __attribute__((aligned(64)));
    const __m128 sa = _mm_setr_ps(0.0f, -0.0f, 0.0f, -0.0f), sb = _mm_setr_ps(0.0f, 0.0f, -0.0f, -0.0f);
    const __m128 sc = _mm_setr_ps(-0.0f, 0.0f, 0.0f, -0.0f);
    __m128 q = _mm_setr_ps(0, 0, 0, 1), t = _mm_setr_ps(0, 0, 0, 1); /* the previous joint's model */
    for (size_t c0 = 0; c0 < jb->joints; c0 += C) {
        const size_t cn = jb->joints - c0 < C ? jb->joints - c0 : C;
        for (size_t j = 0; j < cn; j += QB_W) {
            size_t m = cn - j < QB_W ? cn - j : QB_W, e = c0 + j;
            v_store_aos4(lq[j], m, ldm(jb->lr[0], e, m), ldm(jb->lr[1], e, m), ldm(jb->lr[2], e, m),
                         ldm(jb->lr[3], e, m));
            v_store_aos4(lt[j], m, ldm(jb->lt[0], e, m), ldm(jb->lt[1], e, m), ldm(jb->lt[2], e, m),
                         jb->ls ? ldm(jb->ls, e, m) : v_set1(1.0f));
        }
        for (size_t j = 0; j < cn; j++) {
            const size_t g = c0 + j;
            int p = jb->parents[g];
            __m128 l = _mm_load_ps(lq[j]), tl = _mm_load_ps(lt[j]);
            if (p < 0) {
                q = l, t = tl;
            } else {
                if ((size_t)p + 1 != g) {
                    if ((size_t)p >= c0) {
                        q = _mm_load_ps(mq[p - c0]), t = _mm_load_ps(mt[p - c0]);
                    } else { /* written back with an earlier chunk */
                        q = _mm_setr_ps(jb->mr[0][p], jb->mr[1][p], jb->mr[2][p], jb->mr[3][p]);
                        t = _mm_setr_ps(jb->mt[0][p], jb->mt[1][p], jb->mt[2][p], jb->ms ? jb->ms[p] : 1.0f);
                    }
                }
                __m128 A = _mm_xor_ps(X4_SH(l, _MM_SHUFFLE(0, 1, 2, 3)), sa); /* lw -lz  ly -lx */
                __m128 B = _mm_xor_ps(X4_SH(l, _MM_SHUFFLE(1, 0, 3, 2)), sb); /* lz  lw -lx -ly */
                __m128 D = _mm_xor_ps(X4_SH(l, _MM_SHUFFLE(2, 3, 0, 1)), sc); /* -ly lx  lw -lz */
                __m128 px = X4_SH(q, 0x00), py = X4_SH(q, 0x55), pz = X4_SH(q, 0xAA), pw = X4_SH(q, 0xFF);
                __m128 o = _mm_add_ps(X4_FMA(px, A, _mm_mul_ps(pw, l)), X4_FMA(pz, D, _mm_mul_ps(py, B)));
                /* t' = tp + sp R(qp) tl: u = 2 qv x tl, R tl = tl + w u + qv x u; lane 3: scales */
                __m128 q_yzx = X4_SH(q, X4_YZX), ps = X4_SH(t, 0xFF);
                __m128 u = x4_cross(q, q_yzx, tl);
                u = _mm_add_ps(u, u);
                __m128 r = _mm_add_ps(X4_FMA(pw, u, tl), x4_cross(q, q_yzx, u));
                t = _mm_blend_ps(X4_FMA(ps, r, t), _mm_mul_ps(ps, tl), 8);
                q = o;
            }
            _mm_store_ps(mq[j], q), _mm_store_ps(mt[j], t);
        }
        for (size_t j = 0; j < cn; j += QB_W) {
            size_t m = cn - j < QB_W ? cn - j : QB_W, e = c0 + j;
            vf r[4], tr[4];
            v_load_aos4(mq[j], m, &r[0], &r[1], &r[2], &r[3]);
            v_load_aos4(mt[j], m, &tr[0], &tr[1], &tr[2], &tr[3]);
            for (int k = 0; k < 4; k++) stm(jb->mr[k], e, m, r[k]);
            for (int k = 0; k < 3; k++) stm(jb->mt[k], e, m, tr[k]);
            if (jb->ms) stm(jb->ms, e, m, tr[3]);
        }
    }
}

void QB_FN(anim_l2m)(const qb_l2m_job *jb, size_t i0, size_t i1)
{
    /* one instance (stride 1: the API's single-instance call); a batch always runs in lanes
     * (masked at its end), so that an instance's bits do not depend on how threads split it */
    if (jb->stride == 1) {
        l2m_single_x4(jb);
        return;
    }
    size_t i = i0;
    for (; i + QB_W <= i1; i += QB_W) l2m_block(jb, i, QB_W);
    if (i < i1) l2m_block(jb, i, i1 - i);
}
