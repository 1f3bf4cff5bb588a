/*
 * The OpenCL backend: its executor (src/backend.h), context set-up (device, queue, the two
 * programs built once per context) and stats. The work is in ops.c (core operations) and
 * anim.c (animation jobs); runtime.c has what both share.
 *
 * Thread safety: a context has one in-order command queue and one lock; a call holds the lock
 * from setting the kernel arguments to the end of its last command, so concurrent calls on one
 * context are safe and run one after the other (each kernel already uses every compute unit).
 */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cl_internal.h"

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
    char detail[1200]; /* room for the whole log kept above, the name and the options */
    snprintf(detail, sizeof detail, "kernel build for %s (options %s); build log: %s",
             cl->dev.name, options, log);
    return qb_cl_fail(ctx, "clBuildProgram", err, detail);
}

static qb_status cl_create(qb_context *ctx, const qb_options *opts)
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
    if ((st = qb_cl_ops_setup(ctx)) != QB_OK || (st = qb_cl_anim_setup(ctx)) != QB_OK) return st;
    cl->build_seconds = qb_cl_now() - t0;
    long cache_after = pocl ? pocl_cache_entries() : -1;
    cl->build_cached = pocl && cache_before >= 0 && cache_after == cache_before;
    return QB_OK;
}

static void cl_destroy(qb_context *ctx)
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
    if (cl->blend_kernel) clReleaseKernel(cl->blend_kernel);
    if (cl->program) clReleaseProgram(cl->program);
    if (cl->anim_program) clReleaseProgram(cl->anim_program);
    if (cl->queue) clReleaseCommandQueue(cl->queue);
    if (cl->context) clReleaseContext(cl->context);
    if (cl->lock_ready) pthread_mutex_destroy(&cl->lock);
    free(cl);
    ctx->cl = NULL;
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

/* Single-instance local to model is a serial chain down the skeleton: it stays on the CPU,
 * on the best CPU backend's kernel (the context's animation table). */
static qb_status cl_l2m(qb_context *ctx, const qb_l2m_job *j, size_t N)
{
    return N > 1 ? qb_opencl_l2m(ctx, j, N) : qb_exec_cpu.l2m(ctx, j, N);
}

static qb_status cl_sample_track(qb_context *ctx, const qb_sample_job *j, size_t n)
{
    return qb_opencl_sample(ctx, j, n, 1, 0); /* one launch, a binary search a lane */
}

const qb_exec qb_exec_opencl = {
    .create = cl_create,
    .destroy = cl_destroy,
    .available = qb_opencl_available,
    .run = qb_opencl_run,
    .sample = qb_opencl_sample,
    .sample_track = cl_sample_track,
    .l2m = cl_l2m,
    .skin = qb_opencl_skin,
    .blend = qb_opencl_blend,
};
