/*
 * qbatch: batch quaternion interpolation and rotation over struct-of-arrays data.
 *
 * Conventions (everywhere in this API):
 *   - Quaternions are scalar-last (x, y, z, w), Hamilton product (ij = k), active rotations:
 *     a point p is rotated as p' = q p q̄, and R(a b) = R(a) R(b).
 *   - "SoA" arguments are views of n elements stored in separate arrays, one per component.
 *     "AoS" arguments are interleaved: float[4] per quaternion (x, y, z, w), float[3] per point.
 *   - Inputs are meant to be unit quaternions. A non-unit, zero or non-finite element only
 *     affects its own output element (which may be NaN); it never crashes and never makes a
 *     kernel touch memory outside the arrays it was given.
 *   - Input and output arrays may be the very same array (exact in-place: out.x == in.x);
 *     partially overlapping ranges are refused with QB_ERR_INVALID_ARGUMENT.
 *   - n == 0 is a no-op that returns QB_OK (pointers may then be NULL).
 *   - Results are bit-identical for a given backend and accuracy whatever n, the element's
 *     position in the array, the pointers' alignment and the thread count.
 *
 * Every operation runs on every backend. Accuracy, measured against a long-double oracle, is
 * documented per function and in README.md.
 */
#ifndef QBATCH_QBATCH_H
#define QBATCH_QBATCH_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(QB_BUILDING_LIBRARY) && defined(__GNUC__)
#define QB_API __attribute__((visibility("default")))
#else
#define QB_API
#endif

#define QB_VERSION_MAJOR 0
#define QB_VERSION_MINOR 1
#define QB_VERSION_PATCH 0
/* One integer that grows with every release: major * 10000 + minor * 100 + patch. */
#define QB_VERSION (QB_VERSION_MAJOR * 10000 + QB_VERSION_MINOR * 100 + QB_VERSION_PATCH)

/* The library's run-time version (QB_VERSION of the library actually loaded). */
QB_API int qb_version(void);
/* The same as a string, e.g. "0.1.0". */
QB_API const char *qb_version_string(void);

/* ------------------------------------------------------------------------------------------ */
/* Types                                                                                        */

typedef struct qb_context qb_context;

typedef enum {
    QB_BACKEND_AUTO = 0, /* best CPU path of this machine (never OpenCL); QBATCH_BACKEND overrides */
    QB_BACKEND_SCALAR,   /* portable C reference, the oracle of the other paths */
    QB_BACKEND_SSE41,    /* x86 SSE4.1, 4 lanes */
    QB_BACKEND_AVX2,     /* x86 AVX2 + FMA, 8 lanes */
    QB_BACKEND_AVX512,   /* x86 AVX-512 F/VL/DQ/BW, 16 lanes */
    QB_BACKEND_OPENCL    /* OpenCL device (PoCL's CPU device by default); chosen explicitly only */
} qb_backend;

#define QB_BACKEND_COUNT 6

typedef enum {
    QB_ACCURACY_HIGH = 0, /* slerp: <= 3e-7 absolute per component, any t */
    QB_ACCURACY_FAST      /* slerp: <= 1e-6 for t in [0, 1], polynomial (Eberly-style), faster */
} qb_accuracy;

typedef enum {
    QB_OK = 0,
    QB_ERR_INVALID_ARGUMENT, /* NULL pointer with n > 0, partial overlap, bad option value */
    QB_ERR_UNSUPPORTED,      /* backend not built or not runnable on this machine */
    QB_ERR_OUT_OF_MEMORY,
    QB_ERR_OPENCL,           /* an OpenCL call failed; qb_context_last_error names it */
    QB_ERR_INVALID_INPUT     /* input checks found a bad element; nothing was written */
} qb_status;

/* SoA views, passed by value: n elements in separate arrays. */
typedef struct { float *x, *y, *z, *w; } qb_quat_soa;
typedef struct { const float *x, *y, *z, *w; } qb_const_quat_soa;
typedef struct { float *x, *y, *z; } qb_vec3_soa;
typedef struct { const float *x, *y, *z; } qb_const_vec3_soa;
/* 3x3 matrices, one array per entry, row-major: m[3 * row + col]. */
typedef struct { float *m[9]; } qb_mat3_soa;
typedef struct { const float *m[9]; } qb_const_mat3_soa;

