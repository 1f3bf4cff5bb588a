/* The OpenCL backend's work, as its executor (backend.c) calls it: each entry point takes a
 * job the API layer has checked. */
#ifndef QBATCH_OPENCL_H
#define QBATCH_OPENCL_H

#include "../context.h"

/* Non-zero when a usable OpenCL device exists (the probe runs once; devices.c). */
int qb_opencl_available(void);
/* Runs op on host arrays (ops.c). */
qb_status qb_opencl_run(qb_context *ctx, qb_op op, const qb_streams *s, size_t n);

/* anim.c: skinning on n vertices: LBS, or DQS with dqs. */
qb_status qb_opencl_skin(qb_context *ctx, int dqs, const qb_skin_job *j, size_t n);
/* anim.c: clip sampling: lanes (i, j), i < n, j < n2, of the job (track j added to lane i's,
 * outputs at i + j ostride; see kernels/sample.cl). */
qb_status qb_opencl_sample(qb_context *ctx, const qb_sample_job *j, size_t n, size_t n2, size_t ostride);
/* anim.c: local to model of N instances (element (j, i) at j N + i). */
qb_status qb_opencl_l2m(qb_context *ctx, const qb_l2m_job *jb, size_t N);
/* anim.c: a pose blend (every row, lanes [0, j->lanes)). */
qb_status qb_opencl_blend(qb_context *ctx, const qb_blend_job *j);

#endif /* QBATCH_OPENCL_H */
