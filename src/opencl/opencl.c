/*
 * The OpenCL backend: context set-up (device, queue, program built once per context), calls on
 * host arrays (zero-copy on host-unified devices, staged copies on discrete ones) and timings.
 *
 * Thread safety: a context has one in-order command queue and one lock; a call holds the lock
 * from setting the kernel arguments to the end of its last command, so concurrent calls on one
 * context are safe and run one after the other (each kernel already uses every compute unit).
 */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cl_internal.h"

double qb_cl_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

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
};

/* ---- PoCL's kernel cache: was the program already there? ------------------------------------ */

/* entries below `dir`, `depth` levels deep at most */
static long count_entries(const char *dir, int depth)
{
    DIR *d = opendir(dir);
    if (!d) return -1;
    long count = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.') continue;
        count++;
        if (depth > 1 && (e->d_type == DT_DIR || e->d_type == DT_UNKNOWN)) {
            char sub[1200];
            if (snprintf(sub, sizeof sub, "%s/%s", dir, e->d_name) >= (int)sizeof sub) continue;
            long c = count_entries(sub, depth - 1);
            if (c > 0) count += c;
        }
    }
    closedir(d);
    return count;
}

/* PoCL's cache: kcache/XX/PROGRAM/KERNEL/VARIANT/...; a build (program and work-group
 * functions) served from the cache adds no folder there. -1 if it cannot be read. */
static long pocl_cache_entries(void)
{
    char top[1024];
    qb_cl_pocl_cache_dir(top, sizeof top);
    return count_entries(top, 4);
}

static qb_status launch(qb_context *ctx, qb_op op, cl_mem const *in, cl_mem const *out, size_t n,
                        size_t min_items, double *kernel_seconds, cl_event *pending);
static qb_status launch_done(qb_context *ctx, qb_op op, cl_event ev, double *kernel_seconds);

/* ---- set-up ---------------------------------------------------------------------------------- */

static int env_int(const char *name, int lo, int hi, int dflt)
{
    const char *e = getenv(name);
    if (!e || !*e) return dflt;
    char *end;
    long v = strtol(e, &end, 10);
    if (*end || v < lo || v > hi) return -1;
    return (int)v;
}

static int is_width(int w) { return w == 1 || w == 2 || w == 4 || w == 8 || w == 16; }

/* Work-group size by device type, from measurements (docs/opencl.md): PoCL's CPU device is
 * fastest with groups of 16 to 32 float16 work-items; GPUs want a few warps. */
static size_t default_local(const qb_cl_dev *d, int width)
{
    if (d->type & CL_DEVICE_TYPE_CPU) return 32;
    return width >= 4 ? 64 : 128;
}

/* Builds one program from an embedded source for `width` elements a work-item. The test hook
 * QBATCH_OPENCL_EXTRA_SOURCE (docs/opencl.md) is appended to the operations' program only. */
static qb_status build_program(qb_context *ctx, struct qb_opencl *cl, int cr_div, const char *src, size_t len,
                               int width, int extra_ok, cl_program *out)
{
    const char *extra = extra_ok ? getenv("QBATCH_OPENCL_EXTRA_SOURCE") : NULL;
    static const char extra_line[] = "\n#line 1 \"QBATCH_OPENCL_EXTRA_SOURCE\"\n";
    const char *srcs[3] = {src, extra_line, extra ? extra : ""};
    size_t lens[3] = {len, sizeof extra_line - 1, extra ? strlen(extra) : 0};
    cl_int err;
    *out = clCreateProgramWithSource(cl->context, extra && *extra ? 3 : 1, srcs, lens, &err);
    if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clCreateProgramWithSource", err, NULL);
    char options[256];
    snprintf(options, sizeof options, "-cl-std=CL1.2 -DQB_W=%d%s", width,
             cr_div ? " -DQB_CR_DIV -cl-fp32-correctly-rounded-divide-sqrt" : "");
    err = clBuildProgram(*out, 1, &cl->dev.device, options, NULL, NULL);
    if (err == CL_SUCCESS) return QB_OK;
    char log[700] = "(no build log)";
    size_t got = 0;
    if (clGetProgramBuildInfo(*out, cl->dev.device, CL_PROGRAM_BUILD_LOG, sizeof log - 1, log, &got) !=
        CL_SUCCESS) {
        /* the log is longer than our buffer: fetch it whole and keep its start */
        size_t need = 0;
        clGetProgramBuildInfo(*out, cl->dev.device, CL_PROGRAM_BUILD_LOG, 0, NULL, &need);
        char *full = need ? malloc(need + 1) : NULL;
        if (full && clGetProgramBuildInfo(*out, cl->dev.device, CL_PROGRAM_BUILD_LOG, need, full, NULL) ==
                        CL_SUCCESS) {
            full[need] = 0;
            snprintf(log, sizeof log, "%s", full);
        }
        free(full);
    } else {
        log[got < sizeof log ? got : sizeof log - 1] = 0;
    }
    char detail[900];
    snprintf(detail, sizeof detail, "kernel build for %s (options %s); build log: %s",
             cl->dev.name, options, log);
    return qb_cl_fail(ctx, "clBuildProgram", err, detail);
}

