/*
 * The public operations: argument checks, optional input checks, the split across threads,
 * and the call into the context's backend. Every operation goes through run().
 */
#include <stdint.h>

#include "context.h"
#include "opencl/opencl.h"

#ifdef _OPENMP
#include <omp.h>
#endif

/* below this many elements per thread, a parallel region costs more than it saves */
#define QB_PAR_MIN 8192
/* thread shares start on multiples of this (cache lines of every stream stay with one thread) */
#define QB_PAR_ALIGN 64

typedef struct {
    uintptr_t lo, hi;
} range;

static range stream_range(const void *p, size_t n, unsigned stride)
{
    range r = {(uintptr_t)p, (uintptr_t)p + n * stride * sizeof(float)};
    return r;
}

/* Two streams may be the very same array (in place) or disjoint; anything else is refused. */
static int partial_overlap(range a, range b)
{
    if (a.lo == b.lo && a.hi == b.hi) return 0;
    return a.lo < b.hi && b.lo < a.hi;
}

static qb_status check_args(qb_context *ctx, qb_op op, const qb_streams *s, size_t n)
{
    const qb_op_desc *d = &qb_op_descs[op];
    if (n > SIZE_MAX / (16 * sizeof(float)))
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "qb_%s: n = %zu is too large", d->name, n);
    for (int k = 0; k < d->n_in; k++)
        if (!s->in[k])
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "qb_%s: %s is NULL with n = %zu", d->name,
                           d->in_names[k], n);
    for (int k = 0; k < d->n_out; k++)
        if (!s->out[k])
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "qb_%s: %s is NULL with n = %zu", d->name,
                           d->out_names[k], n);
    for (int k = 0; k < d->n_out; k++) {
        range o = stream_range(s->out[k], n, d->out_stride[k]);
        for (int j = 0; j < d->n_in; j++)
            if (partial_overlap(o, stream_range(s->in[j], n, d->in_stride[j])))
                return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                               "qb_%s: %s partially overlaps %s (in-place use must pass the very "
                               "same array)", d->name, d->out_names[k], d->in_names[j]);
        for (int j = 0; j < k; j++) {
            range o2 = stream_range(s->out[j], n, d->out_stride[j]);
            if (o.lo < o2.hi && o2.lo < o.hi)
                return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "qb_%s: outputs %s and %s overlap",
                               d->name, d->out_names[j], d->out_names[k]);
        }
    }
    return QB_OK;
}

static void offset_streams(qb_op op, const qb_streams *s, size_t begin, qb_streams *o)
{
    const qb_op_desc *d = &qb_op_descs[op];
    for (int k = 0; k < d->n_in; k++) o->in[k] = s->in[k] + begin * d->in_stride[k];
    for (int k = 0; k < d->n_out; k++) o->out[k] = s->out[k] + begin * d->out_stride[k];
}

static void run_cpu(const qb_context *ctx, qb_op op, const qb_streams *s, size_t n)
{
    qb_kernel f = ctx->table->fn[op][ctx->accuracy];
    int nt = ctx->threads;
    if (nt > 1 && n / (size_t)nt < QB_PAR_MIN) nt = (int)(n / QB_PAR_MIN) > 1 ? (int)(n / QB_PAR_MIN) : 1;
#ifdef _OPENMP
    if (nt > 1) {
#pragma omp parallel num_threads(nt)
        {
            size_t t = (size_t)omp_get_thread_num(), T = (size_t)omp_get_num_threads();
            size_t chunk = (n + T - 1) / T;
            chunk = (chunk + QB_PAR_ALIGN - 1) / QB_PAR_ALIGN * QB_PAR_ALIGN;
            size_t b = t * chunk, e = b + chunk < n ? b + chunk : n;
            if (b < e) {
                qb_streams part;
                offset_streams(op, s, b, &part);
                f(&part, e - b);
            }
        }
        return;
    }
#endif
    f(s, n);
}