/* threads: use every online core. */
#define QB_THREADS_ALL (-1)

/*
 * Context options. A zeroed struct (or NULL) means: AUTO backend, HIGH accuracy, one thread,
 * no input checks, default OpenCL device.
 */
typedef struct {
    qb_backend backend;
    qb_accuracy accuracy;
    int threads;          /* 0 or 1: one thread; N > 1: N OpenMP threads; QB_THREADS_ALL: all cores */
    int check_inputs;     /* non-zero: validate every input element before writing anything */
    float unit_tolerance; /* check_inputs: accepted | |q| - 1 |; 0 means the default, 1e-3 */
    /* OPENCL device choice, in this order: opencl_use_index (platform and device indices as
     * listed by `qbatch-bench --list`), then opencl_device_name (case-insensitive substring of
     * the device name), then the environment variable QBATCH_OPENCL_DEVICE ("P/D" or a name
     * substring), then the first CPU device (PoCL), then the first device of any type. */
    int opencl_use_index;
    int opencl_platform;
    int opencl_device;
    const char *opencl_device_name;
    /* Must be zero (a zeroed or designated-initialised struct is): room for options to come
     * without changing the struct's size, so a program built against this header keeps
     * working with later libraries of the same major version. Non-zero is refused. */
    int reserved[8];
} qb_options;

/* ------------------------------------------------------------------------------------------ */
/* Contexts, backends, errors                                                                   */

/*
 * Creates a context. With opts->backend == QB_BACKEND_AUTO the environment variable
 * QBATCH_BACKEND (scalar, sse41, avx2, avx512, opencl, auto) picks the backend instead.
 * Returns QB_ERR_UNSUPPORTED (and *out = NULL) when the backend cannot run here; the reason is
 * then available from qb_last_error_global().
 */
QB_API qb_status qb_context_create(const qb_options *opts, qb_context **out);
/* Releases everything the context holds. NULL is accepted. */
QB_API void qb_context_destroy(qb_context *ctx);
/* The backend this context runs on (what AUTO resolved to). */
QB_API qb_backend qb_context_backend(const qb_context *ctx);
/* The accuracy and thread count this context uses (threads resolved: >= 1). */
QB_API qb_accuracy qb_context_accuracy(const qb_context *ctx);
QB_API int qb_context_threads(const qb_context *ctx);
/* "auto", "scalar", "sse41", "avx2", "avx512", "opencl"; "unknown" for anything else. */
QB_API const char *qb_backend_name(qb_backend b);
/* Parses a backend name as accepted by QBATCH_BACKEND; returns -1 if unknown. */
QB_API int qb_backend_from_name(const char *name);
/* Non-zero when the backend is built into this library and can run on this machine. */
QB_API int qb_backend_available(qb_backend b);
/* The best CPU backend for this machine (what AUTO picks without QBATCH_BACKEND). */
QB_API qb_backend qb_backend_best(void);
/* A short English description of a status, e.g. "invalid argument". */
QB_API const char *qb_status_string(qb_status s);
/*
 * The detail behind the calling thread's last failure on this context (so threads that fail
 * on one context at once each read their own), or, where this thread has had none on it, the
 * context's last failure from any thread; e.g. which argument was NULL or the first
 * offending element index. "" when nothing failed yet.
 */
QB_API const char *qb_context_last_error(const qb_context *ctx);
/* The detail behind the last failed qb_context_create in this thread. */
QB_API const char *qb_last_error_global(void);

/* ------------------------------------------------------------------------------------------ */
/* Interpolation                                                                                */

