/*
 * Skinning palettes from a model pose and the inverse bind pose, per joint (J is small:
 * one scalar pass in double, rounded once, serves every backend):
 *   composed transform  (q, t, s) = (qm qb, tm + sm R(qm) tb, sm sb)
 *   LBS matrix          [s R(q) | t], R(q) the rotation matrix of docs/maths.md
 *   DQS dual quaternion real = q, dual = (1/2) (t, 0) q (Kavan et al. 2007, section 3)
 * and from affine 3x4 model matrices (qb_local_to_model_affine), the same way:
 *   LBS matrix          [Am | tm] [Ab | tb] = [Am Ab | Am tb + tm]
 *   DQS dual quaternion of a rigid [A | t]: q from A by Shepperd's method (docs/maths.md
 *                       item 7), then the dual part as above
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../check.h"
#include "../ref/quat_double.h"
#include "checks.h"

typedef struct {
    double q[4], t[3], s;
} transform;

static transform compose(const qb_const_pose_soa *m, const qb_const_pose_soa *b, size_t j)
{
    transform c;
    double a[4] = {m->rotation.x[j], m->rotation.y[j], m->rotation.z[j], m->rotation.w[j]};
    double r[4] = {b->rotation.x[j], b->rotation.y[j], b->rotation.z[j], b->rotation.w[j]};
    double bt[3] = {b->translation.x[j], b->translation.y[j], b->translation.z[j]}, rt[3];
    double sm = m->scale ? m->scale[j] : 1.0, sb = b->scale ? b->scale[j] : 1.0;
    qb_dquat_mul(a, r, c.q);
    qb_dquat_rot(a, bt, rt);
    c.t[0] = m->translation.x[j] + sm * rt[0];
    c.t[1] = m->translation.y[j] + sm * rt[1];
    c.t[2] = m->translation.z[j] + sm * rt[2];
    c.s = sm * sb;
    return c;
}

static void emit_matrix(const transform *c, float *o)
{
    double x = c->q[0], y = c->q[1], z = c->q[2], w = c->q[3];
    double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                   2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                   2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
    for (int r = 0; r < 3; r++) {
        for (int k = 0; k < 3; k++) o[4 * r + k] = (float)(c->s * R[3 * r + k]);
        o[4 * r + 3] = (float)c->t[r];
    }
}

/* dual = 1/2 (t, 0) q: vector part (w t + t x v) / 2, scalar part -(t . v) / 2 */
static void emit_dual_quat(const transform *c, float *o)
{
    const double *q = c->q, *t = c->t;
    for (int k = 0; k < 4; k++) o[k] = (float)q[k];
    o[4] = (float)(0.5 * (q[3] * t[0] + t[1] * q[2] - t[2] * q[1]));
    o[5] = (float)(0.5 * (q[3] * t[1] + t[2] * q[0] - t[0] * q[2]));
    o[6] = (float)(0.5 * (q[3] * t[2] + t[0] * q[1] - t[1] * q[0]));
    o[7] = (float)(-0.5 * (t[0] * q[0] + t[1] * q[1] + t[2] * q[2]));
}

static void model_joint(char *buf, size_t len, size_t j, const void *what)
{
    snprintf(buf, len, "%s joint %zu", (const char *)what, j);
}

/* the checks both palettes share, then a 3x4 matrix (12 floats) or, rigid, a dual
 * quaternion (8 floats) a joint */
static qb_status palette(qb_context *ctx, const char *fn, qb_const_pose_soa model,
                         qb_const_pose_soa inverse_bind, size_t J, float *out, int rigid)
{
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "%s: ctx is NULL", fn);
    if (J == 0) return QB_OK;
    qb_status st;
    qb_required req[15] = {{out, "out"}};
    size_t nr = 1;
    nr += qb_pose_required(qb_names_model, model, req + nr);
    nr += qb_pose_required(qb_names_inverse_bind, inverse_bind, req + nr);
    if ((st = qb_check_required(ctx, fn, req, nr))) return st;
    if (ctx->check_inputs) {
        qb_field f[3];
        qb_pose_fields(model, f);
        if ((st = qb_check_fields(ctx, fn, f, 3, J, model_joint, "model"))) return st;
        qb_pose_fields(inverse_bind, f);
        if ((st = qb_check_fields(ctx, fn, f, 3, J, model_joint, "inverse_bind"))) return st;
    }
    /* dual quaternions are rigid: checked up front, so that nothing is written on failure */
    for (size_t j = 0; rigid && j < J; j++) {
        double s = (model.scale ? model.scale[j] : 1.0) * (inverse_bind.scale ? inverse_bind.scale[j] : 1.0);
        if (!(fabs(s - 1.0) <= 1e-3))
            return qb_fail(ctx, QB_ERR_INVALID_INPUT,
                           "%s: joint %zu: composed scale %g is not 1 (dual quaternions are rigid)", fn, j, s);
    }
    for (size_t j = 0; j < J; j++) {
        transform c = compose(&model, &inverse_bind, j);
        if (rigid) emit_dual_quat(&c, out + 8 * j);
        else emit_matrix(&c, out + 12 * j);
    }
    return QB_OK;
}

qb_status qb_palette_matrices(qb_context *ctx, qb_const_pose_soa model, qb_const_pose_soa inverse_bind,
                              size_t joint_count, float *out)
{
    return palette(ctx, "qb_palette_matrices", model, inverse_bind, joint_count, out, 0);
}

