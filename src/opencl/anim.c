/*
 * The animation paths on the OpenCL device: skinning (kernels/skin.cl, one vertex a
 * work-item), batched local to model (kernels/l2m.cl, one instance a work-item), clip
 * sampling (kernels/sample.cl, one lane a work-item) and pose blending (kernels/blend.cl, one
 * element a work-item, from staged copies).
 *
 * The caller's streams (joint indices, weights, positions, normals and their outputs; the
 * pose arrays) become as few buffers as the byte ranges they span: overlapping ranges merge,
 * so an interleaved vertex array is one buffer and its fields offsets into it. On host-unified devices (PoCL)
 * the buffers are the caller's memory itself (CL_MEM_USE_HOST_PTR, no copy); on discrete
 * devices every range is staged to the device, outputs included (the bytes of an AoS vertex
 * the kernel does not write must come back unchanged), and the output ranges are read back.
 * Calls hold the context's lock, as the operations do (src/opencl/ops.c).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cl_internal.h"

/* the streams, in kernel argument order: joints, weights, positions, normals, out positions,
 * out normals (x, y, z each) */
enum { S_J, S_W, S_P, S_N = S_P + 3, S_O = S_N + 3, S_M = S_O + 3, S_COUNT = S_M + 3 };
/* pool slots: one a region (at most one a stream), then the palette */
enum { SLOT_PALETTE = S_COUNT };

static const char *const skin_names[2] = {"qb_skin_lbs", "qb_skin_dqs"};

typedef struct {
    const char *ptr[S_COUNT]; /* stream base (NULL: absent) */
    size_t stride[S_COUNT];   /* bytes from one vertex to the next */
    size_t elem[S_COUNT];     /* bytes read or written at each vertex */
} skin_streams;

/* A kernel's arguments set in order; the first failure is kept and the rest skipped. */
typedef struct {
    cl_kernel k;
    cl_uint n;
    cl_int err;
} arglist;
static void arg(arglist *a, size_t size, const void *p)
{
    if (a->err == CL_SUCCESS) a->err = clSetKernelArg(a->k, a->n++, size, p);
}
static void arg_mem(arglist *a, const cl_mem *m) { arg(a, sizeof(cl_mem), *m ? m : NULL); } /* NULL: a null buffer */

/* Sets every argument of kernel k (see QB_SKIN_ARGS in kernels/skin.cl). */
static cl_int set_args(cl_kernel k, cl_mem pal, cl_uint pal_stride, cl_uint maxj, cl_int K, cl_ulong n,
                       const cl_mem *mem, const cl_ulong *off, const size_t *stride, cl_int has_n)
{
    arglist a = {k, 0, CL_SUCCESS};
    arg_mem(&a, &pal);
    arg(&a, sizeof pal_stride, &pal_stride);
    arg(&a, sizeof maxj, &maxj);
    arg(&a, sizeof K, &K);
    arg(&a, sizeof n, &n);
    for (int s = S_J; s <= S_W; s++) {
        cl_ulong2 v = {{off[s], stride[s]}};
        arg_mem(&a, &mem[s]);
        arg(&a, sizeof v, &v);
    }
    for (int g = S_P; g < S_COUNT; g += 3) {
        cl_ulong4 v = {{off[g], off[g + 1], off[g + 2], stride[g]}};
        arg_mem(&a, &mem[g]);
        arg_mem(&a, &mem[g + 1]);
        arg_mem(&a, &mem[g + 2]);
        arg(&a, sizeof v, &v);
        if (g == S_N) arg(&a, sizeof has_n, &has_n);
    }
    return a.err;
}

/* empty launches (n = 0) of a kernel whose arguments are set, at both of PoCL's grid sizes */
static qb_status warm(qb_context *ctx, cl_kernel k, const char *name, size_t local)
{
    struct qb_opencl *cl = ctx->cl;
    static const size_t warm_items[] = {1, (size_t)1 << 16};
    for (int w = 0; w < 2; w++) {
        size_t global = (warm_items[w] + local - 1) / local * local;
        cl_event ev;
        cl_int err = clEnqueueNDRangeKernel(cl->queue, k, 1, NULL, &global, &local, 0, NULL, &ev);
        if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clEnqueueNDRangeKernel", err, name);
        double t;
        qb_status st = qb_cl_wait_event(ctx, ev, name, &t);
        if (st != QB_OK) return st;
    }
    return QB_OK;
}

