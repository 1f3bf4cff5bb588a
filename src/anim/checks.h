/*
 * The animation jobs' checks, table-driven like the core's (src/check.c): each job lists
 * the pointers it requires and the per-element fields it reads, and one loop of each kind
 * checks them, so every message has one shape:
 *   "<fn>: <name> is NULL"                       (qb_check_required)
 *   "<fn>: <element>: <field> <reason>"          (qb_check_fields)
 * where <element> names the track and key, the joint (and instance) or the vertex.
 */
#ifndef QBATCH_ANIM_CHECKS_H
#define QBATCH_ANIM_CHECKS_H

#include <stddef.h>
#include <stdint.h>

#include "../context.h"

typedef struct {
    const void *p;
    const char *name;
} qb_required;

/* QB_OK, or QB_ERR_INVALID_ARGUMENT naming the first NULL pointer of the list. Inline: with
 * the list a constant of the caller's, the compiler reduces it to one test a pointer. */
static inline qb_status qb_check_required(qb_context *ctx, const char *fn, const qb_required *r, size_t n)
{
    for (size_t k = 0; k < n; k++)
        if (!r[k].p) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %s is NULL", fn, r[k].name);
    return QB_OK;
}

typedef enum {
    QB_FIELD_UNIT_QUAT,    /* finite, | |q| - 1 | within the context's unit tolerance */
    QB_FIELD_NONZERO_QUAT, /* finite and not zero (the callee normalises it) */
    QB_FIELD_FINITE,       /* every component finite */
    QB_FIELD_POSITIVE,     /* finite and every component > 0 (a scale, or per-axis scales) */
    QB_FIELD_NONZERO,      /* finite and every component != 0 (per-axis scales of a pose, which
                            * may mirror but not collapse an axis) */
    QB_FIELD_INCREASING,   /* finite and > the previous element's (key times) */
} qb_field_kind;

/* One field of n elements: `count` floats an element, component k of element i at
 * (const char *)c[k] + i * stride. A field whose c[0] is NULL is absent (not checked). */
typedef struct {
    const char *name; /* "rotation", "position", ... */
    qb_field_kind kind;
    int count;
    const float *c[4];
    size_t stride; /* bytes */
} qb_field;

/* Writes the name of element i ("track 3 key 7", "joint 2 instance 5", "vertex 9"). */
typedef void (*qb_element_namer)(char *buf, size_t len, size_t i, const void *arg);

/* QB_OK, or QB_ERR_INVALID_INPUT naming the first bad element (elements outer, fields in
 * table order inner). */
qb_status qb_check_fields(qb_context *ctx, const char *fn, const qb_field *f, size_t nf, size_t n,
                          qb_element_namer name, const void *arg);

/* Sampling times: QB_OK, or QB_ERR_INVALID_INPUT naming the first non-finite times[i]. */
qb_status qb_check_times(qb_context *ctx, const char *fn, const float *times, size_t n);

/* A skeleton of J > 0 joints (int16 parents: at most 32768) in N > 0 instances whose arrays
 * of 64-byte elements stay addressable: QB_OK or QB_ERR_INVALID_ARGUMENT. */
qb_status qb_check_skeleton_size(qb_context *ctx, const char *fn, size_t J, size_t N);

/* Parents of a skeleton of J joints in topological order, -1 <= parents[j] < j: QB_OK, or
 * QB_ERR_INVALID_INPUT naming the first joint that breaks it. */
qb_status qb_check_parents(qb_context *ctx, const char *fn, const int16_t *parents, size_t J);

/* A qb_element_namer for element e of the (joint j, instance i) layout e = j N + i, arg
 * pointing to N (size_t): "joint j instance i". */
void qb_name_joint_instance(char *buf, size_t len, size_t e, const void *instances);

/* The fields of a pose: rotation (unit), translation (finite), scale (finite, if present). */
void qb_pose_fields(qb_const_pose_soa p, qb_field f[3]);
/* The fields of a "3" pose: rotation (unit), translation (finite), per-axis scale (finite
 * and non-zero), the last two where present. */
void qb_pose3_fields(qb_const_pose3_soa p, qb_field f[3]);

/* The pointers of a "3" pose named `what` ("local", "out"): the four rotation arrays are
 * required; translation and scale are all three arrays or none (x NULL). QB_OK, or
 * QB_ERR_INVALID_ARGUMENT naming the missing array. */
qb_status qb_check_pose3_arrays(qb_context *ctx, const char *fn, const char *what, qb_const_pose3_soa p);
/* The component names of the poses the jobs take ("local.rotation.x", ...), and the 7
 * rotation and translation pointers of pose p with those names, for qb_check_required;
 * returns 7. */
extern const char *const qb_names_local[7], *const qb_names_model[7], *const qb_names_inverse_bind[7];
static inline size_t qb_pose_required(const char *const names[7], qb_const_pose_soa p, qb_required *r)
{
    const void *c[] = {p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w,
                       p.translation.x, p.translation.y, p.translation.z};
    for (size_t k = 0; k < 7; k++) r[k] = (qb_required){c[k], names[k]};
    return 7;
}

#endif /* QBATCH_ANIM_CHECKS_H */
