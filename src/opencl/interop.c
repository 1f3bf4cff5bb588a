/* The cl_mem interop API (include/qbatch/qbatch_opencl.h): operations on device buffers. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "../check.h"
#include "cl_internal.h"
#include "qbatch/qbatch_opencl.h"

cl_context qb_opencl_context(const qb_context *ctx) { return ctx && ctx->cl ? ctx->cl->context : NULL; }
cl_command_queue qb_opencl_queue(const qb_context *ctx) { return ctx && ctx->cl ? ctx->cl->queue : NULL; }
cl_device_id qb_opencl_device(const qb_context *ctx) { return ctx && ctx->cl ? ctx->cl->dev.device : NULL; }

static qb_status check_mem(qb_context *ctx, const char *fn, const char *what, cl_mem m, size_t need)
{
    if (!m) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %s is NULL", fn, what);
    cl_context c = NULL;
    size_t size = 0;
    cl_int err = clGetMemObjectInfo(m, CL_MEM_CONTEXT, sizeof c, &c, NULL);
    if (err == CL_SUCCESS) err = clGetMemObjectInfo(m, CL_MEM_SIZE, sizeof size, &size, NULL);
    if (err != CL_SUCCESS) {
        char d[160];
        snprintf(d, sizeof d, "%s: %s", fn, what);
        qb_cl_fail(ctx, "clGetMemObjectInfo", err, d);
        return QB_ERR_INVALID_ARGUMENT;
    }
    if (c != ctx->cl->context)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                       "%s: %s belongs to another cl_context (use qb_opencl_context(ctx))", fn, what);
    if (size < need)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %s holds %zu bytes, %zu needed", fn, what,
                       size, need);
    return QB_OK;
}

/* check_inputs on device data: map the inputs, check them on the host, unmap */
static qb_status check_device_inputs(qb_context *ctx, qb_op op, cl_mem const *in, const size_t *bytes,
                                     size_t n)
{
    struct qb_opencl *cl = ctx->cl;
    const qb_op_desc *d = &qb_op_descs[op];
    qb_streams s;
    memset(&s, 0, sizeof s);
    void *maps[QB_MAX_IN] = {0};
    qb_status st = QB_OK;
    for (int k = 0; k < d->n_in && st == QB_OK; k++) {
        cl_int err;
        maps[k] = clEnqueueMapBuffer(cl->queue, in[k], CL_TRUE, CL_MAP_READ, 0, bytes[k], 0, NULL,
                                     NULL, &err);
        if (err != CL_SUCCESS) {
            maps[k] = NULL;
            st = qb_cl_fail(ctx, "clEnqueueMapBuffer", err, d->in_names[k]);
        }
        s.in[k] = maps[k];
    }
    if (st == QB_OK) st = qb_check_inputs(ctx, op, &s, n);
    for (int k = 0; k < d->n_in; k++)
        if (maps[k]) clEnqueueUnmapMemObject(cl->queue, in[k], maps[k], 0, NULL, NULL);
    clFinish(cl->queue);
    return st;
}

static qb_status run_mem(qb_context *ctx, qb_op op, cl_mem const *in, cl_mem const *out, size_t n)
{
    const qb_op_desc *d = &qb_op_descs[op];
    char fn[64];
    snprintf(fn, sizeof fn, "qb_%s_cl", d->name);
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "%s: ctx is NULL", fn);
    struct qb_opencl *cl = ctx->cl;
    if (ctx->backend != QB_BACKEND_OPENCL || !cl)
        return qb_fail(ctx, QB_ERR_UNSUPPORTED, "%s: the context runs on %s; cl_mem calls need an "
                       "opencl context", fn, qb_backend_name(ctx->backend));
    if (n == 0) return QB_OK;
    if (n > SIZE_MAX / (16 * sizeof(float)))
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: n = %zu is too large", fn, n);
    size_t in_bytes[QB_MAX_IN];
    qb_status st;
    for (int k = 0; k < d->n_in; k++) {
        in_bytes[k] = n * d->in_stride[k] * sizeof(float);
        if ((st = check_mem(ctx, fn, d->in_names[k], in[k], in_bytes[k])) != QB_OK) return st;
    }
    for (int k = 0; k < d->n_out; k++) {
        if ((st = check_mem(ctx, fn, d->out_names[k], out[k], n * d->out_stride[k] * sizeof(float))) != QB_OK)
            return st;
        for (int j = 0; j < k; j++)
            if (out[j] == out[k])
                return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: outputs %s and %s are the same buffer",
                               fn, d->out_names[j], d->out_names[k]);
    }
    double t0 = qb_cl_now(), kt = 0;
    pthread_mutex_lock(&cl->lock);
    st = ctx->check_inputs ? check_device_inputs(ctx, op, in, in_bytes, n) : QB_OK;
    cl_mem a[QB_MAX_IN] = {0}, b[QB_MAX_OUT] = {0};
    for (int k = 0; k < d->n_in; k++) a[k] = in[k];
    for (int k = 0; k < d->n_out; k++) b[k] = out[k];
    if (st == QB_OK) st = qb_cl_launch(ctx, op, a, b, n, &kt);
    if (st == QB_OK) {
        cl->last_kernel_seconds = kt;
        cl->last_total_seconds = qb_cl_now() - t0;
    }
    pthread_mutex_unlock(&cl->lock);
    return st;
}

