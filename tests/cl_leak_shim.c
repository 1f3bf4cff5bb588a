/*
 * cl_leak_shim: an LD_PRELOAD library that counts the OpenCL objects a process creates and
 * releases (contexts, queues, programs, kernels, buffers, events) and, at exit, reports any
 * left over and turns the exit status into a failure. Valgrind cannot see such leaks (the ICD
 * keeps the objects reachable); this can. Used by the opencl-leaks test in tests/meson.build.
 */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE
#endif
#ifndef CL_TARGET_OPENCL_VERSION
#define CL_TARGET_OPENCL_VERSION 120
#endif
#include <CL/cl.h>
#include <dlfcn.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

enum { K_CONTEXT, K_QUEUE, K_PROGRAM, K_KERNEL, K_MEM, K_EVENT, K_COUNT };
static const char *const kind_names[K_COUNT] = {"cl_context", "cl_command_queue", "cl_program",
                                                "cl_kernel", "cl_mem", "cl_event"};
static atomic_long live[K_COUNT];

#define NEXT(name) ((__typeof__(&name))dlsym(RTLD_NEXT, #name))

static void count(int k, int delta) { atomic_fetch_add(&live[k], delta); }

CL_API_ENTRY cl_context CL_API_CALL clCreateContext(const cl_context_properties *p, cl_uint n,
    const cl_device_id *d, void(CL_CALLBACK *cb)(const char *, const void *, size_t, void *),
    void *u, cl_int *e)
{
    cl_context c = NEXT(clCreateContext)(p, n, d, cb, u, e);
    if (c) count(K_CONTEXT, 1);
    return c;
}
CL_API_ENTRY cl_int CL_API_CALL clReleaseContext(cl_context c)
{
    cl_int r = NEXT(clReleaseContext)(c);
    if (r == CL_SUCCESS) count(K_CONTEXT, -1);
    return r;
}
CL_API_ENTRY cl_command_queue CL_API_CALL clCreateCommandQueue(cl_context c, cl_device_id d,
    cl_command_queue_properties p, cl_int *e)
{
    cl_command_queue q = NEXT(clCreateCommandQueue)(c, d, p, e);
    if (q) count(K_QUEUE, 1);
    return q;
}
CL_API_ENTRY cl_int CL_API_CALL clReleaseCommandQueue(cl_command_queue q)
{
    cl_int r = NEXT(clReleaseCommandQueue)(q);
    if (r == CL_SUCCESS) count(K_QUEUE, -1);
    return r;
}
CL_API_ENTRY cl_program CL_API_CALL clCreateProgramWithSource(cl_context c, cl_uint n,
    const char **s, const size_t *l, cl_int *e)
{
    cl_program p = NEXT(clCreateProgramWithSource)(c, n, s, l, e);
    if (p) count(K_PROGRAM, 1);
    return p;
}
CL_API_ENTRY cl_int CL_API_CALL clReleaseProgram(cl_program p)
{
    cl_int r = NEXT(clReleaseProgram)(p);
    if (r == CL_SUCCESS) count(K_PROGRAM, -1);
    return r;
}
CL_API_ENTRY cl_kernel CL_API_CALL clCreateKernel(cl_program p, const char *name, cl_int *e)
{
    cl_kernel k = NEXT(clCreateKernel)(p, name, e);
    if (k) count(K_KERNEL, 1);
    return k;
}
CL_API_ENTRY cl_int CL_API_CALL clReleaseKernel(cl_kernel k)
{
    cl_int r = NEXT(clReleaseKernel)(k);
    if (r == CL_SUCCESS) count(K_KERNEL, -1);
    return r;
}
CL_API_ENTRY cl_mem CL_API_CALL clCreateBuffer(cl_context c, cl_mem_flags f, size_t s, void *h, cl_int *e)
{
    cl_mem m = NEXT(clCreateBuffer)(c, f, s, h, e);
    if (m) count(K_MEM, 1);
    return m;
}
CL_API_ENTRY cl_int CL_API_CALL clReleaseMemObject(cl_mem m)
{
    cl_int r = NEXT(clReleaseMemObject)(m);
    if (r == CL_SUCCESS) count(K_MEM, -1);
    return r;
}
CL_API_ENTRY cl_int CL_API_CALL clEnqueueNDRangeKernel(cl_command_queue q, cl_kernel k, cl_uint dim,
    const size_t *off, const size_t *g, const size_t *l, cl_uint nw, const cl_event *w, cl_event *ev)
{
    cl_int r = NEXT(clEnqueueNDRangeKernel)(q, k, dim, off, g, l, nw, w, ev);
    if (r == CL_SUCCESS && ev) count(K_EVENT, 1);
    return r;
}
CL_API_ENTRY cl_int CL_API_CALL clReleaseEvent(cl_event e)
{
    cl_int r = NEXT(clReleaseEvent)(e);
    if (r == CL_SUCCESS) count(K_EVENT, -1);
    return r;
}

__attribute__((destructor)) static void report(void)
{
    int bad = 0;
    for (int k = 0; k < K_COUNT; k++) {
        long v = atomic_load(&live[k]);
        if (v) {
            fprintf(stderr, "cl_leak_shim: %ld %s object(s) not released\n", v, kind_names[k]);
            bad = 1;
        }
    }
    if (bad) _exit(3);
    fprintf(stderr, "cl_leak_shim: every OpenCL object created was released\n");
}
