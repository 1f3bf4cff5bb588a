/*
 * Local to model, one link of the chain: model[j] = model[parent] local[j] with
 *   q = qp ql (Hamilton), t = tp + sp R(qp) tl, s = sp sl,
 * R(q) v = v + w u + q_v x u, u = 2 q_v x v (docs/maths.md). Written once against the vector
 * layer: src/simd/anim/l2m.c builds the CPU kernels from it per ISA, and the OpenCL animation
 * program embeds it (kernels/l2m.cl, one instance a work-item).
 */
#ifndef QBATCH_SIMD_L2M_H
#define QBATCH_SIMD_L2M_H

#include "../vec.h"

typedef struct {
    vf r[4], t[3], s;
} xf;

QB_INLINE xf compose(xf p, xf l)
{
    xf o;
    o.r[0] = v_add(v_fma(p.r[3], l.r[0], v_mul(p.r[0], l.r[3])), v_fms(p.r[1], l.r[2], v_mul(p.r[2], l.r[1])));
    o.r[1] = v_add(v_fms(p.r[3], l.r[1], v_mul(p.r[0], l.r[2])), v_fma(p.r[1], l.r[3], v_mul(p.r[2], l.r[0])));
    o.r[2] = v_add(v_fma(p.r[3], l.r[2], v_mul(p.r[0], l.r[1])), v_fms(p.r[2], l.r[3], v_mul(p.r[1], l.r[0])));
    o.r[3] = v_sub(v_fms(p.r[3], l.r[3], v_mul(p.r[0], l.r[0])), v_fma(p.r[1], l.r[1], v_mul(p.r[2], l.r[2])));
    vf x = p.r[0], y = p.r[1], z = p.r[2], w = p.r[3];
    vf px = l.t[0], py = l.t[1], pz = l.t[2];
    vf ux = v_fms(y, pz, v_mul(z, py)), uy = v_fms(z, px, v_mul(x, pz)), uz = v_fms(x, py, v_mul(y, px));
    ux = v_add(ux, ux), uy = v_add(uy, uy), uz = v_add(uz, uz);
    vf rx = v_add(v_fma(w, ux, px), v_fms(y, uz, v_mul(z, uy)));
    vf ry = v_add(v_fma(w, uy, py), v_fms(z, ux, v_mul(x, uz)));
    vf rz = v_add(v_fma(w, uz, pz), v_fms(x, uy, v_mul(y, ux)));
    o.t[0] = v_fma(p.s, rx, p.t[0]);
    o.t[1] = v_fma(p.s, ry, p.t[1]);
    o.t[2] = v_fma(p.s, rz, p.t[2]);
    o.s = v_mul(p.s, l.s);
    return o;
}

#endif /* QBATCH_SIMD_L2M_H */