/*
 * Spherical linear interpolation, out[i] = slerp(q0[i], q1[i], t[i]), along the shortest arc:
 * when dot(q0, q1) < 0 it interpolates towards -q1. t outside [0, 1] extrapolates along the
 * same great arc. Output is unit length.
 * HIGH: <= 3e-7 absolute per component and | |out| - 1 | <= 3e-7, t in [-1, 2], all input
 * classes (identical, opposite, nearly so, dot near 0). FAST: <= 1e-6 for t in [0, 1].
 * When |dot(q0, q1)| < 1e-6 the two arcs differ in length by less than 1e-6 rad and either may
 * be taken.
 */
QB_API qb_status qb_slerp(qb_context *ctx, qb_const_quat_soa q0, qb_const_quat_soa q1, const float *t,
                   qb_quat_soa out, size_t n);

/* Normalised linear interpolation, out = normalize((1 - t) q0 + t q1'), q1' = ±q1 as in slerp.
 * <= 3e-7 per component against the exact nlerp. */
QB_API qb_status qb_nlerp(qb_context *ctx, qb_const_quat_soa q0, qb_const_quat_soa q1, const float *t,
                   qb_quat_soa out, size_t n);

/* AoS forms: q0, q1, out are float[4 * n] (x, y, z, w per quaternion), t is float[n]. */
QB_API qb_status qb_slerp_aos(qb_context *ctx, const float *q0, const float *q1, const float *t,
                       float *out, size_t n);
QB_API qb_status qb_nlerp_aos(qb_context *ctx, const float *q0, const float *q1, const float *t,
                       float *out, size_t n);

/* ------------------------------------------------------------------------------------------ */
/* Rotation and products                                                                        */

/* Rotates points: out[i] = q[i] p[i] q̄[i]. q must be unit; <= 5e-7 |p| per component. */
QB_API qb_status qb_rotate(qb_context *ctx, qb_const_quat_soa q, qb_const_vec3_soa p, qb_vec3_soa out,
                    size_t n);
/* AoS form: q is float[4 * n], p and out are float[3 * n]. */
QB_API qb_status qb_rotate_aos(qb_context *ctx, const float *q, const float *p, float *out, size_t n);

/* Hamilton product out = a b, so that R(a b) = R(a) R(b). <= 3e-7 per component. */
QB_API qb_status qb_quat_mul(qb_context *ctx, qb_const_quat_soa a, qb_const_quat_soa b, qb_quat_soa out,
                      size_t n);

/* ------------------------------------------------------------------------------------------ */
/* Conversions                                                                                  */

/* Rotation matrix of a unit quaternion (row-major SoA, see qb_mat3_soa). <= 3e-7. */
QB_API qb_status qb_quat_to_mat3(qb_context *ctx, qb_const_quat_soa q, qb_mat3_soa out, size_t n);
/*
 * Quaternion of a rotation matrix by Shepperd's method (pivot on the largest of the trace and
 * the diagonal, so 180-degree turns are exact). Output is unit length with w >= 0 (w == 0:
 * the largest of x, y, z is positive). <= 3e-7 against the exact quaternion.
 */
QB_API qb_status qb_mat3_to_quat(qb_context *ctx, qb_const_mat3_soa m, qb_quat_soa out, size_t n);
/* Quaternion of a rotation by angle[i] radians about axis[i] (normalised here; a zero axis
 * gives NaN). Accurate to 3e-7 for |angle| <= 1e4. */
QB_API qb_status qb_axis_angle_to_quat(qb_context *ctx, qb_const_vec3_soa axis, const float *angle,
                                qb_quat_soa out, size_t n);
/* out = q / |q|. A zero quaternion gives NaN. <= 3e-7. */
QB_API qb_status qb_quat_normalize(qb_context *ctx, qb_const_quat_soa q, qb_quat_soa out, size_t n);

/* ------------------------------------------------------------------------------------------ */
/* Inverse, rotation vectors, Euler angles                                                      */

/* out = q̄ = (-x, -y, -z, w): the inverse of a unit quaternion. Exact. With check_inputs, q must be
 * finite and non-zero (any length). */
