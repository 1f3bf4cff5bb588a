/*
 * The OpenCL backend's core operations (kernels/slerp.cl, rotate.cl, convert.cl): their
 * kernels, launches, and calls on host arrays (zero-copy on host-unified devices, staged
 * copies on discrete ones).
 */
#include "cl_internal.h"

/* outputs of a call beyond this size take streaming stores (as in the CPU kernels) */
#define QB_CL_STREAM_MIN_BYTES ((size_t)16 << 20)

/* kernel of each op, [op][accuracy] */
static const char *const kernel_names[QB_OP_COUNT][2] = {
    [QB_OP_SLERP] = {"qb_slerp_high", "qb_slerp_fast"},
    [QB_OP_NLERP] = {"qb_nlerp", "qb_nlerp"},
    [QB_OP_ROTATE] = {"qb_rotate", "qb_rotate"},
    [QB_OP_QUAT_MUL] = {"qb_quat_mul", "qb_quat_mul"},
    [QB_OP_QUAT_TO_MAT3] = {"qb_quat_to_mat3", "qb_quat_to_mat3"},
    [QB_OP_MAT3_TO_QUAT] = {"qb_mat3_to_quat", "qb_mat3_to_quat"},
    [QB_OP_AXIS_ANGLE_TO_QUAT] = {"qb_axis_angle_to_quat", "qb_axis_angle_to_quat"},
    [QB_OP_QUAT_NORMALIZE] = {"qb_quat_normalize", "qb_quat_normalize"},
    [QB_OP_SLERP_AOS] = {"qb_slerp_aos_high", "qb_slerp_aos_fast"},
    [QB_OP_NLERP_AOS] = {"qb_nlerp_aos", "qb_nlerp_aos"},
    [QB_OP_ROTATE_AOS] = {"qb_rotate_aos", "qb_rotate_aos"},
    [QB_OP_QUAT_CONJUGATE] = {"qb_quat_conjugate", "qb_quat_conjugate"},
    [QB_OP_QUAT_LOG] = {"qb_quat_log", "qb_quat_log"},
    [QB_OP_QUAT_EXP] = {"qb_quat_exp", "qb_quat_exp"},
    [QB_OP_QUAT_INTERP_LIE] = {"qb_quat_interp_lie", "qb_quat_interp_lie"},
    [QB_OP_FROM_EULER + 0] = {"qb_from_euler_tb_p", "qb_from_euler_tb_p"},
    [QB_OP_FROM_EULER + 1] = {"qb_from_euler_tb_n", "qb_from_euler_tb_n"},
    [QB_OP_FROM_EULER + 2] = {"qb_from_euler_pr_p", "qb_from_euler_pr_p"},
    [QB_OP_FROM_EULER + 3] = {"qb_from_euler_pr_n", "qb_from_euler_pr_n"},
    [QB_OP_TO_EULER + 0] = {"qb_to_euler_tb_p", "qb_to_euler_tb_p"},
    [QB_OP_TO_EULER + 1] = {"qb_to_euler_tb_n", "qb_to_euler_tb_n"},
    [QB_OP_TO_EULER + 2] = {"qb_to_euler_pr_p", "qb_to_euler_pr_p"},
    [QB_OP_TO_EULER + 3] = {"qb_to_euler_pr_n", "qb_to_euler_pr_n"},
    [QB_OP_TO_EULER + 4] = {"qb_to_euler_tb_pi", "qb_to_euler_tb_pi"},
    [QB_OP_TO_EULER + 5] = {"qb_to_euler_tb_ni", "qb_to_euler_tb_ni"},
    [QB_OP_TO_EULER + 6] = {"qb_to_euler_pr_pi", "qb_to_euler_pr_pi"},
    [QB_OP_TO_EULER + 7] = {"qb_to_euler_pr_ni", "qb_to_euler_pr_ni"},
};

static qb_status launch(qb_context *ctx, qb_op op, cl_mem const *in, cl_mem const *out, size_t n,
                        size_t min_items, double *kernel_seconds, cl_event *pending);
static qb_status launch_done(qb_context *ctx, qb_op op, cl_event ev, double *kernel_seconds);

qb_status qb_cl_ops_setup(qb_context *ctx)
{
    struct qb_opencl *cl = ctx->cl;
    cl_device_id dev = cl->dev.device;
    cl_int err;
    qb_status st;
    for (int op = 0; op < QB_OP_COUNT; op++) {
        const char *name = kernel_names[op][ctx->accuracy];
        cl->kernel[op] = clCreateKernel(cl->program, name, &err);
        if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clCreateKernel", err, name);
        size_t maxwg = 0;
        if (clGetKernelWorkGroupInfo(cl->kernel[op], dev, CL_KERNEL_WORK_GROUP_SIZE, sizeof maxwg,
                                     &maxwg, NULL) == CL_SUCCESS && maxwg && cl->local > maxwg)
            cl->local = maxwg;
    }
    /* Empty launches (n = 0) of every kernel: PoCL (and some GPU drivers) finish compiling a
     * kernel at its first enqueue, which belongs to the build, not to the first call. PoCL
     * compiles a variant for small grids and one for large grids: warm both. */
    static const size_t warm_items[] = {0, (size_t)1 << 16}; /* 65536 work-items: a large grid */
    for (int op = 0; op < QB_OP_COUNT; op++)
        for (int w = 0; w < 2; w++) {
            cl_mem none[QB_MAX_IN + QB_MAX_OUT] = {0};
            double kt;
            if ((st = launch(ctx, (qb_op)op, none, none + QB_MAX_IN, 0, warm_items[w], &kt, NULL)) != QB_OK)
                return st;
        }
    return QB_OK;
}

