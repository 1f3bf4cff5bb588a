/* The context object and the error reporting every layer uses. */
#ifndef QBATCH_CONTEXT_H
#define QBATCH_CONTEXT_H

#include <pthread.h>

#include "ops.h"

struct qb_opencl; /* src/opencl/opencl.c */

struct qb_context {
    qb_backend backend;
    qb_accuracy accuracy;
    int threads;
    int check_inputs;
    float unit_tolerance;
    const qb_kernel_table *table; /* CPU backends */
    struct qb_opencl *cl;         /* OPENCL backend */
    pthread_mutex_t err_lock;
    char err[1024];
};

/* Records a formatted message on ctx (or, with ctx NULL, in this thread's global slot) and
 * returns st, so a failure reads `return qb_fail(ctx, QB_ERR_..., "...", ...);`. */
qb_status qb_fail(qb_context *ctx, qb_status st, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* CPU features and tables (dispatch.c) */
enum { QB_CPU_SSE41 = 1, QB_CPU_AVX2 = 2, QB_CPU_AVX512 = 4 };
unsigned qb_cpu_features(void);
const qb_kernel_table *qb_cpu_table(qb_backend b);
/* why backend b cannot run here, or NULL if it can */
const char *qb_cpu_unavailable_reason(qb_backend b);

/* Input checks (check.c): QB_OK, or QB_ERR_INVALID_INPUT with the first bad element named. */
qb_status qb_check_inputs(qb_context *ctx, qb_op op, const qb_streams *s, size_t n);

#endif /* QBATCH_CONTEXT_H */
