/*
 * Local to model on OpenCL, batched across instances: one instance a work-item (element
 * (j, i) at j N + i, so a work-group's loads and stores of a joint are contiguous), the joint
 * loop in topological order carrying the parent dependency; the maths of a link is
 * src/simd/anim/l2m.h, the CPU kernels' own. Part of the animation program (QB_W = 1).
 * Streams are byte offsets into the buffers the host made of the caller's arrays: l holds
 * rotation x, y, z, w, translation x, y, z and scale (s7 unused without scales), m likewise.
 */

kernel void qb_l2m_batch(global const short *par, uint J, ulong N, global const char *l0, global const char *l1,
                         global const char *l2, global const char *l3, global const char *l4, global const char *l5,
                         global const char *l6, global const char *l7, ulong8 lo, global char *m0, global char *m1,
                         global char *m2, global char *m3, global char *m4, global char *m5, global char *m6,
                         global char *m7, ulong8 mo, int has_s)
{
    size_t i = get_global_id(0);
    if (i >= N) return;
    global const float *L[8] = {(global const float *)(l0 + lo.s0), (global const float *)(l1 + lo.s1),
                                (global const float *)(l2 + lo.s2), (global const float *)(l3 + lo.s3),
                                (global const float *)(l4 + lo.s4), (global const float *)(l5 + lo.s5),
                                (global const float *)(l6 + lo.s6), (global const float *)(l7 + lo.s7)};
    global float *M[8] = {(global float *)(m0 + mo.s0), (global float *)(m1 + mo.s1), (global float *)(m2 + mo.s2),
                          (global float *)(m3 + mo.s3), (global float *)(m4 + mo.s4), (global float *)(m5 + mo.s5),
                          (global float *)(m6 + mo.s6), (global float *)(m7 + mo.s7)};
    for (uint j = 0; j < J; j++) {
        size_t e = (size_t)j * N + i;
        xf l, o;
        QB_UNROLL for (int k = 0; k < 4; k++) l.r[k] = L[k][e];
        QB_UNROLL for (int k = 0; k < 3; k++) l.t[k] = L[4 + k][e];
        l.s = has_s ? L[7][e] : 1.0f;
        o = l;
        int p = par[j];
        if (p >= 0) {
            size_t pe = (size_t)p * N + i;
            xf pa;
            QB_UNROLL for (int k = 0; k < 4; k++) pa.r[k] = M[k][pe];
            QB_UNROLL for (int k = 0; k < 3; k++) pa.t[k] = M[4 + k][pe];
            pa.s = has_s ? M[7][pe] : 1.0f;
            o = compose(pa, l);
        }
        QB_UNROLL for (int k = 0; k < 4; k++) M[k][e] = o.r[k];
        QB_UNROLL for (int k = 0; k < 3; k++) M[4 + k][e] = o.t[k];
        if (has_s) M[7][e] = o.s;
    }
}