qb_status qb_cl_launch(qb_context *ctx, qb_op op, cl_mem const *in, cl_mem const *out, size_t n,
                       double *kernel_seconds)
{
    return launch(ctx, op, in, out, n, 0, kernel_seconds, NULL);
}

/* n elements, on at least min_items work-items (the warm-up launches use n = 0). With
 * pending, the kernel's event is handed back instead of waited for (the caller queues more
 * behind it and finishes with launch_done: one round trip through the device, not two). */
static qb_status launch(qb_context *ctx, qb_op op, cl_mem const *in, cl_mem const *out, size_t n,
                        size_t min_items, double *kernel_seconds, cl_event *pending)
{
    struct qb_opencl *cl = ctx->cl;
    cl_kernel k = cl->kernel[op];
    cl_int err = CL_SUCCESS;
    for (int j = 0; j < QB_MAX_IN && err == CL_SUCCESS; j++)
        err = clSetKernelArg(k, (cl_uint)j, sizeof(cl_mem), in[j] ? &in[j] : NULL);
    for (int j = 0; j < QB_MAX_OUT && err == CL_SUCCESS; j++)
        err = clSetKernelArg(k, (cl_uint)(QB_MAX_IN + j), sizeof(cl_mem), out[j] ? &out[j] : NULL);
    cl_ulong nn = n;
    if (err == CL_SUCCESS) err = clSetKernelArg(k, QB_MAX_IN + QB_MAX_OUT, sizeof nn, &nn);
    /* streaming stores where the outputs (in host memory) cannot stay in cache anyway */
    const qb_op_desc *d = &qb_op_descs[op];
    size_t out_floats = 0;
    for (int j = 0; j < d->n_out; j++) out_floats += d->out_stride[j];
    cl_int nt = cl->unified && n * out_floats * sizeof(float) >= QB_CL_STREAM_MIN_BYTES;
    if (err == CL_SUCCESS) err = clSetKernelArg(k, QB_MAX_IN + QB_MAX_OUT + 1, sizeof nt, &nt);
    if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clSetKernelArg", err, kernel_names[op][ctx->accuracy]);
    size_t items = (n + (size_t)cl->width - 1) / (size_t)cl->width;
    if (items < min_items) items = min_items;
    size_t groups = (items + cl->local - 1) / cl->local;
    if (groups == 0) groups = 1;
    size_t global = groups * cl->local, local = cl->local;
    cl_event ev = NULL;
    err = clEnqueueNDRangeKernel(cl->queue, k, 1, NULL, &global, &local, 0, NULL, &ev);
    if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clEnqueueNDRangeKernel", err, kernel_names[op][ctx->accuracy]);
    if (pending) {
        *pending = ev;
        return QB_OK;
    }
    return launch_done(ctx, op, ev, kernel_seconds);
}

static qb_status launch_done(qb_context *ctx, qb_op op, cl_event ev, double *kernel_seconds)
{
    return qb_cl_wait_event(ctx, ev, kernel_names[op][ctx->accuracy], kernel_seconds);
}

