/* Contexts: options, the backend's tables (src/dispatch.c), names, versions, allocation. */
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>

#include "context.h"
#include "dispatch.h"

static const char *const backend_names[QB_BACKEND_COUNT] = {"auto", "scalar", "sse41",
                                                            "avx2", "avx512", "opencl"};

const char *qb_backend_name(qb_backend b)
{
    return (unsigned)b < QB_BACKEND_COUNT ? backend_names[b] : "unknown";
}

int qb_backend_from_name(const char *name)
{
    if (!name) return -1;
    for (int i = 0; i < QB_BACKEND_COUNT; i++)
        if (!strcasecmp(name, backend_names[i])) return i;
    return -1;
}

static int online_cores(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (int)n : 1;
}

qb_status qb_context_create(const qb_options *opts, qb_context **out)
{
    static const qb_options zero;
    if (!out) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "qb_context_create: out is NULL");
    *out = NULL;
    const qb_options *o = opts ? opts : &zero;
    if ((unsigned)o->backend >= QB_BACKEND_COUNT)
        return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT,
                       "qb_context_create: backend %d is not a qb_backend (0..%d)", (int)o->backend,
                       QB_BACKEND_COUNT - 1);
    if (o->accuracy != QB_ACCURACY_HIGH && o->accuracy != QB_ACCURACY_FAST)
        return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT,
                       "qb_context_create: accuracy %d is not QB_ACCURACY_HIGH (0) or FAST (1)",
                       (int)o->accuracy);
    if (o->threads < QB_THREADS_ALL)
        return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT,
                       "qb_context_create: threads %d: use 0 or 1 (one thread), N > 1, or "
                       "QB_THREADS_ALL (-1)", o->threads);
    for (int k = 0; k < (int)(sizeof o->reserved / sizeof o->reserved[0]); k++)
        if (o->reserved[k])
            return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT,
                           "qb_context_create: reserved[%d] is %d; the reserved fields must be zero "
                           "(zero the struct, or initialise it by field names)", k, o->reserved[k]);
    if (!(o->unit_tolerance >= 0.0f && o->unit_tolerance < 1.0f))
        return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT,
                       "qb_context_create: unit_tolerance %g must be in [0, 1) (0: default 1e-3)",
                       (double)o->unit_tolerance);

    qb_backend b = o->backend;
    if (b == QB_BACKEND_AUTO) {
        const char *e = getenv("QBATCH_BACKEND");
        if (e && *e) {
            int v = qb_backend_from_name(e);
            if (v < 0)
                return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT,
                               "QBATCH_BACKEND=%s is not a backend: use auto, scalar, sse41, avx2, "
                               "avx512 or opencl", e);
            b = (qb_backend)v;
        }
        if (b == QB_BACKEND_AUTO) b = qb_backend_best();
    }
    if (b != QB_BACKEND_OPENCL) { /* OpenCL's create below says what it lacks */
        const char *why = qb_backend_unavailable(b);
        if (why)
            return qb_fail(NULL, QB_ERR_UNSUPPORTED, "backend %s cannot run here: %s",
                           qb_backend_name(b), why);
    }

    qb_context *ctx = calloc(1, sizeof *ctx);
    if (!ctx) return qb_fail(NULL, QB_ERR_OUT_OF_MEMORY, "qb_context_create: out of memory");
    pthread_mutex_init(&ctx->err_lock, NULL);
    ctx->id = qb_context_next_id();
    ctx->backend = b;
    ctx->accuracy = o->accuracy;
    ctx->threads = o->threads == QB_THREADS_ALL ? online_cores() : (o->threads > 1 ? o->threads : 1);
    ctx->check_inputs = o->check_inputs != 0;
    ctx->unit_tolerance = o->unit_tolerance > 0.0f ? o->unit_tolerance : 1e-3f;
    qb_backend_tables tab = qb_backend_tables_of(b);
    ctx->table = tab.kernels, ctx->anim = tab.anim, ctx->exec = tab.exec;
    if (ctx->exec->create) {
        qb_status st = ctx->exec->create(ctx, o);
        if (st != QB_OK) {
            qb_fail(NULL, st, "%s", ctx->err); /* keep the reason after ctx is gone */
            qb_context_destroy(ctx);
            return st;
        }
    }
    *out = ctx;
    return QB_OK;
}

void qb_context_destroy(qb_context *ctx)
{
    if (!ctx) return;
    if (ctx->exec && ctx->exec->destroy) ctx->exec->destroy(ctx);
    pthread_mutex_destroy(&ctx->err_lock);
    free(ctx);
}

qb_backend qb_context_backend(const qb_context *ctx) { return ctx ? ctx->backend : QB_BACKEND_AUTO; }
qb_accuracy qb_context_accuracy(const qb_context *ctx) { return ctx ? ctx->accuracy : QB_ACCURACY_HIGH; }
int qb_context_threads(const qb_context *ctx) { return ctx ? ctx->threads : 0; }

int qb_version(void) { return QB_VERSION; }

const char *qb_version_string(void)
{
#define QB_STR2(x) #x
#define QB_STR(x) QB_STR2(x)
    return QB_STR(QB_VERSION_MAJOR) "." QB_STR(QB_VERSION_MINOR) "." QB_STR(QB_VERSION_PATCH);
}

void *qb_aligned_alloc(size_t bytes)
{
    void *p = NULL;
    if (posix_memalign(&p, 64, bytes ? bytes : 64) != 0) return NULL;
    return p;
}

void qb_aligned_free(void *p) { free(p); }