static cl_int set_l2m_args(cl_kernel k, cl_mem par, cl_uint J, cl_ulong N, const cl_mem *mem, const cl_ulong *off,
                           cl_int has_s)
{
    arglist a = {k, 0, CL_SUCCESS};
    arg_mem(&a, &par);
    arg(&a, sizeof J, &J);
    arg(&a, sizeof N, &N);
    for (int g = 0; g < 16; g += 8) {
        cl_ulong8 o;
        for (int q = 0; q < 8; q++) {
            arg_mem(&a, &mem[g + q]);
            o.s[q] = off[g + q];
        }
        arg(&a, sizeof o, &o);
    }
    arg(&a, sizeof has_s, &has_s);
    return a.err;
}

_Static_assert(QB_INTERP_SLERP == 1 && QB_INTERP_SPLINE == 2 && QB_ACCURACY_FAST == 1 && QB_KEY_RECORD == 8 &&
                   QB_SPLINE_RECORD == 24,
               "kernels/sample.cl repeats these constants");

static cl_int set_sample_args(cl_kernel k, const qb_sample_job *j, cl_mem clip, const cl_ulong *co, cl_uint tbase,
                              cl_ulong n, cl_mem times, cl_float P, cl_mem cursor, const cl_mem *om, const cl_ulong *oo,
                              cl_ulong ostride)
{
    const qb_clip *c = j->clip;
    arglist a = {k, 0, CL_SUCCESS};
    cl_ulong8 co8, oo8;
    for (int q = 0; q < 8; q++) co8.s[q] = co[q], oo8.s[q] = oo[q];
    cl_int ts = j->track_stride, tms = j->time_stride, loop = j->loop, interp = j->interp, acc = j->accuracy;
    cl_float dur = j->duration;
    cl_uint maxk = (cl_uint)(c->keys ? c->keys - 1 : 0);
    cl_int cflags = (c->has_t ? 1 : 0) | (c->has_s ? 2 : 0), has_out = (j->out_t[0] ? 1 : 0) | (j->out_s ? 2 : 0);
    arg_mem(&a, &clip);
    arg(&a, sizeof co8, &co8);
    arg(&a, sizeof tbase, &tbase);
    arg(&a, sizeof ts, &ts);
    arg(&a, sizeof n, &n);
    arg_mem(&a, &times);
    arg(&a, sizeof tms, &tms);
    arg(&a, sizeof loop, &loop);
    arg(&a, sizeof dur, &dur);
    arg(&a, sizeof interp, &interp);
    arg(&a, sizeof acc, &acc);
    arg(&a, sizeof P, &P);
    arg(&a, sizeof maxk, &maxk);
    arg(&a, sizeof cflags, &cflags);
    arg_mem(&a, &cursor);
    for (int q = 0; q < 8; q++) arg_mem(&a, &om[q]);
    arg(&a, sizeof oo8, &oo8);
    arg(&a, sizeof ostride, &ostride);
    arg(&a, sizeof has_out, &has_out);
    return a.err;
}

static cl_int set_blend_args(cl_kernel k, cl_mem in, cl_mem desc, cl_uint nl, cl_uint na, cl_ulong rows, cl_ulong lanes,
                             cl_int crowd, cl_float thr, cl_mem out, cl_int out_flags)
{
    arglist a = {k, 0, CL_SUCCESS};
    arg_mem(&a, &in);
    arg_mem(&a, &desc);
    arg(&a, sizeof nl, &nl);
    arg(&a, sizeof na, &na);
    arg(&a, sizeof rows, &rows);
    arg(&a, sizeof lanes, &lanes);
    arg(&a, sizeof crowd, &crowd);
    arg(&a, sizeof thr, &thr);
    arg_mem(&a, &out);
    arg(&a, sizeof out_flags, &out_flags);
    return a.err;
}