qb_status qb_opencl_create(qb_context *ctx, const qb_options *opts)
{
    struct qb_opencl *cl = calloc(1, sizeof *cl);
    if (!cl) return qb_fail(ctx, QB_ERR_OUT_OF_MEMORY, "OpenCL backend: out of memory");
    pthread_mutex_init(&cl->lock, NULL);
    cl->lock_ready = 1;
    ctx->cl = cl; /* from here on, qb_opencl_destroy releases whatever was made */
    double t0 = qb_cl_now();

    qb_status st = qb_cl_select(ctx, opts, &cl->dev);
    if (st != QB_OK) return st;
    cl_device_id dev = cl->dev.device;

    cl_bool compiler = CL_FALSE, hum = CL_FALSE;
    clGetDeviceInfo(dev, CL_DEVICE_COMPILER_AVAILABLE, sizeof compiler, &compiler, NULL);
    if (!compiler)
        return qb_fail(ctx, QB_ERR_UNSUPPORTED,
                       "OpenCL backend: device %d/%d (%s) has no compiler available", cl->dev.p,
                       cl->dev.d, cl->dev.name);
    clGetDeviceInfo(dev, CL_DEVICE_HOST_UNIFIED_MEMORY, sizeof hum, &hum, NULL);
    cl->unified = hum == CL_TRUE;
    /* test hook (docs/opencl.md): take the discrete-device path, staged copies, on any device */
    const char *fc = getenv("QBATCH_OPENCL_FORCE_COPY");
    if (fc && *fc && strcmp(fc, "0") != 0) cl->unified = 0;
    clGetDeviceInfo(dev, CL_DEVICE_MAX_MEM_ALLOC_SIZE, sizeof cl->max_alloc, &cl->max_alloc, NULL);
    if (cl->max_alloc < 1024 * 1024) cl->max_alloc = 1024 * 1024;
    cl_uint pw = 1;
    clGetDeviceInfo(dev, CL_DEVICE_PREFERRED_VECTOR_WIDTH_FLOAT, sizeof pw, &pw, NULL);
    int w = 1;
    while (w < 16 && (cl_uint)(w * 2) <= pw) w *= 2;
    int ew = env_int("QBATCH_OPENCL_WIDTH", 1, 16, w);
    if (ew < 0 || !is_width(ew))
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                       "QBATCH_OPENCL_WIDTH=%s: use 1, 2, 4, 8 or 16", getenv("QBATCH_OPENCL_WIDTH"));
    cl->width = ew;
    cl_device_fp_config fp = 0;
    clGetDeviceInfo(dev, CL_DEVICE_SINGLE_FP_CONFIG, sizeof fp, &fp, NULL);
    int cr_div = (fp & CL_FP_CORRECTLY_ROUNDED_DIVIDE_SQRT) != 0;

    cl_int err;
    cl_context_properties props[] = {CL_CONTEXT_PLATFORM, (cl_context_properties)cl->dev.platform, 0};
    cl->context = clCreateContext(props, 1, &dev, NULL, NULL, &err);
    if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clCreateContext", err, cl->dev.name);
    cl->queue = clCreateCommandQueue(cl->context, dev, CL_QUEUE_PROFILING_ENABLE, &err);
    if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clCreateCommandQueue", err, cl->dev.name);

    int pocl = qb_cl_is_pocl(cl->dev.platform);
    long cache_before = pocl ? pocl_cache_entries() : -1;
    if ((st = build_program(ctx, cl, cr_div, qb_opencl_kernel_source, qb_opencl_kernel_source_len, cl->width, 1,
                            &cl->program)) != QB_OK)
        return st;
    /* the animation program: one vertex or instance a work-item (src/opencl/anim.c) */
    if ((st = build_program(ctx, cl, cr_div, qb_opencl_anim_source, qb_opencl_anim_source_len, 1, 0,
                            &cl->anim_program)) != QB_OK)
        return st;

    int wg = env_int("QBATCH_OPENCL_WG", 1, 4096, (int)default_local(&cl->dev, cl->width));
    if (wg < 0)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "QBATCH_OPENCL_WG=%s: use 1 to 4096",
                       getenv("QBATCH_OPENCL_WG"));
    cl->local = (size_t)wg;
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
    if ((st = qb_cl_anim_setup(ctx)) != QB_OK) return st;
    cl->build_seconds = qb_cl_now() - t0;
    long cache_after = pocl ? pocl_cache_entries() : -1;
    cl->build_cached = pocl && cache_before >= 0 && cache_after == cache_before;
    return QB_OK;
}

