/* Argument and input checks (check.c): the core's from src/ops.h's table, and the element
 * classifier the animation checks (src/anim/checks.c) share. */
#ifndef QBATCH_CHECK_H
#define QBATCH_CHECK_H

#include "context.h"

/* Arguments of a core call: n, NULL streams, overlaps (in place must be the very same array). */
qb_status qb_check_args(qb_context *ctx, qb_op op, const qb_streams *s, size_t n);
/* Inputs of a core call: QB_OK, or QB_ERR_INVALID_INPUT with the first bad element named. */
qb_status qb_check_inputs(qb_context *ctx, qb_op op, const qb_streams *s, size_t n);

/* Why the k floats v of one element of this kind are refused (NULL: accepted); *measure gets
 * the norm (or orthonormality error, or determinant) the verdict came from. */
const char *qb_check_element(qb_in_kind kind, const float *v, int k, float tol, double *measure);

#endif /* QBATCH_CHECK_H */
