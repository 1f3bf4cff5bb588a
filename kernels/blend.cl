/*
 * Pose blending on OpenCL: one element (row, lane) a work-item, the maths of
 * src/simd/anim/blend.h, the CPU kernels' own (QB_W = 1). The host stages every input into
 * one buffer `in`; desc holds, per source (layers, additive layers, the rest pose), the float
 * offsets in `in` of rotation x y z w, translation x y z, scale, weight(s) and joint weights
 * (-1: absent). out holds rotation x y z w, translation x y z and scale, rows x lanes each.
 * crowd 0: one row of joints; crowd 1: rows are joints, lanes instances (src/anim_jobs.h).
 */

QB_INLINE void bl_load(global const float *in, global const long *d, size_t e, qb_bxf *x)
{
    QB_UNROLL for (int k = 0; k < 4; k++) x->r[k] = in[d[k] + e];
    QB_UNROLL for (int k = 0; k < 3; k++) x->t[k] = d[4] >= 0 ? in[d[4 + k] + e] : 0.0f;
    x->s = d[7] >= 0 ? in[d[7] + e] : 1.0f;
}

/* lw, and w = lw x max(joint weight, 0) (or lw) */
QB_INLINE float bl_weight(global const float *in, global const long *d, int crowd, size_t row, size_t lane, float *lw)
{
    *lw = in[d[8] + (crowd ? lane : 0)];
    if (d[9] < 0) return *lw;
    return v_mul(*lw, v_max(in[d[9] + (crowd ? row : lane)], 0.0f));
}

kernel void qb_blend(global const float *in, global const long *desc, uint nl, uint na, ulong rows, ulong lanes,
                     int crowd, float thr, global float *out, int out_flags)
{
    size_t lane = get_global_id(0), row = get_global_id(1);
    if (lane >= lanes || row >= rows) return;
    const size_t e = row * lanes + lane;
    qb_bxf acc = {{0.0f, 0.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}, 0.0f}, x;
    vf accw = 0.0f;
    vm any = 0;
    for (uint k = 0; k < nl; k++) {
        global const long *d = desc + 10 * k;
        float lw, w = bl_weight(in, d, crowd, row, lane, &lw);
        vm c = v_gt(lw, 0.0f);
        bl_load(in, d, e, &x);
        qb_blend_acc(&acc, &accw, &x, w, c, 0, 1); /* masked: a work-item is one lane */
        any = v_mor(any, c);
    }
    qb_bxf rest;
    bl_load(in, desc + 10 * (nl + na), crowd ? row : lane, &rest);
    qb_bxf o = qb_blend_finish(acc, accw, &rest, thr, any, 1);
    for (uint k = nl; k < nl + na; k++) {
        global const long *d = desc + 10 * k;
        float lw, w = bl_weight(in, d, crowd, row, lane, &lw);
        vm neg = v_lt(lw, 0.0f), c = v_mor(neg, v_gt(lw, 0.0f));
        w = v_sel(neg, v_xor(w, v_signmask()), w);
        bl_load(in, d, e, &x);
        qb_blend_add(&o, &x, w, neg, c);
    }
    const size_t E = rows * lanes;
    QB_UNROLL for (int k = 0; k < 4; k++) out[k * E + e] = o.r[k];
    if (out_flags & 1)
        QB_UNROLL for (int k = 0; k < 3; k++) out[(4 + k) * E + e] = o.t[k];
    if (out_flags & 2) out[7 * E + e] = o.s;
}
