/*
 * Affine local to model (qb_local_to_model_affine, qb_local_to_model_affine_batch): per-axis
 * scales under rotations make shear, so model space is carried as 3x4 matrices [A | t]
 * (row-major, p' = A p + t; docs/maths.md item 10):
 *   L_j = [R(q_j) diag(s_j) | t_j]   (column k of R(q_j) scaled by s_j,k)
 *   M_j = M_p L_j = [A_p R(q_j) diag(s_j) | A_p t_j + t_p]   (p = parents[j]; roots: L_j)
 * Each entry is computed in double from the float inputs and the parent's matrix as already
 * written (as src/ref/l2m.c reads its parent), rounded once. It is one scalar pass on the
 * host for every backend, so every backend gives the same bits; CPU threads split the
 * instances of a batch, each instance's result depending on that instance alone.
 */
#include <math.h>
#include <stdint.h>

#include "../parallel.h"
#include "checks.h"

/* the fewest instances a thread takes (as the executor's local to model, src/exec_cpu.c) */
#define GRAIN_AFFINE 256

typedef struct {
    const int16_t *parents;
    size_t J, N;
    qb_const_pose3_soa l;
    float *model;
} affine_job;

/* L = [R(q) diag(s) | t] of local element e, q normalised (a zero or non-finite norm,
 * possible only without check_inputs, reads as the identity) */
static void local_matrix(const qb_const_pose3_soa *l, size_t e, double *L)
{
    double q[4] = {l->rotation.x[e], l->rotation.y[e], l->rotation.z[e], l->rotation.w[e]};
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (n > 0 && n < INFINITY)
        for (int k = 0; k < 4; k++) q[k] /= n;
    else
        q[0] = q[1] = q[2] = 0, q[3] = 1;
    double x = q[0], y = q[1], z = q[2], w = q[3];
    double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                   2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                   2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
    double s[3] = {1, 1, 1}, t[3] = {0, 0, 0};
    if (l->scale.x) s[0] = l->scale.x[e], s[1] = l->scale.y[e], s[2] = l->scale.z[e];
    if (l->translation.x) t[0] = l->translation.x[e], t[1] = l->translation.y[e], t[2] = l->translation.z[e];
    for (int r = 0; r < 3; r++) {
        for (int k = 0; k < 3; k++) L[4 * r + k] = R[3 * r + k] * s[k];
        L[4 * r + 3] = t[r];
    }
}

/* instance i: its joints in order, each after its parent */
static void affine_instance(const affine_job *a, size_t i)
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

static void affine_range(void *arg, size_t b, size_t e)
{
    for (size_t i = b; i < e; i++) affine_instance(arg, i);
}

static int overlaps(const void *a, size_t abytes, const void *b, size_t bbytes)
{
    uintptr_t a0 = (uintptr_t)a, b0 = (uintptr_t)b;
    return a0 < b0 + bbytes && b0 < a0 + abytes;
}

static qb_status affine(qb_context *ctx, const char *fn, const int16_t *parents, size_t J, size_t N,
                        qb_const_pose3_soa local, float *model)
{
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "%s: ctx is NULL", fn);
    if (J == 0 || N == 0) return QB_OK;
    qb_status st;
    if ((st = qb_check_skeleton_size(ctx, fn, J, N))) return st;
    const qb_required req[] = {{parents, "parents"}, {model, "model"}};
    if ((st = qb_check_required(ctx, fn, req, 2)) || (st = qb_check_pose3_arrays(ctx, fn, "local", local)))
        return st;
    /* the matrices and the SoA pose have different layouts: no in-place use */
    const float *in[10] = {local.rotation.x, local.rotation.y, local.rotation.z, local.rotation.w,
                           local.translation.x, local.translation.y, local.translation.z,
                           local.scale.x, local.scale.y, local.scale.z};
    for (int k = 0; k < 10; k++)
        if (in[k] && overlaps(model, 12 * J * N * sizeof(float), in[k], J * N * sizeof(float)))
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: model overlaps the local pose", fn);
    if ((st = qb_check_parents(ctx, fn, parents, J))) return st;
    if (ctx->check_inputs) {
        qb_field f[3];
        qb_pose3_fields(local, f);
        if ((st = qb_check_fields(ctx, fn, f, 3, J * N, qb_name_joint_instance, &N))) return st;
    }
    affine_job a = {parents, J, N, local, model};
    qb_parallel_for(ctx->threads, N, GRAIN_AFFINE, affine_range, &a);
    return QB_OK;
}

qb_status qb_local_to_model_affine(qb_context *ctx, const int16_t *parents, size_t joint_count,
                                   qb_const_pose3_soa local, float *model)
{
    return affine(ctx, "qb_local_to_model_affine", parents, joint_count, 1, local, model);
}

qb_status qb_local_to_model_affine_batch(qb_context *ctx, const int16_t *parents, size_t joint_count,
                                         size_t instances, qb_const_pose3_soa local, float *model)
{
    return affine(ctx, "qb_local_to_model_affine_batch", parents, joint_count, instances, local, model);
}
