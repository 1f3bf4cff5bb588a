/*
 * Local to model: model[j] = model[parent(j)] local[j] down the hierarchy, for one character
 * or a batch of instances (element (j, i) at j N + i). The API checks, then the context's
 * executor runs the job (src/backend.h).
 */
#include <stdint.h>

#include "checks.h"

static qb_status l2m(qb_context *ctx, const char *fn, const int16_t *parents, size_t J, size_t N,
                     qb_const_pose_soa local, qb_pose_soa model)
{
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "%s: ctx is NULL", fn);
    if (J == 0 || N == 0) return QB_OK;
    qb_status st;
    if ((st = qb_check_skeleton_size(ctx, fn, J, N))) return st;
    qb_const_pose_soa mc = {{model.rotation.x, model.rotation.y, model.rotation.z, model.rotation.w},
                            {model.translation.x, model.translation.y, model.translation.z},
                            model.scale};
    qb_required req[15] = {{parents, "parents"}};
    size_t nr = 1;
    nr += qb_pose_required(qb_names_local, local, req + nr);
    nr += qb_pose_required(qb_names_model, mc, req + nr);
    if ((st = qb_check_required(ctx, fn, req, nr))) return st;
    if (local.scale && !model.scale)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: local.scale is set but model.scale is NULL", fn);
    if ((st = qb_check_parents(ctx, fn, parents, J))) return st;
    if (ctx->check_inputs) {
        qb_field f[3];
        qb_pose_fields(local, f);
        if ((st = qb_check_fields(ctx, fn, f, 3, J * N, qb_name_joint_instance, &N))) return st;
    }
    qb_l2m_job jb = {.parents = parents, .joints = J, .stride = N,
                     .lr = {local.rotation.x, local.rotation.y, local.rotation.z, local.rotation.w},
                     .lt = {local.translation.x, local.translation.y, local.translation.z},
                     .ls = local.scale,
                     .mr = {model.rotation.x, model.rotation.y, model.rotation.z, model.rotation.w},
                     .mt = {model.translation.x, model.translation.y, model.translation.z},
                     .ms = local.scale ? model.scale : NULL};
    if ((st = ctx->exec->l2m(ctx, &jb, N)) != QB_OK) return st;
    /* unit scales in, unit scales out */
    if (!local.scale && model.scale)
        for (size_t e = 0; e < J * N; e++) model.scale[e] = 1.0f;
    return QB_OK;
}

qb_status qb_local_to_model(qb_context *ctx, const int16_t *parents, size_t joint_count,
                            qb_const_pose_soa local, qb_pose_soa model)
{
    return l2m(ctx, "qb_local_to_model", parents, joint_count, 1, local, model);
}

qb_status qb_local_to_model_batch(qb_context *ctx, const int16_t *parents, size_t joint_count,
                                  size_t instances, qb_const_pose_soa local, qb_pose_soa model)
{
    return l2m(ctx, "qb_local_to_model_batch", parents, joint_count, instances, local, model);
}