qb_status qb_cl_anim_setup(qb_context *ctx)
{
    struct qb_opencl *cl = ctx->cl;
    cl_int err;
    /* PoCL's CPU device vectorises a work-group across its work-items: 64 of them fill
     * 16-lane vectors with room for its loop; GPUs want a few warps */
    cl->anim_local = (cl->dev.type & CL_DEVICE_TYPE_CPU) ? 64 : 128;
    for (int k = 0; k < 2; k++) {
        cl->skin_kernel[k] = clCreateKernel(cl->anim_program, skin_names[k], &err);
        if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clCreateKernel", err, skin_names[k]);
        size_t maxwg = 0;
        if (clGetKernelWorkGroupInfo(cl->skin_kernel[k], cl->dev.device, CL_KERNEL_WORK_GROUP_SIZE, sizeof maxwg,
                                     &maxwg, NULL) == CL_SUCCESS && maxwg && cl->anim_local > maxwg)
            cl->anim_local = maxwg;
    }
    /* empty launches, as for the operations: PoCL finishes compiling at the first enqueue,
     * which belongs to the build */
    cl_mem none[S_COUNT + 2] = {0};
    cl_ulong off[S_COUNT + 2] = {0};
    size_t stride[S_COUNT] = {0};
    for (int k = 0; k < 2; k++) {
        err = set_args(cl->skin_kernel[k], NULL, 0, 0, 0, 0, none, off, stride, 0);
        if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clSetKernelArg", err, skin_names[k]);
        qb_status st = warm(ctx, cl->skin_kernel[k], skin_names[k], cl->anim_local);
        if (st != QB_OK) return st;
    }
    cl->l2m_kernel = clCreateKernel(cl->anim_program, "qb_l2m_batch", &err);
    if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clCreateKernel", err, "qb_l2m_batch");
    err = set_l2m_args(cl->l2m_kernel, NULL, 0, 0, none, off, 0);
    if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clSetKernelArg", err, "qb_l2m_batch");
    qb_status st = warm(ctx, cl->l2m_kernel, "qb_l2m_batch", cl->anim_local);
    if (st != QB_OK) return st;
    cl->sample_kernel = clCreateKernel(cl->anim_program, "qb_sample", &err);
    if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clCreateKernel", err, "qb_sample");
    static const qb_clip empty_clip = {0};
    static const float zero_time = 0.0f;
    qb_sample_job ej = {.clip = &empty_clip, .time = &zero_time};
    err = set_sample_args(cl->sample_kernel, &ej, NULL, off, 0, 0, NULL, 0.0f, NULL, none, off, 0);
    if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clSetKernelArg", err, "qb_sample");
    if ((st = warm(ctx, cl->sample_kernel, "qb_sample", cl->anim_local)) != QB_OK) return st;
    cl->blend_kernel = clCreateKernel(cl->anim_program, "qb_blend", &err);
    if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clCreateKernel", err, "qb_blend");
    err = set_blend_args(cl->blend_kernel, NULL, NULL, 0, 0, 0, 0, 0, 0.1f, NULL, 0);
    if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clSetKernelArg", err, "qb_blend");
    return warm(ctx, cl->blend_kernel, "qb_blend", cl->anim_local);
}

typedef struct {
    const char *lo, *hi;
    int out;
} range;

static int by_lo(const void *a, const void *b)
{
    const range *x = a, *y = b;
    return x->lo < y->lo ? -1 : x->lo > y->lo;
}

/* A set of host byte ranges bound to device buffers for one launch. */
enum { MAX_RANGES = 18 };
_Static_assert(MAX_RANGES <= QB_MAX_IN + QB_MAX_OUT && SLOT_PALETTE < QB_MAX_IN + QB_MAX_OUT,
               "the ranges and the palette take the context's staging-pool slots");
typedef struct {
    range rg[MAX_RANGES];
    cl_mem buf[MAX_RANGES];
    int n;
} bound;

/* Merges the ranges (sorted, overlapping ones joined; `out` where any is written) and makes
 * their buffers: the host memory itself on unified devices, staged copies elsewhere (pool
 * slots 0.., outputs uploaded too: the bytes the kernel does not write come back unchanged). */