/* One chunk of a host-array call: elements [0, n) of the streams s. */
static qb_status run_chunk(qb_context *ctx, qb_op op, const qb_streams *s, size_t n, double *kt)
{
    struct qb_opencl *cl = ctx->cl;
    const qb_op_desc *d = &qb_op_descs[op];
    enum { NS = QB_MAX_IN + QB_MAX_OUT };
    cl_mem mem[NS] = {0};  /* per stream: inputs 0..8, outputs 9..17 */
    int owner[NS];         /* stream whose buffer this one shares (zero-copy de-duplication) */
    void *ptr[NS] = {0};
    size_t bytes[NS] = {0};
    cl_mem_flags flags[NS] = {0};
    qb_status st = QB_OK;
    cl_int err = CL_SUCCESS;
    for (int k = 0; k < NS; k++) {
        owner[k] = k;
        int isout = k >= QB_MAX_IN, j = isout ? k - QB_MAX_IN : k;
        if (j >= (isout ? d->n_out : d->n_in)) continue;
        ptr[k] = isout ? (void *)s->out[j] : (void *)s->in[j];
        bytes[k] = n * (isout ? d->out_stride[j] : d->in_stride[j]) * sizeof(float);
        flags[k] = isout ? CL_MEM_WRITE_ONLY : CL_MEM_READ_ONLY;
        for (int o = 0; o < k; o++)
            if (ptr[o] == ptr[k] && bytes[o] == bytes[k]) {
                owner[k] = owner[o];
                if (flags[owner[k]] != flags[k]) flags[owner[k]] = CL_MEM_READ_WRITE;
                break;
            }
    }
    if (cl->unified) {
        for (int k = 0; k < NS && err == CL_SUCCESS; k++) {
            if (!ptr[k] || owner[k] != k) continue;
            mem[k] = clCreateBuffer(cl->context, flags[k] | CL_MEM_USE_HOST_PTR, bytes[k], ptr[k], &err);
            if (err != CL_SUCCESS) mem[k] = NULL;
        }
        if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clCreateBuffer", err, "CL_MEM_USE_HOST_PTR on a host array");
    } else {
        for (int k = 0; k < NS && st == QB_OK; k++) {
            if (!ptr[k] || owner[k] != k) continue;
            st = qb_cl_pool_get(ctx, k, bytes[k], &mem[k]);
            if (st == QB_OK && k < QB_MAX_IN) {
                err = clEnqueueWriteBuffer(cl->queue, mem[k], CL_FALSE, 0, bytes[k], ptr[k], 0, NULL, NULL);
                if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clEnqueueWriteBuffer", err, d->in_names[k]);
            }
        }
    }
    cl_mem args[NS] = {0};
    for (int k = 0; k < NS; k++) args[k] = ptr[k] ? mem[owner[k]] : NULL;
    cl_event kev = NULL;
    if (st == QB_OK) st = launch(ctx, op, args, args + QB_MAX_IN, n, 0, kt, cl->unified ? &kev : NULL);
    /* outputs back to the host: map/unmap (no copy) or read */
    for (int k = QB_MAX_IN; k < NS && st == QB_OK; k++) {
        if (!ptr[k]) continue;
        if (cl->unified) {
            if (owner[k] != k) continue;
            /* not blocking: the maps and unmaps of all outputs queue behind the kernel, and the
             * one clFinish below waits for them all (blocking on each, and on the kernel, cost
             * quat_normalize ~2 ms a call on PoCL at n = 8e6: end-to-end minus kernel time) */
            void *p = clEnqueueMapBuffer(cl->queue, mem[k], CL_FALSE, CL_MAP_READ, 0, bytes[k], 0,
                                         NULL, NULL, &err);
            if (err != CL_SUCCESS) {
                st = qb_cl_fail(ctx, "clEnqueueMapBuffer", err, d->out_names[k - QB_MAX_IN]);
                break;
            }
            err = clEnqueueUnmapMemObject(cl->queue, mem[k], p, 0, NULL, NULL);
            if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clEnqueueUnmapMemObject", err, d->out_names[k - QB_MAX_IN]);
        } else {
            err = clEnqueueReadBuffer(cl->queue, mem[owner[k]], CL_TRUE, 0, bytes[k], ptr[k], 0, NULL, NULL);
            if (err != CL_SUCCESS) st = qb_cl_fail(ctx, "clEnqueueReadBuffer", err, d->out_names[k - QB_MAX_IN]);
        }
    }
    if (st != QB_OK || cl->unified) {
        err = clFinish(cl->queue);
        if (err != CL_SUCCESS && st == QB_OK) st = qb_cl_fail(ctx, "clFinish", err, NULL);
    }
    if (kev) { /* complete by now: its status and time */
        qb_status ks = launch_done(ctx, op, kev, kt);
        if (st == QB_OK) st = ks;
    }
    if (cl->unified)
        for (int k = 0; k < NS; k++)
            if (mem[k]) clReleaseMemObject(mem[k]);
    return st;
}

qb_status qb_opencl_run(qb_context *ctx, qb_op op, const qb_streams *s, size_t n)
{
    struct qb_opencl *cl = ctx->cl;
    if (!cl) return qb_fail(ctx, QB_ERR_UNSUPPORTED, "OpenCL backend: context has no OpenCL state");
    const qb_op_desc *d = &qb_op_descs[op];
    double t0 = qb_cl_now(), kernel = 0;
    pthread_mutex_lock(&cl->lock);
    /* chunks of at most max_alloc bytes per stream (a stream holds up to 4 floats an element) */
    size_t chunk = (size_t)(cl->max_alloc / (4 * sizeof(float)));
    chunk -= chunk % 1024;
    qb_status st = QB_OK;
    for (size_t b = 0; b < n && st == QB_OK; b += chunk) {
        size_t m = n - b < chunk ? n - b : chunk;
        qb_streams part;
        for (int k = 0; k < d->n_in; k++) part.in[k] = s->in[k] + b * d->in_stride[k];
        for (int k = 0; k < d->n_out; k++) part.out[k] = s->out[k] + b * d->out_stride[k];
        double kt = 0;
        st = run_chunk(ctx, op, &part, m, &kt);
        kernel += kt;
    }
    if (st == QB_OK) {
        cl->last_kernel_seconds = kernel;
        cl->last_total_seconds = qb_cl_now() - t0;
    }
    pthread_mutex_unlock(&cl->lock);
    return st;
}

