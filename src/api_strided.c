/*
 * The strided interleaved entry points (qbatch.h, "Strided interleaved arrays"): each names
 * its arrays as views and says which view and component feeds each SoA stream of its op;
 * src/strided.c checks and runs the rest.
 */
#include "euler_seq.h"
#include "strided.h"

/* views in stream order, each feeding its comps streams in component order */
static void add_in(qb_strided_call *c, qb_strided v, int comps, const char *name)
{
    int k0 = 0;
    for (int i = 0; i < c->n_in; i++) k0 += c->in[i].comps;
    for (int j = 0; j < comps; j++) c->in_map[k0 + j] = (unsigned char)(c->n_in * 16 + j);
    c->in[c->n_in++] = (qb_sview){v.data, v.stride, comps, name};
}
static void add_out(qb_strided_call *c, qb_strided_out v, int comps, const char *name)
{
    int k0 = 0;
    for (int i = 0; i < c->n_out; i++) k0 += c->out[i].comps;
    for (int j = 0; j < comps; j++) c->out_map[k0 + j] = (unsigned char)(c->n_out * 16 + j);
    c->out[c->n_out++] = (qb_sview){v.data, v.stride, comps, name};
}

#define RUN(op, fn) return qb_run_strided(ctx, op, fn, &c, n)

qb_status qb_slerp_strided(qb_context *ctx, qb_strided q0, qb_strided q1, qb_strided t, qb_strided_out out,
                           size_t n)
{
    qb_strided_call c = {0};
    add_in(&c, q0, 4, "q0"), add_in(&c, q1, 4, "q1"), add_in(&c, t, 1, "t"), add_out(&c, out, 4, "out");
    RUN(QB_OP_SLERP, "slerp_strided");
}

qb_status qb_nlerp_strided(qb_context *ctx, qb_strided q0, qb_strided q1, qb_strided t, qb_strided_out out,
                           size_t n)
{
    qb_strided_call c = {0};
    add_in(&c, q0, 4, "q0"), add_in(&c, q1, 4, "q1"), add_in(&c, t, 1, "t"), add_out(&c, out, 4, "out");
    RUN(QB_OP_NLERP, "nlerp_strided");
}

qb_status qb_quat_interp_lie_strided(qb_context *ctx, qb_strided q0, qb_strided q1, qb_strided t,
                                     qb_strided_out out, size_t n)
{
    qb_strided_call c = {0};
    add_in(&c, q0, 4, "q0"), add_in(&c, q1, 4, "q1"), add_in(&c, t, 1, "t"), add_out(&c, out, 4, "out");
    RUN(QB_OP_QUAT_INTERP_LIE, "quat_interp_lie_strided");
}

qb_status qb_rotate_strided(qb_context *ctx, qb_strided q, qb_strided p, qb_strided_out out, size_t n)
{
    qb_strided_call c = {0};
    add_in(&c, q, 4, "q"), add_in(&c, p, 3, "p"), add_out(&c, out, 3, "out");
    RUN(QB_OP_ROTATE, "rotate_strided");
}

qb_status qb_quat_mul_strided(qb_context *ctx, qb_strided a, qb_strided b, qb_strided_out out, size_t n)
{
    qb_strided_call c = {0};
    add_in(&c, a, 4, "a"), add_in(&c, b, 4, "b"), add_out(&c, out, 4, "out");
    RUN(QB_OP_QUAT_MUL, "quat_mul_strided");
}

/* one input view and one output view */
static qb_status unary(qb_context *ctx, qb_op op, const char *fn, qb_strided in, int cin, const char *in_name,
                       qb_strided_out out, int cout, const char *out_name, size_t n)
{
    qb_strided_call c = {0};
    add_in(&c, in, cin, in_name), add_out(&c, out, cout, out_name);
    RUN(op, fn);
}

qb_status qb_quat_to_mat3_strided(qb_context *ctx, qb_strided q, qb_strided_out m, size_t n)
{
    return unary(ctx, QB_OP_QUAT_TO_MAT3, "quat_to_mat3_strided", q, 4, "q", m, 9, "m", n);
}

qb_status qb_mat3_to_quat_strided(qb_context *ctx, qb_strided m, qb_strided_out out, size_t n)
{
    return unary(ctx, QB_OP_MAT3_TO_QUAT, "mat3_to_quat_strided", m, 9, "m", out, 4, "out", n);
}

qb_status qb_quat_normalize_strided(qb_context *ctx, qb_strided q, qb_strided_out out, size_t n)
{
    return unary(ctx, QB_OP_QUAT_NORMALIZE, "quat_normalize_strided", q, 4, "q", out, 4, "out", n);
}

qb_status qb_quat_conjugate_strided(qb_context *ctx, qb_strided q, qb_strided_out out, size_t n)
{
    return unary(ctx, QB_OP_QUAT_CONJUGATE, "quat_conjugate_strided", q, 4, "q", out, 4, "out", n);
}

qb_status qb_quat_log_strided(qb_context *ctx, qb_strided q, qb_strided_out rotvec, size_t n)
{
    return unary(ctx, QB_OP_QUAT_LOG, "quat_log_strided", q, 4, "q", rotvec, 3, "rotvec", n);
}

qb_status qb_quat_exp_strided(qb_context *ctx, qb_strided rotvec, qb_strided_out out, size_t n)
{
    return unary(ctx, QB_OP_QUAT_EXP, "quat_exp_strided", rotvec, 3, "rotvec", out, 4, "out", n);
}

qb_status qb_axis_angle_to_quat_strided(qb_context *ctx, qb_strided axis, qb_strided angle, qb_strided_out out,
                                        size_t n)
{
    qb_strided_call c = {0};
    add_in(&c, axis, 3, "axis"), add_in(&c, angle, 1, "angle"), add_out(&c, out, 4, "out");
    RUN(QB_OP_AXIS_ANGLE_TO_QUAT, "axis_angle_to_quat_strided");
}

qb_status qb_quat_from_euler_strided(qb_context *ctx, const char *seq, qb_strided angles, qb_strided_out out,
                                     size_t n)
{
    qb_euler_plan p;
    qb_status st = qb_euler_plan_checked(ctx, "quat_from_euler_strided", seq, &p);
    if (st != QB_OK) return st;
    qb_strided_call c = {0};
    add_in(&c, angles, 3, "angles"), add_out(&c, out, 4, "out");
    for (int k = 0; k < 3; k++) c.in_map[k] = (unsigned char)p.angle[k], c.out_map[k] = (unsigned char)p.slot[k];
    RUN(p.from, "quat_from_euler_strided");
}

qb_status qb_quat_to_euler_strided(qb_context *ctx, const char *seq, qb_strided q, qb_strided_out angles,
                                   size_t n)
{
    qb_euler_plan p;
    qb_status st = qb_euler_plan_checked(ctx, "quat_to_euler_strided", seq, &p);
    if (st != QB_OK) return st;
    qb_strided_call c = {0};
    add_in(&c, q, 4, "q"), add_out(&c, angles, 3, "angles");
    for (int k = 0; k < 3; k++) c.in_map[k] = (unsigned char)p.slot[k], c.out_map[k] = (unsigned char)p.angle[k];
    RUN(p.to, "quat_to_euler_strided");
}
