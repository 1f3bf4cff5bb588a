/*
 * Skinning on the OpenCL device (kernels/skin.cl, one vertex a work-item).
 *
 * The caller's streams (joint indices, weights, positions, normals and their outputs) become
 * as few buffers as the byte ranges they span: overlapping ranges merge, so an interleaved
 * vertex array is one buffer and its fields offsets into it. On host-unified devices (PoCL)
 * the buffers are the caller's memory itself (CL_MEM_USE_HOST_PTR, no copy); on discrete
 * devices every range is staged to the device, outputs included (the bytes of an AoS vertex
 * the kernel does not write must come back unchanged), and the output ranges are read back.
 * Calls hold the context's lock, as the operations do (src/opencl/opencl.c).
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

/* Sets every argument of kernel k (see QB_SKIN_ARGS in kernels/skin.cl). */
static cl_int set_args(cl_kernel k, cl_mem pal, cl_uint pal_stride, cl_uint maxj, cl_int K, cl_ulong n,
                       const cl_mem *mem, const cl_ulong *off, const size_t *stride, cl_int has_n)
{
    cl_int err = CL_SUCCESS;
    cl_uint a = 0;
#define ARG(size, p) \
    if (err == CL_SUCCESS) err = clSetKernelArg(k, a++, size, p)
#define MEM(s) ARG(sizeof(cl_mem), mem[s] ? &mem[s] : NULL)
    ARG(sizeof(cl_mem), pal ? &pal : NULL);
    ARG(sizeof pal_stride, &pal_stride);
    ARG(sizeof maxj, &maxj);
    ARG(sizeof K, &K);
    ARG(sizeof n, &n);
    for (int s = S_J; s <= S_W; s++) {
        cl_ulong2 v = {{off[s], stride[s]}};
        MEM(s);
        ARG(sizeof v, &v);
    }
    for (int g = S_P; g < S_COUNT; g += 3) {
        cl_ulong4 v = {{off[g], off[g + 1], off[g + 2], stride[g]}};
        MEM(g);
        MEM(g + 1);
        MEM(g + 2);
        ARG(sizeof v, &v);
        if (g == S_N) ARG(sizeof has_n, &has_n);
    }
#undef MEM
#undef ARG
    return err;
}

