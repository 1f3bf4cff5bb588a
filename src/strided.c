/*
 * The strided interleaved forms over the SoA kernels. A block of elements is gathered from the
 * strided arrays into packed SoA scratch, run through the op's kernel and scattered back, so
 * each element's result is bit-identical to the SoA call's, and an output may share an input's
 * element (a field of the same struct) since every input of a block is read before any of its
 * outputs is written. Input checks and the OpenCL backend take a staged path instead: the whole
 * inputs copied to packed arrays, the SoA call, the outputs copied back.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "parallel.h"
#include "strided.h"

#define BLOCK 256          /* elements a block: every stream's scratch in L1 */
#define GRAIN_STRIDED 8192 /* the fewest elements a thread takes */

static size_t stride_of(const qb_sview *v)
{
    return v->stride ? v->stride : (size_t)v->comps * sizeof(float);
}

static long long floordiv(long long a, long long b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

/* Whether views a and b over n elements share a byte, leaving out element i of a with
 * element i of b where same_ok (an output written over its own element's inputs). */
static int clash(const qb_sview *a, const qb_sview *b, size_t n, int same_ok)
{
    size_t sa = stride_of(a), sb = stride_of(b), ca = (size_t)a->comps * 4, cb = (size_t)b->comps * 4;
    uintptr_t alo = (uintptr_t)a->data, blo = (uintptr_t)b->data;
    uintptr_t ahi = alo + (n - 1) * sa + ca, bhi = blo + (n - 1) * sb + cb;
    if (ahi <= blo || bhi <= alo) return 0;
    if (sa != sb) return 1;
    /* equal strides S, d = b - a: a's element i meets b's element i + k where
     * -cb < d + k S < ca; look for such a k in [-(n - 1), n - 1] */
    long long S = (long long)sa, d = (long long)(blo - alo);
    long long lo = -(long long)cb - d, hi = (long long)ca - d; /* k S in (lo, hi) */
    long long kmin = floordiv(lo, S) + 1, kmax = -floordiv(-hi, S) - 1;
    long long nn = (long long)n - 1;
    if (kmin < -nn) kmin = -nn;
    if (kmax > nn) kmax = nn;
    if (kmin > kmax) return 0;
    return !(same_ok && kmin == 0 && kmax == 0);
}

static qb_status check_views(qb_context *ctx, const char *fn, const qb_strided_call *c, size_t n)
{
    if (n > SIZE_MAX / (64 * sizeof(float)))
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "qb_%s: n = %zu is too large", fn, n);
    for (int io = 0; io < 2; io++)
        for (int v = 0; v < (io ? c->n_out : c->n_in); v++) {
            const qb_sview *w = io ? &c->out[v] : &c->in[v];
            if (!w->data)
                return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "qb_%s: %s is NULL with n = %zu", fn, w->name, n);
            if (w->stride && (w->stride % sizeof(float) || w->stride < (size_t)w->comps * sizeof(float)))
                return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                               "qb_%s: %s's stride %zu is not a multiple of 4 bytes of at least %d "
                               "(its %d floats)", fn, w->name, w->stride, w->comps * 4, w->comps);
            if (w->stride > SIZE_MAX / 2 / (n ? n : 1))
                return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "qb_%s: %s's stride %zu is too large for n = %zu",
                               fn, w->name, w->stride, n);
        }
    for (int o = 0; o < c->n_out; o++) {
        for (int i = 0; i < c->n_in; i++)
            if (clash(&c->out[o], &c->in[i], n, 1))
                return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                               "qb_%s: %s overlaps %s beyond its own elements (an output may share "
                               "only its own element's bytes with an input)", fn, c->out[o].name,
                               c->in[i].name);
        for (int p = 0; p < o; p++)
            if (clash(&c->out[o], &c->out[p], n, 0))
                return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "qb_%s: outputs %s and %s overlap", fn,
                               c->out[p].name, c->out[o].name);
    }
    return QB_OK;
}

/* One view's fields to or from their SoA streams, element by element (a record's floats are
 * adjacent, so one pass over the records): stream[c] is component c's stream. */
#define COPY_VIEW(C, rec, dir)                                                                 \
    for (size_t i = 0; i < m; i++, rec += st)                                                  \
        for (int c = 0; c < C; c++)                                                            \
            dir;
