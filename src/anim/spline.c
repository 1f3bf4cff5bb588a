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
 * Everything here is in double; the records are rounded to float once.
 */
#include <math.h>
#include <string.h>

#include "anim.h"

typedef struct {
    double v[3], w;
} dq;

static dq dq_mul(dq a, dq b)
{
    dq r;
    r.v[0] = a.w * b.v[0] + b.w * a.v[0] + a.v[1] * b.v[2] - a.v[2] * b.v[1];
    r.v[1] = a.w * b.v[1] + b.w * a.v[1] + a.v[2] * b.v[0] - a.v[0] * b.v[2];
    r.v[2] = a.w * b.v[2] + b.w * a.v[2] + a.v[0] * b.v[1] - a.v[1] * b.v[0];
    r.w = a.w * b.w - a.v[0] * b.v[0] - a.v[1] * b.v[1] - a.v[2] * b.v[2];
    return r;
}

static dq dq_conj(dq a)
{
    for (int e = 0; e < 3; e++) a.v[e] = -a.v[e];
    return a;
}

/* the turn by |r| about r */
static dq dq_exp(const double *r)
{
    double th = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    double k = th > 1e-12 ? sin(0.5 * th) / th : 0.5 - th * th / 48.0;
    dq q = {{k * r[0], k * r[1], k * r[2]}, cos(0.5 * th)};
    return q;
}

/* the rotation vector of unit q, the shorter way round (q and -q are one rotation) */
static void dq_log(dq q, double *r)
{
    if (q.w < 0) q.w = -q.w, q.v[0] = -q.v[0], q.v[1] = -q.v[1], q.v[2] = -q.v[2];
    double n = sqrt(q.v[0] * q.v[0] + q.v[1] * q.v[1] + q.v[2] * q.v[2]);
    double k = n > 1e-12 ? 2.0 * atan2(n, q.w) / n : 2.0 / q.w;
    for (int e = 0; e < 3; e++) r[e] = k * q.v[e];
}

static dq key_of(const qb_clip *c, size_t o)
{
    dq q = {{QB_KEY(c, o, 0), QB_KEY(c, o, 1), QB_KEY(c, o, 2)}, QB_KEY(c, o, 3)};
    return q;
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
            dq_log(dq_mul(dq_conj(key_of(c, a)), key_of(c, b)), s);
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
        dq c1 = dq_mul(key_of(c, o + k), dq_exp(w1)), c2 = dq_mul(key_of(c, o + k + 1), dq_exp(w3));
        dq_log(dq_mul(dq_conj(c1), c2), w2);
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

/* The reference evaluation, in double from the float records: rotation (out_r, unit) and,
 * where asked, translation and scale at fraction u of the segment that starts at key a0 and
 * ends at a1 (a1 == a0 at a track's last key). */
void qb_spline_eval_ref(const qb_clip *c, size_t a0, size_t a1, double u, double *out_r, double *out_t,
                        double *out_s)
{
    const float *rec = c->spl + QB_SPLINE_RECORD * a0;
    double v = 1.0 - u, b[3] = {1.0 - v * v * v, u * u * (3.0 - 2.0 * u), u * u * u};
    dq q = key_of(c, a0);
    for (int j = 0; j < 3; j++) {
        double r[3];
        for (int i = 0; i < 3; i++) r[i] = b[j] * rec[3 * j + i];
        q = dq_mul(q, dq_exp(r));
    }
    double n = sqrt(q.v[0] * q.v[0] + q.v[1] * q.v[1] + q.v[2] * q.v[2] + q.w * q.w);
    for (int e = 0; e < 3; e++) out_r[e] = q.v[e] / n;
    out_r[3] = q.w / n;
    /* Bernstein weights of the translation and scale cubics */
    double B0 = v * v * v, B1 = 3.0 * u * v * v, B2 = 3.0 * u * u * v, B3 = u * u * u;
    if (out_t)
        for (int e = 0; e < 3; e++)
            out_t[e] = B0 * QB_KEY(c, a0, 4 + e) + B1 * rec[9 + e] + B2 * rec[12 + e] + B3 * QB_KEY(c, a1, 4 + e);
    if (out_s) *out_s = B0 * QB_KEY(c, a0, 7) + B1 * rec[15] + B2 * rec[16] + B3 * QB_KEY(c, a1, 7);
}
