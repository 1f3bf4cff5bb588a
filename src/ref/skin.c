/*
 * Reference skinning, in double from the float inputs, one vertex at a time.
 *   LBS: M = sum_k w_k P[j_k] (3x4), p' = M (p, 1), n' = M (n, 0).
 *   DQS (Kavan et al. 2007, 2008): b = sum_k s_k w_k D[j_k] with s_k = -1 where the real part
 *   of D[j_k] has a negative dot product with that of the vertex's largest-weight influence
 *   (the first one on ties); c = b / |b_real|; with c = (r, d), r = (v, w) and d = (dv, dw):
 *       p' = R(r) p + 2 (w dv - dw v + v x dv),   n' = R(r) n.
 * Joint indices are clamped to joint_count - 1 (the API checked them when asked to).
 */
#include <math.h>

#include "quat_double.h"
#include "ref.h"

#define AT(p, v, stride) (*(const float *)((const char *)(p) + (v) * (stride)))
#define OUT(p, v, stride) (*(float *)((char *)(p) + (v) * (stride)))

static size_t joint_of(const qb_skin_job *j, size_t v, int k)
{
    const uint16_t *ix = (const uint16_t *)((const char *)j->jidx + v * j->jstride);
    size_t x = ix[k];
    return x < j->joints ? x : j->joints - 1;
}

static float weight_of(const qb_skin_job *j, size_t v, int k)
{
    return ((const float *)((const char *)j->w + v * j->wstride))[k];
}

void qb_ref_anim_skin_lbs(const qb_skin_job *j, size_t v0, size_t v1)
{
    for (size_t v = v0; v < v1; v++) {
        double m[12] = {0};
        for (int k = 0; k < j->k; k++) {
            const float *P = j->palette + j->pal_stride * joint_of(j, v, k);
            double w = weight_of(j, v, k);
            for (int e = 0; e < 12; e++) m[e] += w * P[e];
        }
        double p[3] = {AT(j->p[0], v, j->pstride), AT(j->p[1], v, j->pstride), AT(j->p[2], v, j->pstride)};
        for (int r = 0; r < 3; r++)
            OUT(j->op[r], v, j->opstride) =
                (float)(m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3]);
        if (j->nrm[0]) {
            double n[3] = {AT(j->nrm[0], v, j->nstride), AT(j->nrm[1], v, j->nstride),
                           AT(j->nrm[2], v, j->nstride)};
            for (int r = 0; r < 3; r++)
                OUT(j->on[r], v, j->onstride) =
                    (float)(m[4 * r] * n[0] + m[4 * r + 1] * n[1] + m[4 * r + 2] * n[2]);
        }
    }
}

void qb_ref_anim_skin_dqs(const qb_skin_job *j, size_t v0, size_t v1)
{
    for (size_t v = v0; v < v1; v++) {
        int best = 0;
        for (int k = 1; k < j->k; k++)
            if (weight_of(j, v, k) > weight_of(j, v, best)) best = k;
        const float *B = j->palette + 8 * joint_of(j, v, best);
        double b[8] = {0};
        for (int k = 0; k < j->k; k++) {
            const float *D = j->palette + 8 * joint_of(j, v, k);
            double w = weight_of(j, v, k);
            double d = (double)D[0] * B[0] + (double)D[1] * B[1] + (double)D[2] * B[2] + (double)D[3] * B[3];
            if (d < 0) w = -w;
            for (int e = 0; e < 8; e++) b[e] += w * D[e];
        }
        double nr = sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2] + b[3] * b[3]);
        double r[4], dq[4];
        for (int e = 0; e < 4; e++) r[e] = b[e] / nr, dq[e] = b[4 + e] / nr;
        /* translation 2 (w dv - dw v + v x dv) = the vector part of 2 d r̄ */
        double tr[3] = {2.0 * (r[3] * dq[0] - dq[3] * r[0] + (r[1] * dq[2] - r[2] * dq[1])),
                        2.0 * (r[3] * dq[1] - dq[3] * r[1] + (r[2] * dq[0] - r[0] * dq[2])),
                        2.0 * (r[3] * dq[2] - dq[3] * r[2] + (r[0] * dq[1] - r[1] * dq[0]))};
        double p[3] = {AT(j->p[0], v, j->pstride), AT(j->p[1], v, j->pstride), AT(j->p[2], v, j->pstride)}, o[3];
        qb_dquat_rot(r, p, o);
        for (int c = 0; c < 3; c++) OUT(j->op[c], v, j->opstride) = (float)(o[c] + tr[c]);
        if (j->nrm[0]) {
            double n[3] = {AT(j->nrm[0], v, j->nstride), AT(j->nrm[1], v, j->nstride),
                           AT(j->nrm[2], v, j->nstride)};
            qb_dquat_rot(r, n, o);
            for (int c = 0; c < 3; c++) OUT(j->on[c], v, j->onstride) = (float)o[c];
        }
    }
}