static qb_status bind_ranges(qb_context *ctx, range *rg, int nr, bound *bd)
{
    struct qb_opencl *cl = ctx->cl;
    qsort(rg, (size_t)nr, sizeof *rg, by_lo);
    bd->n = 0;
    for (int i = 0; i < nr; i++) {
        if (bd->n && rg[i].lo < bd->rg[bd->n - 1].hi) {
            range *last = &bd->rg[bd->n - 1];
            if (rg[i].hi > last->hi) last->hi = rg[i].hi;
            last->out |= rg[i].out;
        } else {
            bd->rg[bd->n++] = rg[i];
        }
    }
    memset(bd->buf, 0, sizeof bd->buf);
    cl_int err = CL_SUCCESS;
    for (int r = 0; r < bd->n; r++) {
        size_t bytes = (size_t)(bd->rg[r].hi - bd->rg[r].lo);
        if (cl->unified) {
            cl_mem_flags f = (bd->rg[r].out ? CL_MEM_READ_WRITE : CL_MEM_READ_ONLY) | CL_MEM_USE_HOST_PTR;
            bd->buf[r] = clCreateBuffer(cl->context, f, bytes, (void *)bd->rg[r].lo, &err);
            if (err != CL_SUCCESS) {
                bd->buf[r] = NULL;
                return qb_cl_fail(ctx, "clCreateBuffer", err, "CL_MEM_USE_HOST_PTR on a host array");
            }
        } else {
            qb_status st = qb_cl_pool_get(ctx, r, bytes, &bd->buf[r]);
            if (st != QB_OK) return st;
            err = clEnqueueWriteBuffer(cl->queue, bd->buf[r], CL_FALSE, 0, bytes, bd->rg[r].lo, 0, NULL, NULL);
            if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clEnqueueWriteBuffer", err, "a host array");
        }
    }
    return QB_OK;
}

/* the buffer holding host address p, and p's offset in it */
static void locate(const bound *bd, const void *p, cl_mem *mem, cl_ulong *off)
{
    *mem = NULL, *off = 0;
    for (int r = 0; r < bd->n; r++)
        if ((const char *)p >= bd->rg[r].lo && (const char *)p < bd->rg[r].hi)
            *mem = bd->buf[r], *off = (cl_ulong)((const char *)p - bd->rg[r].lo);
}

/* Launches kernel k (arguments set) on n x n2 work-items in groups of `local` x 1, brings the output
 * ranges back (map/unmap queued behind it, or read), waits, releases: the kernel's status
 * and time in *kt. st: an earlier failure (nothing is launched then, all is released). */
static qb_status run_bound(qb_context *ctx, qb_status st, cl_kernel k, const char *name, size_t n, size_t n2,
                           size_t local, bound *bd, double *kt)
{
    struct qb_opencl *cl = ctx->cl;
    cl_event ev = NULL;
    cl_int err;
    if (st == QB_OK) {
        size_t global[2] = {(n + local - 1) / local * local, n2}, loc[2] = {local, 1};
        err = clEnqueueNDRangeKernel(cl->queue, k, 2, NULL, global, loc, 0, NULL, &ev);
        if (err != CL_SUCCESS) ev = NULL, st = qb_cl_fail(ctx, "clEnqueueNDRangeKernel", err, name);
    }
    for (int r = 0; r < bd->n && st == QB_OK; r++) {
        if (!bd->rg[r].out) continue;
        size_t bytes = (size_t)(bd->rg[r].hi - bd->rg[r].lo);
        if (cl->unified) {
            void *p = clEnqueueMapBuffer(cl->queue, bd->buf[r], CL_FALSE, CL_MAP_READ, 0, bytes, 0, NULL, NULL, &err);
            if (err == CL_SUCCESS) err = clEnqueueUnmapMemObject(cl->queue, bd->buf[r], p, 0, NULL, NULL);
            if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clEnqueueMapBuffer", err, name);
        } else {
            err = clEnqueueReadBuffer(cl->queue, bd->buf[r], CL_TRUE, 0, bytes, (void *)bd->rg[r].lo, 0, NULL, NULL);
            if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clEnqueueReadBuffer", err, name);
        }
    }
    err = clFinish(cl->queue);
    if (err != CL_SUCCESS && st == QB_OK) st = qb_cl_fail(ctx, "clFinish", err, NULL);
    if (ev) {
        qb_status ks = qb_cl_wait_event(ctx, ev, name, kt);
        if (st == QB_OK) st = ks;
    }
    if (cl->unified)
        for (int r = 0; r < bd->n; r++)
            if (bd->buf[r]) clReleaseMemObject(bd->buf[r]);
    return st;
}