qb_status qb_palette_dual_quats(qb_context *ctx, qb_const_pose_soa model, qb_const_pose_soa inverse_bind,
                                size_t joint_count, float *out)
{
    return palette(ctx, "qb_palette_dual_quats", model, inverse_bind, joint_count, out, 1);
}

/* ---- from affine matrices ------------------------------------------------------------------ */

typedef struct {
    const char *what; /* "model ", "inverse_bind " or "" */
    size_t at;        /* the index of element 0 */
} matrix_ref;

static void matrix_name(char *buf, size_t len, size_t i, const void *arg)
{
    const matrix_ref *m = arg;
    snprintf(buf, len, "%smatrix %zu", m->what, m->at + i);
}

/* check_inputs: matrices [at, at + n) of m finite, naming the first bad one */
static qb_status check_matrices(qb_context *ctx, const char *fn, const char *what, const float *m, size_t at,
                                size_t n)
{
    const float *b = m + 12 * at;
    const size_t stride = 12 * sizeof(float);
    const qb_field rows[3] = {{"row 0", QB_FIELD_FINITE, 4, {b, b + 1, b + 2, b + 3}, stride},
                              {"row 1", QB_FIELD_FINITE, 4, {b + 4, b + 5, b + 6, b + 7}, stride},
                              {"row 2", QB_FIELD_FINITE, 4, {b + 8, b + 9, b + 10, b + 11}, stride}};
    matrix_ref r = {what, at};
    return qb_check_fields(ctx, fn, rows, 3, n, matrix_name, &r);
}

qb_status qb_palette_matrices_affine(qb_context *ctx, const float *model, size_t joint_count,
                                     const uint16_t *remap, const float *inverse_bind, size_t count,
                                     float *out)
{
    static const char fn[] = "qb_palette_matrices_affine";
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "%s: ctx is NULL", fn);
    if (count == 0) return QB_OK;
    qb_status st;
    const qb_required req[] = {{model, "model"}, {inverse_bind, "inverse_bind"}, {out, "out"}};
    if ((st = qb_check_required(ctx, fn, req, 3))) return st;
    if (!remap && count > joint_count)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                       "%s: count %zu exceeds joint_count %zu (remap NULL reads model[b])", fn, count, joint_count);
    for (size_t b = 0; remap && b < count; b++)
        if (remap[b] >= joint_count)
            return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: remap[%zu] = %u is not below joint_count %zu", fn, b,
                           (unsigned)remap[b], joint_count);
    if (ctx->check_inputs) {
        for (size_t b = 0; b < count; b++)
            if ((st = check_matrices(ctx, fn, "model ", model, remap ? remap[b] : b, 1))) return st;
        if ((st = check_matrices(ctx, fn, "inverse_bind ", inverse_bind, 0, count))) return st;
    }
    for (size_t b = 0; b < count; b++) {
        const float *M = model + 12 * (size_t)(remap ? remap[b] : b), *B = inverse_bind + 12 * b;
        float *o = out + 12 * b;
        for (int r = 0; r < 3; r++) {
            const float *mr = M + 4 * r;
            for (int k = 0; k < 4; k++) {
                double v = (double)mr[0] * B[k] + (double)mr[1] * B[4 + k] + (double)mr[2] * B[8 + k];
                o[4 * r + k] = (float)(k == 3 ? v + mr[3] : v);
            }
        }
    }
    return QB_OK;
}

qb_status qb_palette_dual_quats_from_matrices(qb_context *ctx, const float *matrices, size_t count,
                                              float *out)
{
    static const char fn[] = "qb_palette_dual_quats_from_matrices";
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "%s: ctx is NULL", fn);
    if (count == 0) return QB_OK;
    qb_status st;
    const qb_required req[] = {{matrices, "matrices"}, {out, "out"}};
    if ((st = qb_check_required(ctx, fn, req, 2))) return st;
    if (ctx->check_inputs && (st = check_matrices(ctx, fn, "", matrices, 0, count))) return st;
    /* dual quaternions are rigid: every A a rotation, checked up front so that nothing is
     * written on failure (the core's matrix classifier: max |A^T A - I| entry > 2 tol, or
     * det A < 0, with tol 1e-3) */
    for (size_t b = 0; b < count; b++) {
        float A[9];
        for (int r = 0; r < 3; r++)
            for (int k = 0; k < 3; k++) A[3 * r + k] = matrices[12 * b + 4 * (size_t)r + (size_t)k];
        double measure = 0;
        const char *why = qb_check_element(QB_IN_MAT3, A, 9, 1e-3f, &measure);
        if (why)
            return qb_fail(ctx, QB_ERR_INVALID_INPUT,
                           "%s: matrix %zu: A %s (%s %.3g; dual quaternions carry rotation and "
                           "translation only: max |A^T A - I| entry <= 2e-3, det A > 0)",
                           fn, b, why, strstr(why, "det") ? "det" : "max |A^T A - I| entry", measure);
    }
    for (size_t b = 0; b < count; b++) {
        const float *M = matrices + 12 * b;
        double A[9], q[4];
        for (int r = 0; r < 3; r++)
            for (int k = 0; k < 3; k++) A[3 * r + k] = M[4 * r + k];
        qb_dmat3_to_quat(A, q);
        double inv = 1.0 / sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if (q[3] < 0) inv = -inv; /* w >= 0, as qb_mat3_to_quat gives it */
        transform c = {{q[0] * inv, q[1] * inv, q[2] * inv, q[3] * inv}, {M[3], M[7], M[11]}, 1.0};
        emit_dual_quat(&c, out + 8 * b);
    }
    return QB_OK;
}