static qb_status run(qb_context *ctx, qb_op op, const qb_streams *s, size_t n)
{
    if (!ctx)
        return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "qb_%s: ctx is NULL", qb_op_descs[op].name);
    if (n == 0) return QB_OK;
    qb_status st = check_args(ctx, op, s, n);
    if (st != QB_OK) return st;
    if (ctx->check_inputs && (st = qb_check_inputs(ctx, op, s, n)) != QB_OK) return st;
    if (ctx->backend == QB_BACKEND_OPENCL) return qb_opencl_run(ctx, op, s, n);
    run_cpu(ctx, op, s, n);
    return QB_OK;
}

#define IN_Q(q) q.x, q.y, q.z, q.w
#define OUT_Q(q) q.x, q.y, q.z, q.w

qb_status qb_slerp(qb_context *ctx, qb_const_quat_soa q0, qb_const_quat_soa q1, const float *t,
                   qb_quat_soa out, size_t n)
{
    qb_streams s = {{IN_Q(q0), IN_Q(q1), t}, {OUT_Q(out)}};
    return run(ctx, QB_OP_SLERP, &s, n);
}

qb_status qb_nlerp(qb_context *ctx, qb_const_quat_soa q0, qb_const_quat_soa q1, const float *t,
                   qb_quat_soa out, size_t n)
{
    qb_streams s = {{IN_Q(q0), IN_Q(q1), t}, {OUT_Q(out)}};
    return run(ctx, QB_OP_NLERP, &s, n);
}

qb_status qb_slerp_aos(qb_context *ctx, const float *q0, const float *q1, const float *t,
                       float *out, size_t n)
{
    qb_streams s = {{q0, q1, t}, {out}};
    return run(ctx, QB_OP_SLERP_AOS, &s, n);
}

qb_status qb_nlerp_aos(qb_context *ctx, const float *q0, const float *q1, const float *t,
                       float *out, size_t n)
{
    qb_streams s = {{q0, q1, t}, {out}};
    return run(ctx, QB_OP_NLERP_AOS, &s, n);
}

qb_status qb_rotate(qb_context *ctx, qb_const_quat_soa q, qb_const_vec3_soa p, qb_vec3_soa out,
                    size_t n)
{
    qb_streams s = {{IN_Q(q), p.x, p.y, p.z}, {out.x, out.y, out.z}};
    return run(ctx, QB_OP_ROTATE, &s, n);
}

qb_status qb_rotate_aos(qb_context *ctx, const float *q, const float *p, float *out, size_t n)
{
    qb_streams s = {{q, p}, {out}};
    return run(ctx, QB_OP_ROTATE_AOS, &s, n);
}

qb_status qb_quat_mul(qb_context *ctx, qb_const_quat_soa a, qb_const_quat_soa b, qb_quat_soa out,
                      size_t n)
{
    qb_streams s = {{IN_Q(a), IN_Q(b)}, {OUT_Q(out)}};
    return run(ctx, QB_OP_QUAT_MUL, &s, n);
}

qb_status qb_quat_to_mat3(qb_context *ctx, qb_const_quat_soa q, qb_mat3_soa out, size_t n)
{
    qb_streams s = {{IN_Q(q)}, {0}};
    for (int k = 0; k < 9; k++) s.out[k] = out.m[k];
    return run(ctx, QB_OP_QUAT_TO_MAT3, &s, n);
}

qb_status qb_mat3_to_quat(qb_context *ctx, qb_const_mat3_soa m, qb_quat_soa out, size_t n)
{
    qb_streams s = {{0}, {OUT_Q(out)}};
    for (int k = 0; k < 9; k++) s.in[k] = m.m[k];
    return run(ctx, QB_OP_MAT3_TO_QUAT, &s, n);
}

qb_status qb_axis_angle_to_quat(qb_context *ctx, qb_const_vec3_soa axis, const float *angle,
                                qb_quat_soa out, size_t n)
{
    qb_streams s = {{axis.x, axis.y, axis.z, angle}, {OUT_Q(out)}};
    return run(ctx, QB_OP_AXIS_ANGLE_TO_QUAT, &s, n);
}

qb_status qb_quat_normalize(qb_context *ctx, qb_const_quat_soa q, qb_quat_soa out, size_t n)
{
    qb_streams s = {{IN_Q(q)}, {OUT_Q(out)}};
    return run(ctx, QB_OP_QUAT_NORMALIZE, &s, n);
}