/* Vertices [b, b + m) of the streams: their byte ranges merged into buffers, one launch. */
static qb_status skin_chunk(qb_context *ctx, int dqs, const qb_skin_job *j, const skin_streams *ss, cl_mem pal,
                            size_t b, size_t m, double *kt)
{
    struct qb_opencl *cl = ctx->cl;
    range rg[S_COUNT];
    int nr = 0;
    for (int s = 0; s < S_COUNT; s++)
        if (ss->ptr[s]) {
            const char *lo = ss->ptr[s] + b * ss->stride[s];
            rg[nr++] = (range){lo, lo + (m - 1) * ss->stride[s] + ss->elem[s], s >= S_O};
        }
    bound bd;
    qb_status st = bind_ranges(ctx, rg, nr, &bd);
    cl_mem mem[S_COUNT] = {0};
    cl_ulong off[S_COUNT] = {0};
    for (int s = 0; s < S_COUNT; s++)
        if (ss->ptr[s]) locate(&bd, ss->ptr[s] + b * ss->stride[s], &mem[s], &off[s]);
    if (st == QB_OK) {
        cl_int err = set_args(cl->skin_kernel[dqs], pal, (cl_uint)j->pal_stride, (cl_uint)(j->joints - 1),
                              (cl_int)j->k, (cl_ulong)m, mem, off, ss->stride, j->nrm[0] != NULL);
        if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clSetKernelArg", err, skin_names[dqs]);
    }
    return run_bound(ctx, st, cl->skin_kernel[dqs], skin_names[dqs], m, 1, cl->anim_local, &bd, kt);
}

qb_status qb_opencl_skin(qb_context *ctx, int dqs, const qb_skin_job *j, size_t n)
{
    struct qb_opencl *cl = ctx->cl;
    if (!cl) return qb_fail(ctx, QB_ERR_UNSUPPORTED, "OpenCL backend: context has no OpenCL state");
    skin_streams ss = {{0}, {0}, {0}};
    const size_t K = (size_t)j->k;
    ss.ptr[S_J] = (const char *)j->jidx, ss.stride[S_J] = j->jstride, ss.elem[S_J] = 2 * K;
    ss.ptr[S_W] = (const char *)j->w, ss.stride[S_W] = j->wstride, ss.elem[S_W] = 4 * K;
    for (int c = 0; c < 3; c++) {
        ss.ptr[S_P + c] = (const char *)j->p[c], ss.stride[S_P + c] = j->pstride;
        ss.ptr[S_O + c] = (const char *)j->op[c], ss.stride[S_O + c] = j->opstride;
        if (j->nrm[0]) {
            ss.ptr[S_N + c] = (const char *)j->nrm[c], ss.stride[S_N + c] = j->nstride;
            ss.ptr[S_M + c] = (const char *)j->on[c], ss.stride[S_M + c] = j->onstride;
        }
        ss.elem[S_P + c] = ss.elem[S_N + c] = ss.elem[S_O + c] = ss.elem[S_M + c] = sizeof(float);
    }
    /* chunks of vertices whose every range fits one allocation */
    size_t widest = 4;
    for (int s = 0; s < S_COUNT; s++)
        if (ss.ptr[s] && ss.stride[s] + ss.elem[s] > widest) widest = ss.stride[s] + ss.elem[s];
    size_t chunk = (size_t)(cl->max_alloc / widest);
    if (chunk > 1024) chunk -= chunk % 1024;
    if (chunk == 0) chunk = 1;

    double t0 = qb_cl_now(), kernel = 0;
    pthread_mutex_lock(&cl->lock);
    const size_t pal_bytes = j->joints * j->pal_stride * sizeof(float);
    cl_mem pal = NULL;
    qb_status st = QB_OK;
    cl_int err = CL_SUCCESS;
    if (cl->unified) {
        pal = clCreateBuffer(cl->context, CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR, pal_bytes, (void *)j->palette, &err);
        if (err != CL_SUCCESS) pal = NULL, st = qb_cl_fail(ctx, "clCreateBuffer", err, "the palette");
    } else if ((st = qb_cl_pool_get(ctx, SLOT_PALETTE, pal_bytes, &pal)) == QB_OK) {
        err = clEnqueueWriteBuffer(cl->queue, pal, CL_FALSE, 0, pal_bytes, j->palette, 0, NULL, NULL);
        if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clEnqueueWriteBuffer", err, "the palette");
    }
    for (size_t b = 0; b < n && st == QB_OK; b += chunk) {
        double kt = 0;
        st = skin_chunk(ctx, dqs, j, &ss, pal, b, n - b < chunk ? n - b : chunk, &kt);
        kernel += kt;
    }
    if (cl->unified && pal) clReleaseMemObject(pal);
    if (st == QB_OK) {
        cl->last_kernel_seconds = kernel;
        cl->last_total_seconds = qb_cl_now() - t0;
    }
    pthread_mutex_unlock(&cl->lock);
    return st;
}

