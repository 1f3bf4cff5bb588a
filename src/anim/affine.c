/*
 * Affine local to model (qb_local_to_model_affine, qb_local_to_model_affine_batch): per-axis
 * scales under rotations make shear, so model space is carried as 3x4 matrices [A | t]
 * (row-major, p' = A p + t; docs/maths.md item 10):
 *   L_j = [R(q_j) diag(s_j) | t_j]   (column k of R(q_j) scaled by s_j,k)
 *   M_j = M_p L_j = [A_p R(q_j) diag(s_j) | A_p t_j + t_p]   (p = parents[j]; roots: L_j)
 * Each entry is computed in double from the float inputs and the parent's matrix as already
 * written (as src/ref/l2m.c reads its parent), rounded once: src/ref/l2m_affine.c, and the
 * SIMD kernels (src/simd/anim/affine.c) with the same operations in the same order across
 * instance lanes, so every backend gives the same bits (OpenCL contexts run the best CPU
 * backend's). CPU threads split the instances of a batch, each instance's result depending
 * on that instance alone.
 */
#include <stdint.h>

#include "../parallel.h"
#include "checks.h"

/* the fewest instances a thread takes (as the executor's local to model, src/exec_cpu.c) */
#define GRAIN_AFFINE 256

typedef struct {
    const qb_anim_table *anim;
    qb_affine_job job;
} affine_arg;

/* the context's kernel over a thread's share of the instances */
static void affine_range(void *arg, size_t b, size_t e)
{
    const affine_arg *a = arg;
    a->anim->l2m_affine(&a->job, b, e);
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
    affine_arg a = {ctx->anim, {parents, J, N, local, model}};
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
