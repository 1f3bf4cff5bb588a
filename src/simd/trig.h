/*
 * Small trigonometric building blocks for the kernels, branch-free.
 * Polynomials are those of src/poly.h (fit errors there); float evaluation adds ~1 ulp.
 */
#ifndef QBATCH_TRIG_H
#define QBATCH_TRIG_H

#include "../poly.h"
#include "vec.h"

/* sin(x)/x and cos(x) for |x| <= pi/4 (a little beyond is fine), from z = x^2. */
QB_INLINE vf v_sinc_r(vf z) { return v_poly3(z, QB_SIN_C3, QB_SIN_C2, QB_SIN_C1, 1.0f); }
QB_INLINE vf v_cos_r(vf z) { return v_poly4(z, QB_COS_C4, QB_COS_C3, QB_COS_C2, QB_COS_C1, 1.0f); }
/* Q(z) with atan(x)/x = 1 + z Q(z), for |x| <= tan(pi/8), z = x^2 (the tail alone, so that
 * callers can keep x + x z Q(z) unrounded). */
QB_INLINE vf v_atan_tail_r(vf z)
{
    return v_poly4(z, QB_ATAN_C5, QB_ATAN_C4, QB_ATAN_C3, QB_ATAN_C2, QB_ATAN_C1);
}

/* Cody-Waite split of pi/2: the first two parts have few bits, so k * part is exact for
 * |k| < 8192 even without FMA (x86 SSE4.1). */
#define QB_PI_2_A 1.5703125f
#define QB_PI_2_B 4.837512969970703125e-4f
#define QB_PI_2_C 7.5497901e-08f

/* (sin x, cos x) for |x| < 12867 to ~1.5 ulp: x = k pi/2 + psi, |psi| <= pi/4. */
QB_INLINE void v_sincos(vf x, vf *s, vf *c)
{
    vf k = v_round(v_mul(x, v_set1(QB_2_PI)));
    vf p = v_fnma(k, v_set1(QB_PI_2_A), x);
    p = v_fnma(k, v_set1(QB_PI_2_B), p);
    p = v_fnma(k, v_set1(QB_PI_2_C), p);
    vf z = v_mul(p, p);
    *s = v_mul(p, v_sinc_r(z));
    *c = v_cos_r(z);
    v_quadrant(k, c, s);
}

#endif /* QBATCH_TRIG_H */
