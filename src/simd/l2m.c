/*
 * SIMD local-to-model, compiled per ISA. model[j] = model[parent] local[j] with
 *   q = qp ql (Hamilton), t = tp + sp R(qp) tl, s = sp sl,
 * R(q) v = v + w u + q_v x u, u = 2 q_v x v (docs/maths.md, as src/simd/rotate.c).
 * Batched (a crowd, element (j, i) at j * stride + i): lanes are instances, so every load and
 * store is contiguous and the joint loop carries the parent dependency. A single instance runs
 * the same maths one element at a time in scalar code (with this ISA's FMAs). The maths of a
 * link (src/simd/l2m.h) is shared with the OpenCL kernel.
 */
#include "../anim/anim.h"
#include "l2m.h"
#include "vec.h"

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

#if defined(QB_ISA_SSE41)
#define FMA_(a, b, c) ((a) * (b) + (c)) /* no FMA: two roundings, as v_fma there */
#else
#define FMA_(a, b, c) __builtin_fmaf(a, b, c)
#endif
#define FMS_(a, b, c) FMA_(a, b, -(c))

/* One instance, one joint at a time in scalar float (the parent chain is serial; the
 * out-of-order core overlaps the independent branches). Same operation order as compose. */
static void l2m_single(const qb_l2m_job *jb, size_t i)
{
    const size_t S = jb->stride;
    /* the previous joint's model transform, kept in registers: in a chain (parent j - 1, the
     * common case) the next joint needs it at once, and reading it back from the store just
     * made would add a store-to-load forwarding delay to every link of the serial chain */
    float x = 0, y = 0, z = 0, w = 1, mx = 0, my = 0, mz = 0, ps = 1;
    for (size_t j = 0; j < jb->joints; j++) {
        size_t e = j * S + i;
        int p = jb->parents[j];
        float lx = jb->lr[0][e], ly = jb->lr[1][e], lz = jb->lr[2][e], lw = jb->lr[3][e];
        float tx = jb->lt[0][e], ty = jb->lt[1][e], tz = jb->lt[2][e];
        float ls = jb->ls ? jb->ls[e] : 1.0f;
        if (p < 0) {
            jb->mr[0][e] = x = lx, jb->mr[1][e] = y = ly, jb->mr[2][e] = z = lz, jb->mr[3][e] = w = lw;
            jb->mt[0][e] = mx = tx, jb->mt[1][e] = my = ty, jb->mt[2][e] = mz = tz;
            ps = ls;
            if (jb->ms) jb->ms[e] = ls;
            continue;
        }
        if ((size_t)p + 1 != j) {
            size_t pe = (size_t)p * S + i;
            x = jb->mr[0][pe], y = jb->mr[1][pe], z = jb->mr[2][pe], w = jb->mr[3][pe];
            mx = jb->mt[0][pe], my = jb->mt[1][pe], mz = jb->mt[2][pe];
            ps = jb->ms ? jb->ms[pe] : 1.0f;
        }
        /* the same sums as compose(), with this ISA's fused multiply-adds */
        float ox = FMA_(w, lx, x * lw) + FMS_(y, lz, z * ly);
        float oy = FMS_(w, ly, x * lz) + FMA_(y, lw, z * lx);
        float oz = FMA_(w, lz, x * ly) + FMS_(z, lw, y * lx);
        float ow = FMS_(w, lw, x * lx) - FMA_(y, ly, z * lz);
        float ux = FMS_(y, tz, z * ty), uy = FMS_(z, tx, x * tz), uz = FMS_(x, ty, y * tx);
        ux += ux, uy += uy, uz += uz;
        float rx = FMA_(w, ux, tx) + FMS_(y, uz, z * uy);
        float ry = FMA_(w, uy, ty) + FMS_(z, ux, x * uz);
        float rz = FMA_(w, uz, tz) + FMS_(x, uy, y * ux);
        mx = FMA_(ps, rx, mx), my = FMA_(ps, ry, my), mz = FMA_(ps, rz, mz);
        x = ox, y = oy, z = oz, w = ow, ps = jb->ms ? ps * ls : 1.0f;
        jb->mr[0][e] = x, jb->mr[1][e] = y, jb->mr[2][e] = z, jb->mr[3][e] = w;
        jb->mt[0][e] = mx, jb->mt[1][e] = my, jb->mt[2][e] = mz;
        if (jb->ms) jb->ms[e] = ps;
    }
}

void QB_FN(anim_l2m)(const qb_l2m_job *jb, size_t i0, size_t i1)
{
    size_t i = i0;
    /* one instance: scalar; a batch always runs in lanes (masked at its end), so that an
     * instance's bits do not depend on how threads split the batch */
    if (jb->stride == 1) {
        for (; i < i1; i++) l2m_single(jb, i);
        return;
    }
    for (; i + QB_W <= i1; i += QB_W) l2m_block(jb, i, QB_W);
    if (i < i1) l2m_block(jb, i, i1 - i);
}
