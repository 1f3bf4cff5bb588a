/*
 * qbatch OpenCL interop: run qbatch's operations on data that already lives in OpenCL
 * buffers, with no host round trip. Include after (or instead of) <CL/cl.h>; link with
 * libqbatch and the OpenCL loader (pkg-config OpenCL).
 *
 * A context created with QB_BACKEND_OPENCL owns one cl_context and one in-order
 * cl_command_queue on its device; both are exposed below so that your own kernels and
 * transfers can share them (do not release them: qb_context_destroy does).
 *
 * The *_cl calls take cl_mem buffers of that cl_context, each holding at least n elements of
 * its stream from offset 0 (n floats for an SoA component or a t array, 4 n for AoS
 * quaternions, 3 n for AoS points; use clCreateSubBuffer for an offset). Input and output may
 * be the very same buffer (in place); otherwise buffers must not overlap. A call is enqueued
 * on the context's queue, so it runs after everything enqueued there before it, and it
 * returns once its kernel has completed (work you enqueued on another queue must be finished
 * first). Accuracy and bit-for-bit results are those of the host-array calls on the same
 * context. With check_inputs set, the inputs are mapped and checked on the host first.
 * Errors: QB_ERR_UNSUPPORTED on a context of another backend, QB_ERR_INVALID_ARGUMENT for a
 * NULL, foreign or too small buffer, QB_ERR_OPENCL (qb_context_last_error names the call and
 * the error code).
 */
#ifndef QBATCH_QBATCH_OPENCL_H
#define QBATCH_QBATCH_OPENCL_H

#ifndef CL_TARGET_OPENCL_VERSION
#define CL_TARGET_OPENCL_VERSION 120
#endif
#include <CL/cl.h>

#include "qbatch/qbatch.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct { cl_mem x, y, z, w; } qb_cl_quat_soa;
typedef struct { cl_mem x, y, z; } qb_cl_vec3_soa;
typedef struct { cl_mem m[9]; } qb_cl_mat3_soa; /* row-major, as qb_mat3_soa */

/* The context's OpenCL objects; NULL for a context of another backend. */
QB_API cl_context qb_opencl_context(const qb_context *ctx);
QB_API cl_command_queue qb_opencl_queue(const qb_context *ctx);
QB_API cl_device_id qb_opencl_device(const qb_context *ctx);

QB_API qb_status qb_slerp_cl(qb_context *ctx, qb_cl_quat_soa q0, qb_cl_quat_soa q1, cl_mem t,
                             qb_cl_quat_soa out, size_t n);
QB_API qb_status qb_nlerp_cl(qb_context *ctx, qb_cl_quat_soa q0, qb_cl_quat_soa q1, cl_mem t,
                             qb_cl_quat_soa out, size_t n);
QB_API qb_status qb_slerp_aos_cl(qb_context *ctx, cl_mem q0, cl_mem q1, cl_mem t, cl_mem out,
                                 size_t n);
QB_API qb_status qb_nlerp_aos_cl(qb_context *ctx, cl_mem q0, cl_mem q1, cl_mem t, cl_mem out,
                                 size_t n);
QB_API qb_status qb_rotate_cl(qb_context *ctx, qb_cl_quat_soa q, qb_cl_vec3_soa p,
                              qb_cl_vec3_soa out, size_t n);
QB_API qb_status qb_rotate_aos_cl(qb_context *ctx, cl_mem q, cl_mem p, cl_mem out, size_t n);
QB_API qb_status qb_quat_mul_cl(qb_context *ctx, qb_cl_quat_soa a, qb_cl_quat_soa b,
                                qb_cl_quat_soa out, size_t n);
QB_API qb_status qb_quat_to_mat3_cl(qb_context *ctx, qb_cl_quat_soa q, qb_cl_mat3_soa out, size_t n);
QB_API qb_status qb_mat3_to_quat_cl(qb_context *ctx, qb_cl_mat3_soa m, qb_cl_quat_soa out, size_t n);
QB_API qb_status qb_axis_angle_to_quat_cl(qb_context *ctx, qb_cl_vec3_soa axis, cl_mem angle,
                                          qb_cl_quat_soa out, size_t n);
QB_API qb_status qb_quat_normalize_cl(qb_context *ctx, qb_cl_quat_soa q, qb_cl_quat_soa out, size_t n);

#ifdef __cplusplus
}
#endif

#endif /* QBATCH_QBATCH_OPENCL_H */