qb_status qb_opencl_l2m(qb_context *ctx, const qb_l2m_job *jb, size_t N)
{
    struct qb_opencl *cl = ctx->cl;
    if (!cl) return qb_fail(ctx, QB_ERR_UNSUPPORTED, "OpenCL backend: context has no OpenCL state");
    const size_t J = jb->joints, bytes = J * N * sizeof(float);
    if (bytes > cl->max_alloc)
        return qb_fail(ctx, QB_ERR_UNSUPPORTED,
                       "qb_local_to_model_batch: %zu joints x %zu instances (%zu bytes an array) exceed the "
                       "largest allocation of %s (%llu bytes); use a CPU context",
                       J, N, bytes, cl->dev.name, (unsigned long long)cl->max_alloc);
    /* streams: parents, then local and model rotation x y z w, translation x y z, scale */
    const void *ptr[17] = {jb->parents};
    for (int k = 0; k < 4; k++) ptr[1 + k] = jb->lr[k], ptr[9 + k] = jb->mr[k];
    for (int k = 0; k < 3; k++) ptr[5 + k] = jb->lt[k], ptr[13 + k] = jb->mt[k];
    ptr[8] = jb->ls, ptr[16] = jb->ms;
    range rg[17];
    int nr = 0;
    for (int s = 0; s < 17; s++)
        if (ptr[s]) rg[nr++] = (range){ptr[s], (const char *)ptr[s] + (s ? bytes : J * sizeof(int16_t)), s >= 9};
    double t0 = qb_cl_now(), kt = 0;
    pthread_mutex_lock(&cl->lock);
    bound bd;
    qb_status st = bind_ranges(ctx, rg, nr, &bd);
    cl_mem mem[17] = {0};
    cl_ulong off[17] = {0};
    for (int s = 0; s < 17; s++)
        if (ptr[s]) locate(&bd, ptr[s], &mem[s], &off[s]);
    if (st == QB_OK && off[0] != 0) /* parents are read from the start of their buffer */
        st = qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "qb_local_to_model_batch: parents overlap a pose array");
    if (st == QB_OK) {
        cl_int err = set_l2m_args(cl->l2m_kernel, mem[0], (cl_uint)J, (cl_ulong)N, mem + 1, off + 1, jb->ls != NULL);
        if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clSetKernelArg", err, "qb_l2m_batch");
    }
    st = run_bound(ctx, st, cl->l2m_kernel, "qb_l2m_batch", N, 1, cl->anim_local, &bd, &kt);
    if (st == QB_OK) {
        cl->last_kernel_seconds = kt;
        cl->last_total_seconds = qb_cl_now() - t0;
    }
    pthread_mutex_unlock(&cl->lock);
    return st;
}

/* ---- sampling ------------------------------------------------------------------------------ */

