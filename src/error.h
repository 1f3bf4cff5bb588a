/* Error reporting, the lowest layer: every other file reports through qb_fail. */
#ifndef QBATCH_ERROR_H
#define QBATCH_ERROR_H

#include "qbatch/qbatch.h"

/* Records a formatted message on ctx (or, with ctx NULL, in this thread's global slot) and
 * returns st, so a failure reads `return qb_fail(ctx, QB_ERR_..., "...", ...);`. */
qb_status qb_fail(qb_context *ctx, qb_status st, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* A fresh context id (qb_context_create), never reused in the process. */
unsigned long long qb_context_next_id(void);

#endif /* QBATCH_ERROR_H */