qb_status qb_cl_skin_setup(qb_context *ctx)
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
    /* empty launches of both grid sizes, as for the operations: PoCL finishes compiling at the
     * first enqueue, which belongs to the build */
    static const size_t warm_items[] = {1, (size_t)1 << 16};
    cl_mem none[S_COUNT] = {0};
    cl_ulong off[S_COUNT] = {0};
    size_t stride[S_COUNT] = {0};
    for (int k = 0; k < 2; k++)
        for (int w = 0; w < 2; w++) {
            err = set_args(cl->skin_kernel[k], NULL, 0, 0, 0, 0, none, off, stride, 0);
            if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clSetKernelArg", err, skin_names[k]);
            size_t local = cl->anim_local, global = (warm_items[w] + local - 1) / local * local;
            cl_event ev;
            err = clEnqueueNDRangeKernel(cl->queue, cl->skin_kernel[k], 1, NULL, &global, &local, 0, NULL, &ev);
            if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clEnqueueNDRangeKernel", err, skin_names[k]);
            double t;
            qb_status st = qb_cl_wait_event(ctx, ev, skin_names[k], &t);
            if (st != QB_OK) return st;
        }
    return QB_OK;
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
    qsort(rg, (size_t)nr, sizeof *rg, by_lo);
    int merged = 0;
    for (int i = 0; i < nr; i++) {
        if (merged && rg[i].lo < rg[merged - 1].hi) {
            if (rg[i].hi > rg[merged - 1].hi) rg[merged - 1].hi = rg[i].hi;
            rg[merged - 1].out |= rg[i].out;
        } else {
            rg[merged++] = rg[i];
        }
    }
    cl_mem buf[S_COUNT] = {0};
    qb_status st = QB_OK;
    cl_int err = CL_SUCCESS;
    for (int r = 0; r < merged && st == QB_OK; r++) {
        size_t bytes = (size_t)(rg[r].hi - rg[r].lo);
        if (cl->unified) {
            cl_mem_flags f = (rg[r].out ? CL_MEM_READ_WRITE : CL_MEM_READ_ONLY) | CL_MEM_USE_HOST_PTR;
            buf[r] = clCreateBuffer(cl->context, f, bytes, (void *)rg[r].lo, &err);
            if (err != CL_SUCCESS) {
                buf[r] = NULL;
                st = qb_cl_fail(ctx, "clCreateBuffer", err, "CL_MEM_USE_HOST_PTR on a vertex stream");
            }
        } else if ((st = qb_cl_pool_get(ctx, r, bytes, &buf[r])) == QB_OK) {
            err = clEnqueueWriteBuffer(cl->queue, buf[r], CL_FALSE, 0, bytes, rg[r].lo, 0, NULL, NULL);
            if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clEnqueueWriteBuffer", err, "vertex stream");
        }
    }
    /* each stream: its range's buffer and its offset in it */
    cl_mem mem[S_COUNT] = {0};
    cl_ulong off[S_COUNT] = {0};
    for (int s = 0; s < S_COUNT; s++) {
        if (!ss->ptr[s]) continue;
        const char *lo = ss->ptr[s] + b * ss->stride[s];
        for (int r = 0; r < merged; r++)
            if (lo >= rg[r].lo && lo < rg[r].hi) mem[s] = buf[r], off[s] = (cl_ulong)(lo - rg[r].lo);
    }
    cl_kernel k = cl->skin_kernel[dqs];
    cl_event ev = NULL;
    if (st == QB_OK) {
        err = set_args(k, pal, (cl_uint)j->pal_stride, (cl_uint)(j->joints - 1), (cl_int)j->k, (cl_ulong)m, mem,
                       off, ss->stride, j->nrm[0] != NULL);
        if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clSetKernelArg", err, skin_names[dqs]);
    }
    if (st == QB_OK) {
        size_t local = cl->anim_local, global = (m + local - 1) / local * local;
        err = clEnqueueNDRangeKernel(cl->queue, k, 1, NULL, &global, &local, 0, NULL, &ev);
        if (err != CL_SUCCESS) {
            ev = NULL;
            st = qb_cl_fail(ctx, "clEnqueueNDRangeKernel", err, skin_names[dqs]);
        }
    }
    /* outputs back to the host: map/unmap (no copy, queued behind the kernel) or read */
    for (int r = 0; r < merged && st == QB_OK; r++) {
        if (!rg[r].out) continue;
        size_t bytes = (size_t)(rg[r].hi - rg[r].lo);
        if (cl->unified) {
            void *p = clEnqueueMapBuffer(cl->queue, buf[r], CL_FALSE, CL_MAP_READ, 0, bytes, 0, NULL, NULL, &err);
            if (err == CL_SUCCESS) err = clEnqueueUnmapMemObject(cl->queue, buf[r], p, 0, NULL, NULL);
            if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clEnqueueMapBuffer", err, "skinning output");
        } else {
            err = clEnqueueReadBuffer(cl->queue, buf[r], CL_TRUE, 0, bytes, (void *)rg[r].lo, 0, NULL, NULL);
            if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clEnqueueReadBuffer", err, "skinning output");
        }
    }
    err = clFinish(cl->queue);
    if (err != CL_SUCCESS && st == QB_OK) st = qb_cl_fail(ctx, "clFinish", err, NULL);
    if (ev) {
        qb_status ks = qb_cl_wait_event(ctx, ev, skin_names[dqs], kt);
        if (st == QB_OK) st = ks;
    }
    if (cl->unified)
        for (int r = 0; r < merged; r++)
            if (buf[r]) clReleaseMemObject(buf[r]);
    return st;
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
