/*
 * The affine local to model's arithmetic (src/anim/affine.c has the formulas): each entry in
 * double from the float inputs and the parent's matrix as already written, rounded once. The
 * SIMD kernels (src/simd/anim/affine.c) do the same operations in the same order, lane by
 * lane, so every backend gives these bits.
 */
#include <math.h>

#include "quat_double.h"
#include "ref.h"

/* L = [R(q) diag(s) | t] of local element e, q normalised (a zero or non-finite norm,
 * possible only without check_inputs, reads as the identity) */
static void local_matrix(const qb_const_pose3_soa *l, size_t e, double *L)
{
    double q[4] = {l->rotation.x[e], l->rotation.y[e], l->rotation.z[e], l->rotation.w[e]}, R[9];
    qb_dquat_unit_or_identity(q);
    qb_dquat_to_mat3(q, R);
    double s[3] = {1, 1, 1}, t[3] = {0, 0, 0};
    if (l->scale.x) s[0] = l->scale.x[e], s[1] = l->scale.y[e], s[2] = l->scale.z[e];
    if (l->translation.x) t[0] = l->translation.x[e], t[1] = l->translation.y[e], t[2] = l->translation.z[e];
    for (int r = 0; r < 3; r++) {
        for (int k = 0; k < 3; k++) L[4 * r + k] = R[3 * r + k] * s[k];
        L[4 * r + 3] = t[r];
    }
}

/* instance i: its joints in order, each after its parent */
static void affine_instance(const qb_affine_job *a, size_t i)
{
    float *M = a->model + 12 * i * a->J;
    for (size_t j = 0; j < a->J; j++) {
        double L[12];
        local_matrix(&a->l, j * a->N + i, L);
        float *o = M + 12 * j;
        int p = a->parents[j];
        if (p < 0) {
            for (int k = 0; k < 12; k++) o[k] = (float)L[k];
            continue;
        }
        const float *P = M + 12 * (size_t)p;
        for (int r = 0; r < 3; r++) {
            const float *pr = P + 4 * r;
            for (int k = 0; k < 4; k++) {
                double v = (double)pr[0] * L[k] + (double)pr[1] * L[4 + k] + (double)pr[2] * L[8 + k];
                o[4 * r + k] = (float)(k == 3 ? v + pr[3] : v);
            }
        }
    }
}

void qb_ref_anim_l2m_affine(const qb_affine_job *a, size_t i0, size_t i1)
{
    for (size_t i = i0; i < i1; i++) affine_instance(a, i);
}
