/* Argument and input checks, the core's from src/ops.h's table (the argument checks here,
 * the input checks and the element classifier the animation checks share in check.c). */
#ifndef QBATCH_CHECK_H
#define QBATCH_CHECK_H

#include <stdint.h>

#include "context.h"

/* a stream's bytes, [lo, hi) */
typedef struct {
    uintptr_t lo, hi;
} qb_range;

static inline qb_range qb_stream_range(const void *p, size_t n, unsigned stride)
{
    qb_range r = {(uintptr_t)p, (uintptr_t)p + n * stride * sizeof(float)};
    return r;
}

/* Two streams may be the very same array (in place) or disjoint; anything else is refused. */
static inline int qb_partial_overlap(qb_range a, qb_range b)
{
    if (a.lo == b.lo && a.hi == b.hi) return 0;
    return a.lo < b.hi && b.lo < a.hi;
}

/* Arguments of a core call: n, NULL streams, overlaps (in place must be the very same array).
 * Inline, so that each public wrapper's constant op unrolls the loops over its streams. */
static inline __attribute__((always_inline)) qb_status qb_check_args(qb_context *ctx, qb_op op,
                                                                    const qb_streams *s, size_t n)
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
        qb_range o = qb_stream_range(s->out[k], n, d->out_stride[k]);
        for (int j = 0; j < d->n_in; j++)
            if (qb_partial_overlap(o, qb_stream_range(s->in[j], n, d->in_stride[j])))
                return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                               "qb_%s: %s partially overlaps %s (in-place use must pass the very "
                               "same array)", d->name, d->out_names[k], d->in_names[j]);
        for (int j = 0; j < k; j++) {
            qb_range o2 = qb_stream_range(s->out[j], n, d->out_stride[j]);
            if (o.lo < o2.hi && o2.lo < o.hi)
                return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "qb_%s: outputs %s and %s overlap",
                               d->name, d->out_names[j], d->out_names[k]);
        }
    }
    return QB_OK;
}

/* Inputs of a core call: QB_OK, or QB_ERR_INVALID_INPUT with the first bad element named. */
qb_status qb_check_inputs(qb_context *ctx, qb_op op, const qb_streams *s, size_t n);

/* Why the k floats v of one element of this kind are refused (NULL: accepted); *measure gets
 * the norm (or orthonormality error, or determinant) the verdict came from. */
const char *qb_check_element(qb_in_kind kind, const float *v, int k, float tol, double *measure);

#endif /* QBATCH_CHECK_H */
