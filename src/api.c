/*
 * The public operations: argument checks, optional input checks (src/check.c), then the
 * context's executor (src/backend.h). Every operation goes through run().
 */
#include "check.h"
#include "euler_seq.h"

/* checked: the streams in the caller's order, for the input checks and their messages (the
 * Euler ops run on a permutation of them) */
static qb_status run_as(qb_context *ctx, qb_op op, const qb_streams *s, const qb_streams *checked, size_t n)
{
    if (!ctx)
        return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "qb_%s: ctx is NULL", qb_op_descs[op].name);
    if (n == 0) return QB_OK;
    qb_status st = qb_check_args(ctx, op, s, n);
    if (st != QB_OK) return st;
    if (ctx->check_inputs && (st = qb_check_inputs(ctx, op, checked, n)) != QB_OK) return st;
    return ctx->exec->run(ctx, op, s, n);
}

static qb_status run(qb_context *ctx, qb_op op, const qb_streams *s, size_t n) { return run_as(ctx, op, s, s, n); }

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

qb_status qb_quat_conjugate(qb_context *ctx, qb_const_quat_soa q, qb_quat_soa out, size_t n)
{
    qb_streams s = {{IN_Q(q)}, {OUT_Q(out)}};
    return run(ctx, QB_OP_QUAT_CONJUGATE, &s, n);
}

qb_status qb_quat_log(qb_context *ctx, qb_const_quat_soa q, qb_vec3_soa rotvec, size_t n)
{
    qb_streams s = {{IN_Q(q)}, {rotvec.x, rotvec.y, rotvec.z}};
    return run(ctx, QB_OP_QUAT_LOG, &s, n);
}

qb_status qb_quat_exp(qb_context *ctx, qb_const_vec3_soa rotvec, qb_quat_soa out, size_t n)
{
    qb_streams s = {{rotvec.x, rotvec.y, rotvec.z}, {OUT_Q(out)}};
    return run(ctx, QB_OP_QUAT_EXP, &s, n);
}

qb_status qb_quat_interp_lie(qb_context *ctx, qb_const_quat_soa q0, qb_const_quat_soa q1,
                             const float *t, qb_quat_soa out, size_t n)
{
    qb_streams s = {{IN_Q(q0), IN_Q(q1), t}, {OUT_Q(out)}};
    return run(ctx, QB_OP_QUAT_INTERP_LIE, &s, n);
}

qb_status qb_quat_from_euler(qb_context *ctx, const char *seq, qb_const_vec3_soa angles,
                             qb_quat_soa out, size_t n)
{
    qb_euler_plan p;
    qb_status st = qb_euler_plan_checked(ctx, "quat_from_euler", seq, &p);
    if (st != QB_OK) return st;
    const float *a[3] = {angles.x, angles.y, angles.z};
    float *o[3] = {out.x, out.y, out.z};
    qb_streams s = {{a[p.angle[0]], a[p.angle[1]], a[p.angle[2]]},
                    {o[p.slot[0]], o[p.slot[1]], o[p.slot[2]], out.w}};
    qb_streams as_given = {{angles.x, angles.y, angles.z}, {0}};
    return run_as(ctx, p.from, &s, &as_given, n);
}

qb_status qb_quat_to_euler(qb_context *ctx, const char *seq, qb_const_quat_soa q,
                           qb_vec3_soa angles, size_t n)
{
    qb_euler_plan p;
    qb_status st = qb_euler_plan_checked(ctx, "quat_to_euler", seq, &p);
    if (st != QB_OK) return st;
    const float *c[3] = {q.x, q.y, q.z};
    float *a[3] = {angles.x, angles.y, angles.z};
    qb_streams s = {{c[p.slot[0]], c[p.slot[1]], c[p.slot[2]], q.w},
                    {a[p.angle[0]], a[p.angle[1]], a[p.angle[2]]}};
    qb_streams as_given = {{IN_Q(q)}, {0}};
    return run_as(ctx, p.to, &s, &as_given, n);
}