qb_status qb_opencl_sample(qb_context *ctx, const qb_sample_job *j, size_t n, size_t n2, size_t ostride)
{
    struct qb_opencl *cl = ctx->cl;
    if (!cl) return qb_fail(ctx, QB_ERR_UNSUPPORTED, "OpenCL backend: context has no OpenCL state");
    if (n == 0 || n2 == 0) return QB_OK;
    const qb_clip *c = j->clip;
    /* the binary search's first step, as the CPU kernels take it */
    float P = 0.0f;
    if (c->max_last >= 1.0f) {
        P = 1.0f;
        while (P * 2.0f <= c->max_last) P *= 2.0f;
    }
    /* ranges: the clip's block, the times, the cursor, the eight outputs */
    const float *clip_end = c->t_hi + c->tracks;
    const size_t span = (n2 - 1) * ostride + n; /* floats of each output */
    float *outs[8] = {j->out_r[0], j->out_r[1], j->out_r[2], j->out_r[3], j->out_t[0], j->out_t[1], j->out_t[2],
                      j->out_s};
    range rg[11];
    int nr = 0;
    rg[nr++] = (range){c->block, (const char *)clip_end, 0};
    rg[nr++] = (range){(const char *)j->time, (const char *)(j->time + (n - 1) * (size_t)j->time_stride + 1), 0};
    if (j->cursor) rg[nr++] = (range){(const char *)j->cursor, (const char *)(j->cursor + n), 1};
    for (int q = 0; q < 8; q++)
        if (outs[q]) rg[nr++] = (range){(const char *)outs[q], (const char *)(outs[q] + span), 1};
    double t0 = qb_cl_now(), kt = 0;
    pthread_mutex_lock(&cl->lock);
    bound bd;
    qb_status st = bind_ranges(ctx, rg, nr, &bd);
    cl_mem clip, times, cursor = NULL, om[8] = {0};
    cl_ulong cbase, toff, curoff = 0, oo[8] = {0}, co[8] = {0};
    locate(&bd, c->block, &clip, &cbase);
    const float *arrays[7] = {c->time, c->rec, c->spl, c->off, c->last, c->t_lo, c->t_hi};
    for (int q = 0; q < 7; q++) co[q] = cbase + (cl_ulong)((const char *)arrays[q] - (const char *)c->block);
    locate(&bd, j->time, &times, &toff);
    if (j->cursor) locate(&bd, j->cursor, &cursor, &curoff);
    for (int q = 0; q < 8; q++)
        if (outs[q]) locate(&bd, outs[q], &om[q], &oo[q]);
    /* times and cursor are read from their buffer's start: a caller's times array that shares
     * a buffer with another stream is refused rather than mis-read */
    if (st == QB_OK && (toff || curoff))
        st = qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "sampling on OpenCL: times or cursor overlap another array");
    if (st == QB_OK) {
        cl_int err = set_sample_args(cl->sample_kernel, j, clip, co, (cl_uint)(j->off - c->off), (cl_ulong)n, times,
                                     P, cursor, om, oo, (cl_ulong)ostride);
        if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clSetKernelArg", err, "qb_sample");
    }
    st = run_bound(ctx, st, cl->sample_kernel, "qb_sample", n, n2, cl->anim_local, &bd, &kt);
    if (st == QB_OK) {
        cl->last_kernel_seconds = kt;
        cl->last_total_seconds = qb_cl_now() - t0;
    }
    pthread_mutex_unlock(&cl->lock);
    return st;
}

/* ---- blending ------------------------------------------------------------------------------ */

/* The layers of a blend are many arrays (eight a pose, weights, joint weights), more than a
 * launch binds: the host stages them all into one buffer (and a table of offsets), the kernel
 * writes one packed output, and the host scatters it into the caller's arrays. Staging before
 * any output is written also makes in-place calls safe. */
