/* The animation jobs' table-driven checks (checks.h). */
#include <math.h>
#include <stdio.h>

#include "../check.h"
#include "checks.h"

#define AT(f, k, i) (*(const float *)((const char *)(f)->c[k] + (i) * (f)->stride))

/* why element i of field f is refused (NULL: accepted); detail gets what follows the reason */
static const char *field_bad(const qb_field *f, size_t i, float tol, char *detail, size_t len)
{
    float v[4];
    double measure = 0;
    for (int k = 0; k < f->count; k++) v[k] = AT(f, k, i);
    static const qb_in_kind as_core[] = {[QB_FIELD_UNIT_QUAT] = QB_IN_QUAT,
                                         [QB_FIELD_NONZERO_QUAT] = QB_IN_QUAT_ANY,
                                         [QB_FIELD_FINITE] = QB_IN_VEC3,
                                         [QB_FIELD_POSITIVE] = QB_IN_SCALAR,
                                         [QB_FIELD_NONZERO] = QB_IN_VEC3,
                                         [QB_FIELD_INCREASING] = QB_IN_SCALAR};
    const char *why = qb_check_element(as_core[f->kind], v, f->count, tol, &measure);
    *detail = 0;
    if (why) return why;
    for (int k = 0; k < f->count && (f->kind == QB_FIELD_POSITIVE || f->kind == QB_FIELD_NONZERO); k++) {
        if (f->kind == QB_FIELD_POSITIVE ? v[k] > 0 : v[k] != 0) continue;
        if (f->count == 1) snprintf(detail, len, " (%g)", (double)v[k]);
        else snprintf(detail, len, " (%c = %g)", "xyzw"[k], (double)v[k]);
        return f->kind == QB_FIELD_POSITIVE ? "is not positive" : "has a zero component";
    }
    if (f->kind == QB_FIELD_INCREASING && i > 0 && !(v[0] > AT(f, 0, i - 1))) {
        float p = AT(f, 0, i - 1);
        snprintf(detail, len, " %.9g is %s the previous one, %.9g", (double)v[0],
                 v[0] == p ? "equal to" : "before", (double)p);
        return "";
    }
    return NULL;
}

qb_status qb_check_fields(qb_context *ctx, const char *fn, const qb_field *f, size_t nf, size_t n,
                          qb_element_namer name, const void *arg)
{
    for (size_t i = 0; i < n; i++)
        for (size_t k = 0; k < nf; k++) {
            if (!f[k].c[0]) continue;
            char detail[96];
            const char *why = field_bad(&f[k], i, ctx->unit_tolerance, detail, sizeof detail);
            if (!why) continue;
            char el[96];
            name(el, sizeof el, i, arg);
            return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: %s: %s%s%s%s", fn, el, f[k].name,
                           *why ? " " : "", why, detail);
        }
    return QB_OK;
}

qb_status qb_check_times(qb_context *ctx, const char *fn, const float *times, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!isfinite(times[i]))
            return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: times[%zu] = %g is not finite", fn, i,
                           (double)times[i]);
    return QB_OK;
}

qb_status qb_check_skeleton_size(qb_context *ctx, const char *fn, size_t J, size_t N)
{
    if (J > 32768)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %zu joints (int16 parents allow 32768)", fn, J);
    size_t JN; /* the product's overflow and bound without a division (slow) */
    if (__builtin_mul_overflow(J, N, &JN) || JN > SIZE_MAX / 64)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %zu joints x %zu instances is too large", fn, J, N);
    return QB_OK;
}

qb_status qb_check_parents(qb_context *ctx, const char *fn, const int16_t *parents, size_t J)
{
    /* one pass without branches (the compiler vectorises it), the message's pass only on failure */
    int bad = 0;
    for (size_t j = 0; j < J; j++) bad |= (parents[j] < -1) | (parents[j] >= (int)j);
    for (size_t j = 0; bad && j < J; j++)
        if (parents[j] < -1 || parents[j] >= (int)j)
            return qb_fail(ctx, QB_ERR_INVALID_INPUT,
                           "%s: joint %zu: parent %d is not in [-1, %zu) (parents must come first)",
                           fn, j, parents[j], j);
    return QB_OK;
}

void qb_name_joint_instance(char *buf, size_t len, size_t e, const void *instances)
{
    size_t N = *(const size_t *)instances;
    snprintf(buf, len, "joint %zu instance %zu", e / N, e % N);
}

void qb_pose_fields(qb_const_pose_soa p, qb_field f[3])
{
    f[0] = (qb_field){"rotation", QB_FIELD_UNIT_QUAT, 4,
                      {p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w}, sizeof(float)};
    f[1] = (qb_field){"translation", QB_FIELD_FINITE, 3,
                      {p.translation.x, p.translation.y, p.translation.z}, sizeof(float)};
    f[2] = (qb_field){"scale", QB_FIELD_FINITE, 1, {p.scale}, sizeof(float)};
}

void qb_pose3_fields(qb_const_pose3_soa p, qb_field f[3])
{
    f[0] = (qb_field){"rotation", QB_FIELD_UNIT_QUAT, 4,
                      {p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w}, sizeof(float)};
    f[1] = (qb_field){"translation", QB_FIELD_FINITE, 3,
                      {p.translation.x, p.translation.y, p.translation.z}, sizeof(float)};
    f[2] = (qb_field){"scale", QB_FIELD_NONZERO, 3, {p.scale.x, p.scale.y, p.scale.z}, sizeof(float)};
}

qb_status qb_check_pose3_arrays(qb_context *ctx, const char *fn, const char *what, qb_const_pose3_soa p)
{
    const float *r[4] = {p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w};
    for (int k = 0; k < 4; k++)
        if (!r[k]) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %s.rotation.%c is NULL", fn, what, "xyzw"[k]);
    const qb_const_vec3_soa *v[2] = {&p.translation, &p.scale};
    static const char *const vn[2] = {"translation", "scale"};
    for (int g = 0; g < 2; g++)
        if (v[g]->x && (!v[g]->y || !v[g]->z))
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                           "%s: %s.%s.x is set but y or z is NULL (all three or none)", fn, what, vn[g]);
    return QB_OK;
}

#define POSE_NAMES(w)                                                                          \
    {w ".rotation.x", w ".rotation.y", w ".rotation.z", w ".rotation.w", w ".translation.x",      \
     w ".translation.y", w ".translation.z"}
const char *const qb_names_local[7] = POSE_NAMES("local");
const char *const qb_names_model[7] = POSE_NAMES("model");
const char *const qb_names_inverse_bind[7] = POSE_NAMES("inverse_bind");
