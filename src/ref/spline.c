/*
 * QB_INTERP_SPLINE, the reference side: one segment evaluated in double from the float records
 * that src/anim/spline.c builds with the clip (the cumulative form of Kim, Kim and Shin,
 * SIGGRAPH 1995, for the rotation; cubic Bezier for translation and scale).
 */
#include <math.h>

#include "quat_double.h"
#include "ref.h"

/* The reference evaluation, in double from the float records: rotation (out_r, unit) and,
 * where asked, translation and scale at fraction u of the segment that starts at key a0 and
 * ends at a1 (a1 == a0 at a track's last key). */
void qb_ref_spline_eval(const qb_clip *c, size_t a0, size_t a1, double u, double *out_r, double *out_t,
                        double *out_s)
{
    const float *rec = c->spl + QB_SPLINE_RECORD * a0;
    double v = 1.0 - u, b[3] = {1.0 - v * v * v, u * u * (3.0 - 2.0 * u), u * u * u};
    double q[4];
    for (int e = 0; e < 4; e++) q[e] = QB_KEY(c, a0, e);
    for (int j = 0; j < 3; j++) {
        double r[3], x[4];
        for (int i = 0; i < 3; i++) r[i] = b[j] * rec[3 * j + i];
        qb_dquat_exp(r, x), qb_dquat_mul(q, x, q);
    }
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int e = 0; e < 4; e++) out_r[e] = q[e] / n;
    /* Bernstein weights of the translation and scale cubics */
    double B0 = v * v * v, B1 = 3.0 * u * v * v, B2 = 3.0 * u * u * v, B3 = u * u * u;
    if (out_t)
        for (int e = 0; e < 3; e++)
            out_t[e] = B0 * QB_KEY(c, a0, 4 + e) + B1 * rec[9 + e] + B2 * rec[12 + e] + B3 * QB_KEY(c, a1, 4 + e);
    if (out_s) *out_s = B0 * QB_KEY(c, a0, 7) + B1 * rec[15] + B2 * rec[16] + B3 * QB_KEY(c, a1, 7);
}
