/*
 * Skinning palettes from a model pose and the inverse bind pose, per joint (J is small:
 * one scalar pass in float serves every backend).
 *   composed transform  (q, t, s) = (qm qb, tm + sm R(qm) tb, sm sb)
 *   LBS matrix          [s R(q) | t], R(q) the rotation matrix of docs/maths.md
 *   DQS dual quaternion real = q, dual = (1/2) (t, 0) q (Kavan et al. 2007, section 3)
 */
#include <math.h>

#include "anim.h"
#include "palette.h"

static void compose(const qb_const_pose_soa *m, const qb_const_pose_soa *b, size_t j, double *q,
                    double *t, double *s)
{
    double a[4] = {m->rotation.x[j], m->rotation.y[j], m->rotation.z[j], m->rotation.w[j]};
    double c[4] = {b->rotation.x[j], b->rotation.y[j], b->rotation.z[j], b->rotation.w[j]};
    double ct[3] = {b->translation.x[j], b->translation.y[j], b->translation.z[j]};
    double sm = m->scale ? m->scale[j] : 1.0, sb = b->scale ? b->scale[j] : 1.0;
    q[0] = a[3] * c[0] + a[0] * c[3] + a[1] * c[2] - a[2] * c[1];
    q[1] = a[3] * c[1] - a[0] * c[2] + a[1] * c[3] + a[2] * c[0];
    q[2] = a[3] * c[2] + a[0] * c[1] - a[1] * c[0] + a[2] * c[3];
    q[3] = a[3] * c[3] - a[0] * c[0] - a[1] * c[1] - a[2] * c[2];
    double ux = 2.0 * (a[1] * ct[2] - a[2] * ct[1]);
    double uy = 2.0 * (a[2] * ct[0] - a[0] * ct[2]);
    double uz = 2.0 * (a[0] * ct[1] - a[1] * ct[0]);
    double r[3] = {ct[0] + a[3] * ux + (a[1] * uz - a[2] * uy),
                   ct[1] + a[3] * uy + (a[2] * ux - a[0] * uz),
                   ct[2] + a[3] * uz + (a[0] * uy - a[1] * ux)};
    t[0] = m->translation.x[j] + sm * r[0];
    t[1] = m->translation.y[j] + sm * r[1];
    t[2] = m->translation.z[j] + sm * r[2];
    *s = sm * sb;
}

void qb_anim_palette_matrices(qb_const_pose_soa m, qb_const_pose_soa b, size_t n, float *out)
{
    for (size_t j = 0; j < n; j++) {
        double q[4], t[3], s;
        compose(&m, &b, j, q, t, &s);
        double x = q[0], y = q[1], z = q[2], w = q[3];
        double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                       2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                       2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
        float *o = out + 12 * j;
        for (int r = 0; r < 3; r++) {
            for (int c = 0; c < 3; c++) o[4 * r + c] = (float)(s * R[3 * r + c]);
            o[4 * r + 3] = (float)t[r];
        }
    }
}

size_t qb_anim_palette_dual_quats(qb_const_pose_soa m, qb_const_pose_soa b, size_t n, float *out)
{
    for (size_t j = 0; j < n; j++) {
        double q[4], t[3], s;
        compose(&m, &b, j, q, t, &s);
        if (!(fabs(s - 1.0) <= 1e-3)) return j;
        /* dual = 1/2 (t, 0) q: vector part (w t + t x v) / 2, scalar part -(t . v) / 2 */
        float *o = out + 8 * j;
        for (int k = 0; k < 4; k++) o[k] = (float)q[k];
        o[4] = (float)(0.5 * (q[3] * t[0] + t[1] * q[2] - t[2] * q[1]));
        o[5] = (float)(0.5 * (q[3] * t[1] + t[2] * q[0] - t[0] * q[2]));
        o[6] = (float)(0.5 * (q[3] * t[2] + t[0] * q[1] - t[1] * q[0]));
        o[7] = (float)(-0.5 * (t[0] * q[0] + t[1] * q[1] + t[2] * q[2]));
    }
    return n;
}
