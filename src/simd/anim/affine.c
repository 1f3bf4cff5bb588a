/*
 * Affine local to model across instances, compiled per ISA: lane l is instance i + l, in
 * double through GCC's vector extensions (QB_W / 2 doubles a vector), every operation the
 * reference's (src/ref/l2m_affine.c) in the same order, so each lane has the reference's bits.
 * Contraction stays off: an FMA would round once where the reference rounds twice.
 */
#if defined(__clang__) /* GCC keeps contraction off in ISO C mode (-std=c17) already */
#pragma STDC FP_CONTRACT OFF
#endif
#include <math.h>
#include <stdlib.h>

#include "../../anim_jobs.h"
#include "../../ref/quat_double.h"
#include "../../ref/ref.h"
#include "../vec.h"

enum { D = QB_W / 2 };
typedef double vd __attribute__((vector_size(D * sizeof(double))));
typedef long long vl __attribute__((vector_size(D * sizeof(double))));
typedef float vf_d __attribute__((vector_size(D * sizeof(float)))); /* a vd's lanes in float */

QB_INLINE vd sel(vl m, vd a, vd b) { return (vd)((m & (vl)a) | (~m & (vl)b)); }

/* lanes [0, m) of p, widened; the lanes past m read `fill` */
QB_INLINE vd load(const float *p, size_t m, double fill)
{
    vd v;
    for (int l = 0; l < D; l++) v[l] = (size_t)l < m ? (double)p[l] : fill;
    return v;
}

QB_INLINE vd sqrt_lanes(vd a)
{
    QB_UNROLL for (int l = 0; l < D; l++) a[l] = __builtin_sqrt(a[l]);
    return a;
}

/* instances [i, i + m), 1 < m <= D, every joint; Ms (12 J vectors) keeps the block's matrices as
 * written (rounded to float), the parents' for their children */
QB_INLINE void block(const qb_affine_job *a, size_t i, size_t m, vd *Ms)
{
    const size_t J = a->J, N = a->N;
    const qb_const_pose3_soa *l = &a->l;
    for (size_t j = 0; j < J; j++) {
        const size_t e = j * N + i;
        vd x = load(l->rotation.x + e, m, 0), y = load(l->rotation.y + e, m, 0);
        vd z = load(l->rotation.z + e, m, 0), w = load(l->rotation.w + e, m, 1);
        vd n = sqrt_lanes(x * x + y * y + z * z + w * w);
        vl ok = (n > 0) & (n < INFINITY);
        const vd zero = (vd){0} + 0.0, one = zero + 1.0;
        x = sel(ok, x / n, zero), y = sel(ok, y / n, zero), z = sel(ok, z / n, zero), w = sel(ok, w / n, one);
        vd R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                   2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                   2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
        vd s[3] = {one, one, one}, t[3] = {zero, zero, zero};
        if (l->scale.x)
            s[0] = load(l->scale.x + e, m, 1), s[1] = load(l->scale.y + e, m, 1), s[2] = load(l->scale.z + e, m, 1);
        if (l->translation.x)
            t[0] = load(l->translation.x + e, m, 0), t[1] = load(l->translation.y + e, m, 0),
            t[2] = load(l->translation.z + e, m, 0);
        vd L[12], o[12];
        QB_UNROLL for (int r = 0; r < 3; r++) {
            QB_UNROLL for (int k = 0; k < 3; k++) L[4 * r + k] = R[3 * r + k] * s[k];
            L[4 * r + 3] = t[r];
        }
        const int p = a->parents[j];
        if (p < 0) {
            QB_UNROLL for (int k = 0; k < 12; k++) o[k] = L[k];
        } else {
            const vd *P = Ms + 12 * (size_t)p;
            QB_UNROLL for (int r = 0; r < 3; r++)
                QB_UNROLL for (int k = 0; k < 4; k++) {
                    vd v = P[4 * r] * L[k] + P[4 * r + 1] * L[4 + k] + P[4 * r + 2] * L[8 + k];
                    o[4 * r + k] = k == 3 ? v + P[4 * r + 3] : v;
                }
        }
        QB_UNROLL for (int k = 0; k < 12; k++) o[k] = __builtin_convertvector(__builtin_convertvector(o[k], vf_d), vd);
        for (size_t ln = 0; ln < m; ln++) {
            float *out = a->model + 12 * ((i + ln) * J + j);
            QB_UNROLL for (int k = 0; k < 12; k++) out[k] = (float)o[k][ln];
        }
        QB_UNROLL for (int k = 0; k < 12; k++) Ms[12 * j + (size_t)k] = o[k];
    }
}

/* A lone instance: a joint's rows as vectors of four doubles instead, the same operations per
 * entry as the reference (the quaternion and R in scalars, as it writes them): L's row r is
 * (R[3r..3r+2], t[r]) x (s, 1), M's row r (p0 L0 + p1 L1) + p2 L2 with p3 added in lane 3. */
typedef double vd4 __attribute__((vector_size(4 * sizeof(double))));
typedef float vf4 __attribute__((vector_size(4 * sizeof(float))));

static void lone(const qb_affine_job *a, size_t i)
{
    const qb_const_pose3_soa *l = &a->l;
    float *M = a->model + 12 * i * a->J;
    for (size_t j = 0; j < a->J; j++) {
        const size_t e = j * a->N + i;
        double q[4] = {l->rotation.x[e], l->rotation.y[e], l->rotation.z[e], l->rotation.w[e]}, R[9];
        qb_dquat_unit_or_identity(q);
        qb_dquat_to_mat3(q, R);
        vd4 sc = {1, 1, 1, 1};
        double t[3] = {0, 0, 0};
        if (l->scale.x) sc = (vd4){l->scale.x[e], l->scale.y[e], l->scale.z[e], 1};
        if (l->translation.x) t[0] = l->translation.x[e], t[1] = l->translation.y[e], t[2] = l->translation.z[e];
        vd4 L[3];
        for (int r = 0; r < 3; r++) L[r] = (vd4){R[3 * r], R[3 * r + 1], R[3 * r + 2], t[r]} * sc;
        float *o = M + 12 * j;
        const int p = a->parents[j];
        for (int r = 0; r < 3; r++) {
            vd4 v = L[r];
            if (p >= 0) {
                const float *pr = M + 12 * (size_t)p + 4 * r;
                v = ((double)pr[0] * L[0] + (double)pr[1] * L[1]) + (double)pr[2] * L[2];
                v[3] = v[3] + (double)pr[3];
            }
            const vf4 f = __builtin_convertvector(v, vf4);
            __builtin_memcpy(o + 4 * r, &f, sizeof f);
        }
    }
}

void QB_FN(anim_l2m_affine)(const qb_affine_job *a, size_t i0, size_t i1)
{
    if (i1 - i0 == 1) { /* rows of four doubles where they are one register; in SSE pairs the
                         * reference is faster */
        if (QB_W >= 8) lone(a, i0);
        else qb_ref_anim_l2m_affine(a, i0, i1);
        return;
    }
    /* vectors need their own alignment, which malloc's 16 bytes do not give AVX */
    _Alignas(64) vd stack[12 * 64];
    vd *Ms = a->J <= 64 ? stack : aligned_alloc(64, (12 * a->J * sizeof(vd) + 63) / 64 * 64);
    size_t i = i0;
    if (Ms) {
        for (; i + D <= i1; i += D) block(a, i, D, Ms);
        if (i + 1 < i1) block(a, i, i1 - i, Ms), i = i1;
    }
    qb_ref_anim_l2m_affine(a, i, i1); /* what is left: one instance, or all without memory */
    if (Ms != stack) free(Ms);
}