QB_API qb_status qb_quat_conjugate(qb_context *ctx, qb_const_quat_soa q, qb_quat_soa out, size_t n);
/*
 * The rotation vector (axis * angle, angle in [0, pi]) of q, and back: the logarithm and
 * exponential maps of SO(3) (docs/maths.md). log reads q and -q alike and is accurate at 0 and
 * near pi; its angle comes from the ratio of |(x, y, z)| to |w|, so any non-zero length of q
 * gives the rotation of q / |q|; w = -0 counts as w >= 0 (scipy's choice at a half turn). exp's
 * output has w = cos(|rotvec| / 2), so vectors longer than pi map to w < 0; the SIMD and OpenCL
 * kernels form |rotvec| in float, so their error grows with it as that rounding does (about
 * 2e-7 + 8e-8 |rotvec|; the scalar backend works in double), and past |rotvec| = 25000 the
 * argument reduction loses accuracy too (such vectors are accepted, not refused). Bounds:
 * docs/accuracy.md.
 */
QB_API qb_status qb_quat_log(qb_context *ctx, qb_const_quat_soa q, qb_vec3_soa rotvec, size_t n);
QB_API qb_status qb_quat_exp(qb_context *ctx, qb_const_vec3_soa rotvec, qb_quat_soa out, size_t n);
/*
 * Interpolation in the Lie group, out = exp(t log(q1 q0^-1)) q0 (R = (R1 R0^-1)^t R0), along
 * the shorter arc; t outside [0, 1] extrapolates. The same curve as qb_slerp, computed through
 * log and exp; accuracy and speed side by side: docs/accuracy.md, docs/speed.md.
 */
QB_API qb_status qb_quat_interp_lie(qb_context *ctx, qb_const_quat_soa q0, qb_const_quat_soa q1,
                                    const float *t, qb_quat_soa out, size_t n);
/*
 * Euler angles (radians), as scipy's Rotation.from_euler / as_euler: seq is three of "xyz"
 * (extrinsic: rotations about the fixed axes, in that order) or three of "XYZ" (intrinsic:
 * about the moving axes), no axis twice in a row: the 6 Tait-Bryan orders ("ZYX", "xyz", ...)
 * and the 6 proper ones ("ZXZ", "xzx", ...) of each kind. angles.x, .y, .z hold the first,
 * second and third angle of the sequence. to_euler gives the first and third angle in
 * [-pi, pi] and the second in [0, pi] (proper) or [-pi/2, pi/2] (Tait-Bryan); at gimbal lock
 * (the second angle within 1e-7 of its end) the third angle is 0, as scipy does (without its
 * warning). A bad seq is QB_ERR_INVALID_ARGUMENT naming it. from_euler's bound holds for
 * |angle| < 25000; larger angles are accepted with the argument reduction's accuracy lost.
 */
QB_API qb_status qb_quat_from_euler(qb_context *ctx, const char *seq, qb_const_vec3_soa angles,
                                    qb_quat_soa out, size_t n);
QB_API qb_status qb_quat_to_euler(qb_context *ctx, const char *seq, qb_const_quat_soa q,
                                  qb_vec3_soa angles, size_t n);

/* ------------------------------------------------------------------------------------------ */
/* Strided interleaved arrays                                                                   */

/*
 * Every core operation over arrays of structs: an array is a view, element i's floats
 * (x, y, z[, w], or a matrix's nine, row-major; one for t or an angle) consecutive at
 * (const char *)data + i * stride. stride is in bytes, a multiple of 4 and at least the
 * element's floats (0: packed), so padded layouts (vec4 points, a quaternion inside a
 * {position, rotation, time} record) are read and written in place of a copy. Results are
 * bit-identical to the SoA calls'. An output may share bytes with an input only within its
 * own element (another field of the same struct, or the very same field: in place); other
 * overlaps, and overlapping outputs, are QB_ERR_INVALID_ARGUMENT. With check_inputs, and on
 * OPENCL, the inputs are staged through packed copies (one allocation of the call's size).
 */
typedef struct {
    const float *data;
    size_t stride;
} qb_strided;
typedef struct {
    float *data;
    size_t stride;
} qb_strided_out;

