/* The OpenCL backend's runtime helpers: the clock, waiting for a kernel, the staging pool. */
#include <time.h>

#include "cl_internal.h"

double qb_cl_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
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