static void gather_view(const char *rec, size_t st, int comps, float *const *str, size_t m)
{
    const float *f;
#define IN_OP (f = (const float *)(const void *)rec, str[c][i] = f[c])
    switch (comps) {
    case 1: COPY_VIEW(1, rec, IN_OP) break;
    case 3: COPY_VIEW(3, rec, IN_OP) break;
    case 4: COPY_VIEW(4, rec, IN_OP) break;
    default: COPY_VIEW(comps, rec, IN_OP) break;
    }
#undef IN_OP
}
static void scatter_view(char *rec, size_t st, int comps, float *const *str, size_t m)
{
    float *f;
#define OUT_OP (f = (float *)(void *)rec, f[c] = str[c][i])
    switch (comps) {
    case 3: COPY_VIEW(3, rec, OUT_OP) break;
    case 4: COPY_VIEW(4, rec, OUT_OP) break;
    default: COPY_VIEW(comps, rec, OUT_OP) break;
    }
#undef OUT_OP
}

/* elements [b, b + m) of every input view into the op's SoA streams dst */
static void gather(const qb_strided_call *c, const qb_op_desc *d, size_t b, size_t m, float *const *dst)
{
    for (int v = 0; v < c->n_in; v++) {
        float *str[16] = {0};
        for (int k = 0; k < d->n_in; k++)
            if (c->in_map[k] >> 4 == v) str[c->in_map[k] & 15] = dst[k];
        size_t st = stride_of(&c->in[v]);
        gather_view((const char *)c->in[v].data + b * st, st, c->in[v].comps, str, m);
    }
}
static void scatter(const qb_strided_call *c, const qb_op_desc *d, size_t b, size_t m, float *const *src)
{
    for (int v = 0; v < c->n_out; v++) {
        float *str[16] = {0};
        for (int k = 0; k < d->n_out; k++)
            if (c->out_map[k] >> 4 == v) str[c->out_map[k] & 15] = src[k];
        size_t st = stride_of(&c->out[v]);
        scatter_view((char *)(uintptr_t)c->out[v].data + b * st, st, c->out[v].comps, str, m);
    }
}

typedef struct {
    const qb_strided_call *c;
    const qb_op_desc *d;
    qb_kernel f;
} block_arg;

static void run_blocks(void *arg, size_t b, size_t e)
{
    const block_arg *a = arg;
    float in[QB_MAX_IN][BLOCK], out[QB_MAX_OUT][BLOCK];
    qb_streams s;
    for (int k = 0; k < QB_MAX_IN; k++) s.in[k] = in[k];
    for (int k = 0; k < QB_MAX_OUT; k++) s.out[k] = out[k];
    for (size_t i = b; i < e; i += BLOCK) {
        size_t m = e - i < BLOCK ? e - i : BLOCK;
        gather(a->c, a->d, i, m, (float *const *)s.in);
        a->f(&s, m);
        scatter(a->c, a->d, i, m, s.out);
    }
}

/* packed copies of every stream, the SoA call (with its checks), the outputs copied back */
static qb_status run_staged(qb_context *ctx, qb_op op, const char *fn, const qb_strided_call *c, size_t n)
{
    const qb_op_desc *d = &qb_op_descs[op];
    float *buf = malloc((size_t)(d->n_in + d->n_out) * n * sizeof(float));
    if (!buf) return qb_fail(ctx, QB_ERR_OUT_OF_MEMORY, "qb_%s: out of memory staging %zu elements", fn, n);
    qb_streams s;
    for (int k = 0; k < d->n_in; k++) s.in[k] = buf + (size_t)k * n;
    for (int k = 0; k < d->n_out; k++) s.out[k] = buf + (size_t)(d->n_in + k) * n;
    gather(c, d, 0, n, (float *const *)s.in);
    qb_status st = QB_OK;
    if (ctx->check_inputs) st = qb_check_inputs(ctx, op, &s, n);
    if (st == QB_OK) st = ctx->exec->run(ctx, op, &s, n);
    if (st == QB_OK) scatter(c, d, 0, n, s.out);
    free(buf);
    return st;
}

qb_status qb_run_strided(qb_context *ctx, qb_op op, const char *fn, qb_strided_call *c, size_t n)
{
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "qb_%s: ctx is NULL", fn);
    if (n == 0) return QB_OK;
    qb_status st = check_views(ctx, fn, c, n);
    if (st != QB_OK) return st;
    if (ctx->check_inputs || !ctx->table) return run_staged(ctx, op, fn, c, n);
    block_arg a = {c, &qb_op_descs[op], ctx->table->fn[op][ctx->accuracy]};
    qb_parallel_for(ctx->threads, n, GRAIN_STRIDED, run_blocks, &a);
    return QB_OK;
}
