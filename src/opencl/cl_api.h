/*
 * The OpenCL entry points, loaded at run time (src/opencl/loader.c): libqbatch has no link-time
 * dependency on libOpenCL, so it loads where no OpenCL is installed and only the OPENCL backend
 * is then unavailable. Included by cl_internal.h after CL/cl.h: every name below becomes a
 * member of the table, so the call sites keep calling clCreateBuffer(...) as written.
 *
 * A cl* function used in src/opencl/ and missing here fails to link (libqbatch is linked with
 * -Wl,--no-undefined and without -lOpenCL): add it to QB_CL_FUNCTIONS and to the #defines.
 */
#ifndef QBATCH_CL_API_H
#define QBATCH_CL_API_H

#include <stddef.h>

#define QB_CL_FUNCTIONS(X)                                                                     \
    X(BuildProgram) X(CreateBuffer) X(CreateCommandQueue) X(CreateContext) X(CreateKernel)     \
    X(CreateProgramWithSource) X(CreateSubBuffer) X(EnqueueCopyBuffer) X(EnqueueFillBuffer)    \
    X(EnqueueMapBuffer) X(EnqueueNDRangeKernel) X(EnqueueReadBuffer) X(EnqueueUnmapMemObject)  \
    X(EnqueueWriteBuffer) X(Finish) X(Flush) X(GetContextInfo) X(GetDeviceIDs)                 \
    X(GetDeviceInfo) X(GetEventInfo) X(GetEventProfilingInfo) X(GetKernelInfo)                 \
    X(GetKernelWorkGroupInfo) X(GetMemObjectInfo) X(GetPlatformIDs) X(GetPlatformInfo)         \
    X(GetProgramBuildInfo) X(GetProgramInfo) X(ReleaseCommandQueue) X(ReleaseContext)          \
    X(ReleaseEvent) X(ReleaseKernel) X(ReleaseMemObject) X(ReleaseProgram) X(RetainEvent)      \
    X(RetainKernel) X(RetainMemObject) X(SetKernelArg) X(WaitForEvents)

typedef struct {
#define QB_CL_MEMBER(name) __typeof__(&cl##name) name;
    QB_CL_FUNCTIONS(QB_CL_MEMBER)
#undef QB_CL_MEMBER
} qb_cl_api_table;

/* Filled by qb_cl_load; read only after it returned 1. */
extern qb_cl_api_table qb_cl_api;

/* Loads the OpenCL ICD loader once (thread-safe): 1 when every entry point above resolved, else
 * 0 with msg saying which library was tried, dlerror()'s words and what to install.
 * QBATCH_OPENCL_LIBRARY (a file name or path) replaces the default libOpenCL.so.1, then
 * libOpenCL.so. */
int qb_cl_load(char *msg, size_t len);

#define clBuildProgram qb_cl_api.BuildProgram
#define clCreateBuffer qb_cl_api.CreateBuffer
#define clCreateCommandQueue qb_cl_api.CreateCommandQueue
#define clCreateContext qb_cl_api.CreateContext
#define clCreateKernel qb_cl_api.CreateKernel
#define clCreateProgramWithSource qb_cl_api.CreateProgramWithSource
#define clCreateSubBuffer qb_cl_api.CreateSubBuffer
#define clEnqueueCopyBuffer qb_cl_api.EnqueueCopyBuffer
#define clEnqueueFillBuffer qb_cl_api.EnqueueFillBuffer
#define clEnqueueMapBuffer qb_cl_api.EnqueueMapBuffer
#define clEnqueueNDRangeKernel qb_cl_api.EnqueueNDRangeKernel
#define clEnqueueReadBuffer qb_cl_api.EnqueueReadBuffer
#define clEnqueueUnmapMemObject qb_cl_api.EnqueueUnmapMemObject
#define clEnqueueWriteBuffer qb_cl_api.EnqueueWriteBuffer
#define clFinish qb_cl_api.Finish
#define clFlush qb_cl_api.Flush
#define clGetContextInfo qb_cl_api.GetContextInfo
#define clGetDeviceIDs qb_cl_api.GetDeviceIDs
#define clGetDeviceInfo qb_cl_api.GetDeviceInfo
#define clGetEventInfo qb_cl_api.GetEventInfo
#define clGetEventProfilingInfo qb_cl_api.GetEventProfilingInfo
#define clGetKernelInfo qb_cl_api.GetKernelInfo
#define clGetKernelWorkGroupInfo qb_cl_api.GetKernelWorkGroupInfo
#define clGetMemObjectInfo qb_cl_api.GetMemObjectInfo
#define clGetPlatformIDs qb_cl_api.GetPlatformIDs
#define clGetPlatformInfo qb_cl_api.GetPlatformInfo
#define clGetProgramBuildInfo qb_cl_api.GetProgramBuildInfo
#define clGetProgramInfo qb_cl_api.GetProgramInfo
#define clReleaseCommandQueue qb_cl_api.ReleaseCommandQueue
#define clReleaseContext qb_cl_api.ReleaseContext
#define clReleaseEvent qb_cl_api.ReleaseEvent
#define clReleaseKernel qb_cl_api.ReleaseKernel
#define clReleaseMemObject qb_cl_api.ReleaseMemObject
#define clReleaseProgram qb_cl_api.ReleaseProgram
#define clRetainEvent qb_cl_api.RetainEvent
#define clRetainKernel qb_cl_api.RetainKernel
#define clRetainMemObject qb_cl_api.RetainMemObject
#define clSetKernelArg qb_cl_api.SetKernelArg
#define clWaitForEvents qb_cl_api.WaitForEvents

#endif /* QBATCH_CL_API_H */
