/* Euler sequences: scipy's seq strings mapped onto the canonical kernels of src/simd/euler.h. */
#ifndef QBATCH_EULER_SEQ_H
#define QBATCH_EULER_SEQ_H

#include "ops.h"

typedef struct {
    qb_op from, to;  /* the kernel instances: from_euler, to_euler */
    int slot[3];     /* the quaternion component (0 x, 1 y, 2 z) in canonical slot i, j, k */
    int angle[3];    /* the angles' component (0 first, ...) in canonical angle slot a, b, c */
} qb_euler_plan;

/* Fills p from seq and returns 1, or returns 0 when seq is not a sequence (or NULL). */
int qb_euler_plan_of(const char *seq, qb_euler_plan *p);
/* The same for public function qb_<fn>: QB_OK, or QB_ERR_INVALID_ARGUMENT naming seq (or ctx). */
qb_status qb_euler_plan_checked(qb_context *ctx, const char *fn, const char *seq, qb_euler_plan *p);

#endif /* QBATCH_EULER_SEQ_H */