void qb_opencl_destroy(qb_context *ctx)
{
    struct qb_opencl *cl = ctx->cl;
    if (!cl) return;
    if (cl->queue) clFinish(cl->queue);
    for (int k = 0; k < QB_MAX_IN + QB_MAX_OUT; k++)
        if (cl->pool[k]) clReleaseMemObject(cl->pool[k]);
    for (int op = 0; op < QB_OP_COUNT; op++)
        if (cl->kernel[op]) clReleaseKernel(cl->kernel[op]);
    for (int k = 0; k < 2; k++)
        if (cl->skin_kernel[k]) clReleaseKernel(cl->skin_kernel[k]);
    if (cl->l2m_kernel) clReleaseKernel(cl->l2m_kernel);
    if (cl->sample_kernel) clReleaseKernel(cl->sample_kernel);
    if (cl->program) clReleaseProgram(cl->program);
    if (cl->anim_program) clReleaseProgram(cl->anim_program);
    if (cl->queue) clReleaseCommandQueue(cl->queue);
    if (cl->context) clReleaseContext(cl->context);
    if (cl->lock_ready) pthread_mutex_destroy(&cl->lock);
    free(cl);
    ctx->cl = NULL;
}

/* ---- launching ----------------------------------------------------------------------------- */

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

qb_status qb_cl_wait_event(qb_context *ctx, cl_event ev, const char *what, double *kernel_seconds)
{
    cl_int err = clWaitForEvents(1, &ev);
    cl_int status = CL_COMPLETE;
    if (err == CL_SUCCESS)
        clGetEventInfo(ev, CL_EVENT_COMMAND_EXECUTION_STATUS, sizeof status, &status, NULL);
    cl_ulong a = 0, b = 0;
    *kernel_seconds = 0;
    if (err == CL_SUCCESS &&
        clGetEventProfilingInfo(ev, CL_PROFILING_COMMAND_START, sizeof a, &a, NULL) == CL_SUCCESS &&
        clGetEventProfilingInfo(ev, CL_PROFILING_COMMAND_END, sizeof b, &b, NULL) == CL_SUCCESS && b >= a)
        *kernel_seconds = 1e-9 * (double)(b - a);
    clReleaseEvent(ev);
    if (err != CL_SUCCESS) return qb_cl_fail(ctx, "clWaitForEvents", err, what);
    if (status < 0) return qb_cl_fail(ctx, "kernel execution", status, what);
    return QB_OK;
}

static qb_status launch_done(qb_context *ctx, qb_op op, cl_event ev, double *kernel_seconds)
{
    return qb_cl_wait_event(ctx, ev, kernel_names[op][ctx->accuracy], kernel_seconds);
}

qb_status qb_cl_pool_get(qb_context *ctx, int k, size_t bytes, cl_mem *out)
{
    struct qb_opencl *cl = ctx->cl;
    if (cl->pool[k] && cl->pool_bytes[k] >= bytes) {
        *out = cl->pool[k];
        return QB_OK;
    }
    if (cl->pool[k]) clReleaseMemObject(cl->pool[k]);
    cl->pool[k] = NULL, cl->pool_bytes[k] = 0;
    cl_int err;
    cl->pool[k] = clCreateBuffer(cl->context, CL_MEM_READ_WRITE, bytes, NULL, &err);
    if (err != CL_SUCCESS) {
        cl->pool[k] = NULL;
        return qb_cl_fail(ctx, "clCreateBuffer", err, "staging buffer");
    }
    cl->pool_bytes[k] = bytes;
    *out = cl->pool[k];
    return QB_OK;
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

qb_status qb_context_opencl_stats(const qb_context *cctx, qb_opencl_stats *out)
{
    qb_context *ctx = (qb_context *)cctx; /* only the error slot is written */
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "qb_context_opencl_stats: ctx is NULL");
    if (!out) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "qb_context_opencl_stats: out is NULL");
    struct qb_opencl *cl = ctx->cl;
    if (ctx->backend != QB_BACKEND_OPENCL || !cl)
        return qb_fail(ctx, QB_ERR_UNSUPPORTED, "qb_context_opencl_stats: context runs on %s, not opencl",
                       qb_backend_name(ctx->backend));
    memset(out, 0, sizeof *out);
    pthread_mutex_lock(&cl->lock);
    out->build_seconds = cl->build_seconds;
    out->build_cached = cl->build_cached;
    out->last_kernel_seconds = cl->last_kernel_seconds;
    out->last_total_seconds = cl->last_total_seconds;
    snprintf(out->device_name, sizeof out->device_name, "%s", cl->dev.name);
    pthread_mutex_unlock(&cl->lock);
    return QB_OK;
}