qb_status qb_opencl_blend(qb_context *ctx, const qb_blend_job *j)
{
    struct qb_opencl *cl = ctx->cl;
    if (!cl) return qb_fail(ctx, QB_ERR_UNSUPPORTED, "OpenCL backend: context has no OpenCL state");
    const size_t E = j->rows * j->lanes, J = j->crowd ? j->rows : j->lanes, ns = j->layers + j->additive + 1;
    const size_t nw = j->crowd ? j->lanes : 1;
    /* the staged floats: each source's arrays, then its weights and joint weights */
    size_t total = 0;
    for (size_t k = 0; k < ns; k++) {
        const qb_blend_src *s = k + 1 < ns ? &j->src[k] : &j->rest;
        const size_t n = k + 1 < ns ? E : J;
        total += n * (4 + (s->t[0] ? 3 : 0) + (s->s ? 1 : 0));
        if (k + 1 < ns) total += nw + (s->jw ? J : 0);
    }
    const size_t in_bytes = total * sizeof(float), out_bytes = 8 * E * sizeof(float);
    if (in_bytes > cl->max_alloc || out_bytes > cl->max_alloc)
        return qb_fail(ctx, QB_ERR_UNSUPPORTED,
                       "pose blending on OpenCL: %zu bytes of layers exceed the largest allocation of %s (%llu "
                       "bytes); use a CPU context", in_bytes, cl->dev.name, (unsigned long long)cl->max_alloc);
    float *host = malloc(in_bytes + out_bytes);
    cl_long *desc = malloc(ns * 10 * sizeof *desc);
    if (!host || !desc) {
        free(host), free(desc);
        return qb_fail(ctx, QB_ERR_OUT_OF_MEMORY, "pose blending on OpenCL: no memory to stage %zu bytes", in_bytes);
    }
    size_t at = 0;
    for (size_t k = 0; k < ns; k++) {
        const qb_blend_src *s = k + 1 < ns ? &j->src[k] : &j->rest;
        const size_t n = k + 1 < ns ? E : J;
        const float *c[10] = {s->r[0], s->r[1], s->r[2], s->r[3], s->t[0], s->t[1], s->t[2], s->s, NULL, NULL};
        if (k + 1 < ns) c[8] = s->w, c[9] = s->jw;
        for (int q = 0; q < 10; q++) {
            const size_t m = q < 8 ? n : q == 8 ? nw : J;
            if (!c[q] || (q >= 4 && q < 7 && !s->t[0])) {
                desc[10 * k + q] = -1;
                continue;
            }
            desc[10 * k + q] = (cl_long)at;
            memcpy(host + at, c[q], m * sizeof(float));
            at += m;
        }
    }
    double t0 = qb_cl_now(), kt = 0;
    pthread_mutex_lock(&cl->lock);
    cl_mem in = NULL, dm = NULL, out = NULL;
    qb_status st = qb_cl_pool_get(ctx, 0, in_bytes, &in);
    if (st == QB_OK) st = qb_cl_pool_get(ctx, 1, ns * 10 * sizeof *desc, &dm);
    if (st == QB_OK) st = qb_cl_pool_get(ctx, 2, out_bytes, &out);
    cl_int err = CL_SUCCESS;
    if (st == QB_OK) {
        err = clEnqueueWriteBuffer(cl->queue, in, CL_FALSE, 0, in_bytes, host, 0, NULL, NULL);
        if (err == CL_SUCCESS) err = clEnqueueWriteBuffer(cl->queue, dm, CL_FALSE, 0, ns * 10 * sizeof *desc, desc, 0, NULL, NULL);
        if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clEnqueueWriteBuffer", err, "the staged layers");
    }
    const cl_int flags = (j->out_t[0] ? 1 : 0) | (j->out_s ? 2 : 0);
    if (st == QB_OK) {
        err = set_blend_args(cl->blend_kernel, in, dm, (cl_uint)j->layers, (cl_uint)j->additive, (cl_ulong)j->rows,
                             (cl_ulong)j->lanes, j->crowd, j->threshold, out, flags);
        if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clSetKernelArg", err, "qb_blend");
    }
    cl_event ev = NULL;
    if (st == QB_OK) {
        const size_t local = cl->anim_local;
        size_t global[2] = {(j->lanes + local - 1) / local * local, j->rows}, loc[2] = {local, 1};
        err = clEnqueueNDRangeKernel(cl->queue, cl->blend_kernel, 2, NULL, global, loc, 0, NULL, &ev);
        if (err != CL_SUCCESS) ev = NULL, st = qb_cl_fail(ctx, "clEnqueueNDRangeKernel", err, "qb_blend");
    }
    float *packed = host + total;
    if (st == QB_OK) {
        err = clEnqueueReadBuffer(cl->queue, out, CL_TRUE, 0, out_bytes, packed, 0, NULL, NULL);
        if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clEnqueueReadBuffer", err, "qb_blend");
    }
    err = clFinish(cl->queue);
    if (err != CL_SUCCESS && st == QB_OK) st = qb_cl_fail(ctx, "clFinish", err, NULL);
    if (ev) {
        qb_status ks = qb_cl_wait_event(ctx, ev, "qb_blend", &kt);
        if (st == QB_OK) st = ks;
    }
    if (st == QB_OK) {
        float *dst[8] = {j->out_r[0], j->out_r[1], j->out_r[2], j->out_r[3], j->out_t[0], j->out_t[1], j->out_t[2],
                         j->out_s};
        for (int q = 0; q < 8; q++)
            if (dst[q] && (q < 4 || q == 7 || j->out_t[0])) memcpy(dst[q], packed + (size_t)q * E, E * sizeof(float));
        cl->last_kernel_seconds = kt;
        cl->last_total_seconds = qb_cl_now() - t0;
    }
    pthread_mutex_unlock(&cl->lock);
    free(host), free(desc);
    return st;
}
