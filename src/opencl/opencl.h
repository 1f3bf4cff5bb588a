/* The OpenCL backend's entry points, as the API layer sees them. */
#ifndef QBATCH_OPENCL_H
#define QBATCH_OPENCL_H

#include "../anim/anim.h"
#include "../context.h"

/* Non-zero when a usable OpenCL device exists (the probe runs once). */
int qb_opencl_available(void);
/* Picks the device, builds the programs, creates the queue: once per context. */
qb_status qb_opencl_create(qb_context *ctx, const qb_options *opts);
void qb_opencl_destroy(qb_context *ctx);
/* Runs op on host arrays. */
qb_status qb_opencl_run(qb_context *ctx, qb_op op, const qb_streams *s, size_t n);

/* Skinning (the API's checked job) on n vertices: LBS, or DQS with dqs. */
qb_status qb_opencl_skin(qb_context *ctx, int dqs, const qb_skin_job *j, size_t n);
/* Clip sampling: lanes (i, j), i < n, j < n2, of the job (track j added to lane i's, outputs
 * at i + j ostride; see kernels/sample.cl). */
qb_status qb_opencl_sample(qb_context *ctx, const qb_sample_job *j, size_t n, size_t n2, size_t ostride);
/* Local to model of N instances (the API's checked job, element (j, i) at j N + i). */
qb_status qb_opencl_l2m(qb_context *ctx, const qb_l2m_job *jb, size_t N);

#endif /* QBATCH_OPENCL_H */