QB_API qb_status qb_slerp_strided(qb_context *ctx, qb_strided q0, qb_strided q1, qb_strided t,
                                  qb_strided_out out, size_t n);
QB_API qb_status qb_nlerp_strided(qb_context *ctx, qb_strided q0, qb_strided q1, qb_strided t,
                                  qb_strided_out out, size_t n);
QB_API qb_status qb_quat_interp_lie_strided(qb_context *ctx, qb_strided q0, qb_strided q1, qb_strided t,
                                            qb_strided_out out, size_t n);
QB_API qb_status qb_rotate_strided(qb_context *ctx, qb_strided q, qb_strided p, qb_strided_out out, size_t n);
QB_API qb_status qb_quat_mul_strided(qb_context *ctx, qb_strided a, qb_strided b, qb_strided_out out, size_t n);
QB_API qb_status qb_quat_to_mat3_strided(qb_context *ctx, qb_strided q, qb_strided_out m, size_t n);
QB_API qb_status qb_mat3_to_quat_strided(qb_context *ctx, qb_strided m, qb_strided_out out, size_t n);
QB_API qb_status qb_axis_angle_to_quat_strided(qb_context *ctx, qb_strided axis, qb_strided angle,
                                               qb_strided_out out, size_t n);
QB_API qb_status qb_quat_normalize_strided(qb_context *ctx, qb_strided q, qb_strided_out out, size_t n);
QB_API qb_status qb_quat_conjugate_strided(qb_context *ctx, qb_strided q, qb_strided_out out, size_t n);
QB_API qb_status qb_quat_log_strided(qb_context *ctx, qb_strided q, qb_strided_out rotvec, size_t n);
QB_API qb_status qb_quat_exp_strided(qb_context *ctx, qb_strided rotvec, qb_strided_out out, size_t n);
QB_API qb_status qb_quat_from_euler_strided(qb_context *ctx, const char *seq, qb_strided angles,
                                            qb_strided_out out, size_t n);
QB_API qb_status qb_quat_to_euler_strided(qb_context *ctx, const char *seq, qb_strided q,
                                          qb_strided_out angles, size_t n);

/* ------------------------------------------------------------------------------------------ */
/* OpenCL devices and timings (no OpenCL headers needed; cl_mem interop: qbatch_opencl.h)       */

typedef struct {
    int platform, device;       /* indices, as accepted by qb_options.opencl_platform/_device */
    char platform_name[128];
    char device_name[128];
    char device_type[16];       /* "CPU", "GPU", "ACCELERATOR", "OTHER" */
    char version[64];           /* CL_DEVICE_VERSION */
    int compute_units;
    int preferred_float_width;  /* CL_DEVICE_PREFERRED_VECTOR_WIDTH_FLOAT */
    size_t global_mem_bytes;
    int host_unified_memory;    /* shares host memory: host arrays are used without copies */
} qb_opencl_device_desc;

/* Number of OpenCL devices over all platforms (0 without OpenCL or without devices). */
QB_API int qb_opencl_device_count(void);
/* Description of device `index` in [0, qb_opencl_device_count()). */
QB_API qb_status qb_opencl_device_info(int index, qb_opencl_device_desc *out);

typedef struct {
    double build_seconds;       /* program build at qb_context_create */
    int build_cached;           /* non-zero when the build came from PoCL's kernel cache */
    double last_kernel_seconds; /* last call: kernel time from profiling events */
    double last_total_seconds;  /* last call: end to end (mapping or copies included) */
    char device_name[128];
} qb_opencl_stats;

/* Timings of an OPENCL context; QB_ERR_UNSUPPORTED for other backends. */
QB_API qb_status qb_context_opencl_stats(const qb_context *ctx, qb_opencl_stats *out);

/* ------------------------------------------------------------------------------------------ */
/* Memory                                                                                       */

/* 64-byte aligned allocation (a cache line, and one AVX-512 register). NULL on failure. */
QB_API void *qb_aligned_alloc(size_t bytes);
QB_API void qb_aligned_free(void *p);

#ifdef __cplusplus
}
#endif

#endif /* QBATCH_QBATCH_H */
