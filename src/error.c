/* Error messages: on the context, or in a per-thread slot where there is none. */
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "context.h"

static _Thread_local char global_err[1024];

/* This thread's last failure on a context, by the context's id (an address may be reused by a
 * later context, an id is not): threads failing on one context at once each read their own. */
static _Thread_local struct {
    unsigned long long id;
    char msg[1024];
} mine;

unsigned long long qb_context_next_id(void)
{
    static _Atomic unsigned long long next = 1;
    return next++;
}

qb_status qb_fail(qb_context *ctx, qb_status st, const char *fmt, ...)
{
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (ctx) {
        pthread_mutex_lock(&ctx->err_lock);
        memcpy(ctx->err, buf, sizeof buf);
        pthread_mutex_unlock(&ctx->err_lock);
        memcpy(mine.msg, buf, sizeof buf);
        mine.id = ctx->id;
    } else {
        memcpy(global_err, buf, sizeof buf);
    }
    return st;
}

const char *qb_last_error_global(void) { return global_err; }

const char *qb_context_last_error(const qb_context *ctx)
{
    if (!ctx) return "qb_context_last_error: ctx is NULL";
    return mine.id == ctx->id ? mine.msg : ctx->err;
}

const char *qb_status_string(qb_status s)
{
    switch (s) {
    case QB_OK: return "ok";
    case QB_ERR_INVALID_ARGUMENT: return "invalid argument";
    case QB_ERR_UNSUPPORTED: return "unsupported";
    case QB_ERR_OUT_OF_MEMORY: return "out of memory";
    case QB_ERR_OPENCL: return "OpenCL error";
    case QB_ERR_INVALID_INPUT: return "invalid input";
    }
    return "unknown status";
}
