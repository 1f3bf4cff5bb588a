/*
 * Polynomial coefficients shared by every backend (the C reference's FAST path, the SIMD
 * kernels and, prepended to the sources at build time, the OpenCL kernels).
 *
 * The minimax-style fits were made with mpmath.chebyfit at 40 digits (docs/fits/fit_poly.py is
 * the script); the error quoted is the fit's, before float rounding.
 */
#ifndef QBATCH_POLY_H
#define QBATCH_POLY_H

/* sin(x)/x = S(x^2) on |x| <= pi/4: degree 3 in x^2, fit error 3.1e-9. */
#define QB_SIN_C1 (-1.666665067e-01f)
#define QB_SIN_C2 (8.332035786e-03f)
#define QB_SIN_C3 (-1.950390425e-04f)

/* cos(x) = C(x^2) on |x| <= pi/4: degree 4 in x^2, fit error 4.7e-11. */
#define QB_COS_C1 (-4.999999961e-01f)
#define QB_COS_C2 (4.166661669e-02f)
#define QB_COS_C3 (-1.388661800e-03f)
#define QB_COS_C4 (2.437983125e-05f)

/* atan(x)/x = P(x^2) on |x| <= tan(pi/8): degree 5 in x^2, fit error 6.2e-10. */
#define QB_ATAN_C1 (-3.333330689e-01f)
#define QB_ATAN_C2 (1.999818304e-01f)
#define QB_ATAN_C3 (-1.423953267e-01f)
#define QB_ATAN_C4 (1.056982881e-01f)
#define QB_ATAN_C5 (-6.026305228e-02f)

#define QB_TAN_PI_8 0.41421356237309504880f
#define QB_PI_4_HI 0.785398185253143310546875f /* float(pi/4) */
#define QB_PI_4_LO (-2.1855695e-08f)           /* pi/4 - QB_PI_4_HI */
#define QB_2_PI 0.63661977236758134308f

/*
 * FAST slerp (Eberly, "A Fast and Accurate Algorithm for Computing SLERP", 2011), taken from
 * the midpoint: with A = theta / 2 and x = cos A = |q0 + q1| / 2,
 *     sin(t theta) / sin(theta) = f(2t, x) / (2x),   f(s, x) = sin(s A) / sin(A),
 * and f has the nested series f(s, x) = s (1 + b1 (1 + b2 (1 + b3 (1 + b4)))),
 *     b_k = (u_k s^2 - v_k)(x - 1).
 * Eberly's u_k = 1 / (k (2k + 1)), v_k = k / (2k + 1) are the Taylor series (with a fitted
 * scale on the last term, five terms reach 7.9e-8 here). All eight are refitted instead, over
 * s in [0, 2] and x in [cos(pi/4), 1], for the weight f / (2x) (minimax by reweighted least
 * squares, docs/fits/fit_eberly.py): four terms reach 5.9e-8, one term and 6 flops a weight less.
 */
#define QB_EB_U1 3.333330940e-01f
#define QB_EB_V1 3.333329980e-01f
#define QB_EB_U2 1.000661635e-01f
#define QB_EB_V2 4.002667362e-01f
#define QB_EB_U3 4.637498420e-02f
#define QB_EB_V3 4.160084251e-01f
#define QB_EB_U4 3.648974474e-02f
#define QB_EB_V4 6.102632123e-01f

#endif /* QBATCH_POLY_H */
