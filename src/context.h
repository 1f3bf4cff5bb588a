/* The context object: options, the backend's tables (filled once by src/dispatch.c at
 * qb_context_create), the OpenCL state and the error slot. */
#ifndef QBATCH_CONTEXT_H
#define QBATCH_CONTEXT_H

#include <pthread.h>

#include "backend.h"
#include "error.h"

struct qb_opencl; /* src/opencl/cl_internal.h */

struct qb_context {
    qb_backend backend;
    qb_accuracy accuracy;
    int threads;
    int check_inputs;
    float unit_tolerance;
    const qb_kernel_table *table;     /* core kernels (CPU backends; NULL for OpenCL) */
    const qb_anim_table *anim;        /* animation kernels (OpenCL: the best CPU backend's,
                                       * for what stays on the CPU) */
    const qb_exec *exec;              /* how checked calls run */
    struct qb_opencl *cl;             /* OPENCL backend */
    pthread_mutex_t err_lock;
    char err[1024];
    unsigned long long id;            /* unique over the process's contexts (error.c) */
};

#endif /* QBATCH_CONTEXT_H */
