/*
 * QB_INTERP_SPLINE, the build side: per key, the segment's cubic in the cumulative form of
 * Kim, Kim and Shin ("A General Construction Scheme for Unit Quaternion Curves with Simple
 * High Order Derivatives", SIGGRAPH 1995), for the Bezier curve on SO(3) with control
 * rotations c0 = q_k, c1 = q_k exp(dt v_k / 3), c2 = q_k+1 exp(-dt v_k+1 / 3), c3 = q_k+1:
 *     q(u) = c0 exp(b1(u) w1) exp(b2(u) w2) exp(b3(u) w3),   w_j = log(c_j-1^-1 c_j),
 *     b1 = 1 - (1 - u)^3, b2 = 3u^2 - 2u^3, b3 = u^3  (the cumulative Bernstein basis).
 * v_k is the key's angular velocity (a body-frame rotation vector per second): the mean of
 * its two segments' log(q_a^-1 q_b) / dt weighted by their durations (the finite difference
 * of non-uniform Catmull-Rom), one-sided at a track's ends. b1'(0) = 3 and b3'(1) = 3 make
 * the velocity v_k at both ends of a segment, so the curve is C1 in time; where every v_k is
 * one constant vector the w_j are all dt v / 3 and q(u) = q_k exp(u dt v) exactly.
 * Translations and scales: the cubic Bezier with control points p_k + dt m_k / 3 and
 * p_k+1 - dt m_k+1 / 3 (cubic Hermite with the same kind of tangents).
 * Everything here is in double; the records are rounded to float once. The reference
 * evaluation of a segment is src/ref/spline.c.
 */
#include <string.h>

#include "../anim_jobs.h"
#include "../ref/quat_double.h"
#include "spline.h"

/* key o's rotation, as stored (unit, pre-flipped) */
static void key_of(const qb_clip *c, size_t o, double *q)
{
    for (int e = 0; e < 4; e++) q[e] = QB_KEY(c, o, e);
}

/* the tangent at key k of keys [o, o + last]: rotation (rot != 0) or component e of
 * translation (e < 3) or scale (e == 3), as a rate per second */
static void tangent(const qb_clip *c, size_t o, size_t last, size_t k, int rot, int e, double *m)
{
    double sl[3] = {0, 0, 0}, sr[3] = {0, 0, 0}, dl = 0, dr = 0;
    for (int side = 0; side < 2; side++) {
        if ((side == 0 && k == 0) || (side == 1 && k == last)) continue;
        size_t a = o + k - (side == 0), b = a + 1;
        double dt = (double)c->time[b] - c->time[a], *s = side ? sr : sl;
        if (rot) {
            double qa[4], qb[4], d[4];
            key_of(c, a, qa), key_of(c, b, qb), qb_dquat_conj(qa, qa), qb_dquat_mul(qa, qb, d);
            qb_dquat_log(d, s);
            for (int i = 0; i < 3; i++) s[i] /= dt;
        } else {
            s[0] = ((double)QB_KEY(c, b, 4 + e) - QB_KEY(c, a, 4 + e)) / dt;
        }
        if (side) dr = dt;
        else dl = dt;
    }
    for (int i = 0; i < 3; i++)
        m[i] = dl + dr > 0 ? (dl * sl[i] + dr * sr[i]) / (dl + dr) : 0.0;
}

void qb_spline_build(qb_clip *c, size_t o, size_t last)
{
    /* tangents at the segment's start (rotation, then translation and scale), carried over
     * from the previous segment's end */
    double v0[3], m0[4], t3[3];
    tangent(c, o, last, 0, 1, 0, v0);
    for (int e = 0; e < 4; e++) tangent(c, o, last, 0, 0, e, t3), m0[e] = t3[0];
    for (size_t k = 0; k <= last; k++) {
        float *rec = c->spl + QB_SPLINE_RECORD * (o + k);
        memset(rec, 0, QB_SPLINE_RECORD * sizeof(float));
        double p0[4], p1[4]; /* translation and scale at the segment's ends */
        for (int e = 0; e < 4; e++) {
            p0[e] = QB_KEY(c, o + k, 4 + e);
            p1[e] = k < last ? QB_KEY(c, o + k + 1, 4 + e) : p0[e];
        }
        if (k == last) { /* no segment: any u gives the key */
            for (int e = 0; e < 3; e++) rec[9 + e] = rec[12 + e] = (float)p0[e];
            rec[15] = rec[16] = (float)p0[3];
            continue;
        }
        double dt = (double)c->time[o + k + 1] - c->time[o + k], v1[3], w1[3], w3[3], w2[3];
        tangent(c, o, last, k + 1, 1, 0, v1);
        for (int i = 0; i < 3; i++) w1[i] = dt * v0[i] / 3.0, w3[i] = -dt * v1[i] / 3.0;
        double k0[4], k1[4], e1[4], e3[4], c1[4], c2[4], d[4];
        key_of(c, o + k, k0), key_of(c, o + k + 1, k1), qb_dquat_exp(w1, e1), qb_dquat_exp(w3, e3);
        qb_dquat_mul(k0, e1, c1), qb_dquat_mul(k1, e3, c2), qb_dquat_conj(c1, c1);
        qb_dquat_mul(c1, c2, d), qb_dquat_log(d, w2);
        for (int i = 0; i < 3; i++)
            rec[i] = (float)w1[i], rec[3 + i] = (float)w2[i], rec[6 + i] = (float)-w3[i];
        for (int e = 0; e < 4; e++) { /* tangents 0 where the clip has no such keys */
            tangent(c, o, last, k + 1, 0, e, t3);
            float *P = e < 3 ? rec + 9 + e : rec + 15;
            P[0] = (float)(p0[e] + dt * m0[e] / 3.0);
            P[e < 3 ? 3 : 1] = (float)(p1[e] - dt * t3[0] / 3.0);
            m0[e] = t3[0];
        }
        for (int i = 0; i < 3; i++) v0[i] = v1[i];
    }
}