#define MQ(q) q.x, q.y, q.z, q.w

qb_status qb_slerp_cl(qb_context *ctx, qb_cl_quat_soa q0, qb_cl_quat_soa q1, cl_mem t,
                      qb_cl_quat_soa out, size_t n)
{
    cl_mem i[] = {MQ(q0), MQ(q1), t}, o[] = {MQ(out)};
    return run_mem(ctx, QB_OP_SLERP, i, o, n);
}

qb_status qb_nlerp_cl(qb_context *ctx, qb_cl_quat_soa q0, qb_cl_quat_soa q1, cl_mem t,
                      qb_cl_quat_soa out, size_t n)
{
    cl_mem i[] = {MQ(q0), MQ(q1), t}, o[] = {MQ(out)};
    return run_mem(ctx, QB_OP_NLERP, i, o, n);
}

qb_status qb_slerp_aos_cl(qb_context *ctx, cl_mem q0, cl_mem q1, cl_mem t, cl_mem out, size_t n)
{
    cl_mem i[] = {q0, q1, t}, o[] = {out};
    return run_mem(ctx, QB_OP_SLERP_AOS, i, o, n);
}

qb_status qb_nlerp_aos_cl(qb_context *ctx, cl_mem q0, cl_mem q1, cl_mem t, cl_mem out, size_t n)
{
    cl_mem i[] = {q0, q1, t}, o[] = {out};
    return run_mem(ctx, QB_OP_NLERP_AOS, i, o, n);
}

qb_status qb_rotate_cl(qb_context *ctx, qb_cl_quat_soa q, qb_cl_vec3_soa p, qb_cl_vec3_soa out, size_t n)
{
    cl_mem i[] = {MQ(q), p.x, p.y, p.z}, o[] = {out.x, out.y, out.z};
    return run_mem(ctx, QB_OP_ROTATE, i, o, n);
}

qb_status qb_rotate_aos_cl(qb_context *ctx, cl_mem q, cl_mem p, cl_mem out, size_t n)
{
    cl_mem i[] = {q, p}, o[] = {out};
    return run_mem(ctx, QB_OP_ROTATE_AOS, i, o, n);
}

qb_status qb_quat_mul_cl(qb_context *ctx, qb_cl_quat_soa a, qb_cl_quat_soa b, qb_cl_quat_soa out, size_t n)
{
    cl_mem i[] = {MQ(a), MQ(b)}, o[] = {MQ(out)};
    return run_mem(ctx, QB_OP_QUAT_MUL, i, o, n);
}

qb_status qb_quat_to_mat3_cl(qb_context *ctx, qb_cl_quat_soa q, qb_cl_mat3_soa out, size_t n)
{
    cl_mem i[] = {MQ(q)};
    return run_mem(ctx, QB_OP_QUAT_TO_MAT3, i, out.m, n);
}

qb_status qb_mat3_to_quat_cl(qb_context *ctx, qb_cl_mat3_soa m, qb_cl_quat_soa out, size_t n)
{
    cl_mem o[] = {MQ(out)};
    return run_mem(ctx, QB_OP_MAT3_TO_QUAT, m.m, o, n);
}

qb_status qb_axis_angle_to_quat_cl(qb_context *ctx, qb_cl_vec3_soa axis, cl_mem angle,
                                   qb_cl_quat_soa out, size_t n)
{
    cl_mem i[] = {axis.x, axis.y, axis.z, angle}, o[] = {MQ(out)};
    return run_mem(ctx, QB_OP_AXIS_ANGLE_TO_QUAT, i, o, n);
}

qb_status qb_quat_normalize_cl(qb_context *ctx, qb_cl_quat_soa q, qb_cl_quat_soa out, size_t n)
{
    cl_mem i[] = {MQ(q)}, o[] = {MQ(out)};
    return run_mem(ctx, QB_OP_QUAT_NORMALIZE, i, o, n);
}
