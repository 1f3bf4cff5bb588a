/*
 * The executor contract: how a call, once its arguments are checked, runs on a backend. The
 * API layer (src/api.c, src/anim/) calls only these; each backend fills one qb_exec. The CPU
 * executor (src/exec_cpu.c) runs the context's kernel tables (src/ops.h, src/anim_jobs.h)
 * through qb_parallel_for; the OpenCL executor (src/opencl/backend.c) runs device kernels.
 */
#ifndef QBATCH_BACKEND_H
#define QBATCH_BACKEND_H

#include "anim_jobs.h"
#include "ops.h"

typedef struct {
    /* set-up at qb_context_create and its undoing (NULL: nothing to do) */
    qb_status (*create)(qb_context *ctx, const qb_options *opts);
    void (*destroy)(qb_context *ctx);
    /* non-zero when this executor can run here at all (NULL: decided by the CPU features) */
    int (*available)(void);
    /* a core operation over n elements */
    qb_status (*run)(qb_context *ctx, qb_op op, const qb_streams *s, size_t n);
    /* sampling lanes (i, k), i < n, k < n2: lane i of the job with track k added to its track,
     * outputs at i + k ostride (n2 = 1: the job as it is) */
    qb_status (*sample)(qb_context *ctx, const qb_sample_job *j, size_t n, size_t n2, size_t ostride);
    /* one track (track_stride 0) at n times (time_stride 1), in any order */
    qb_status (*sample_track)(qb_context *ctx, const qb_sample_job *j, size_t n);
    /* local to model of instances [0, N) */
    qb_status (*l2m)(qb_context *ctx, const qb_l2m_job *j, size_t N);
    /* LBS (dqs 0) or DQS skinning of vertices [0, n) */
    qb_status (*skin)(qb_context *ctx, int dqs, const qb_skin_job *j, size_t n);
    /* a pose blend: every row of lanes [0, j->lanes) */
    qb_status (*blend)(qb_context *ctx, const qb_blend_job *j);
} qb_exec;

extern const qb_exec qb_exec_cpu;
extern const qb_exec qb_exec_opencl; /* src/opencl/backend.c, or src/opencl/none.c */

#endif /* QBATCH_BACKEND_H */
