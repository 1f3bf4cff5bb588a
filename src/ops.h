/*
 * The internal contract between the API layer (api.c) and the backends.
 *
 * Every operation is a map over n elements: it reads a few input streams and writes a few
 * output streams, element i of every output depending only on element i of the inputs. A
 * stream is a float pointer plus a stride in floats per element (1 for an SoA component
 * array, 4 for AoS quaternions, 3 for AoS points). That one shape lets the API layer check
 * arguments, split work across threads and run every backend the same way, and lets the
 * tests drive every (operation, backend) pair from one table.
 */
#ifndef QBATCH_OPS_H
#define QBATCH_OPS_H

#include <stddef.h>

#include "qbatch/qbatch.h"

typedef enum {
    QB_OP_SLERP = 0,
    QB_OP_NLERP,
    QB_OP_ROTATE,
    QB_OP_QUAT_MUL,
    QB_OP_QUAT_TO_MAT3,
    QB_OP_MAT3_TO_QUAT,
    QB_OP_AXIS_ANGLE_TO_QUAT,
    QB_OP_QUAT_NORMALIZE,
    QB_OP_SLERP_AOS,
    QB_OP_NLERP_AOS,
    QB_OP_ROTATE_AOS,
    QB_OP_QUAT_CONJUGATE,
    QB_OP_QUAT_LOG,
    QB_OP_QUAT_EXP,
    QB_OP_QUAT_INTERP_LIE,
    /* Euler angles in the canonical frame of src/simd/euler.h, one op per kernel instance:
     * + 2 for proper sequences, + 1 for e = -1 (and to_euler + 4 for intrinsic angles) */
    QB_OP_FROM_EULER,
    QB_OP_FROM_EULER_LAST = QB_OP_FROM_EULER + 3,
    QB_OP_TO_EULER,
    QB_OP_TO_EULER_LAST = QB_OP_TO_EULER + 7,
    QB_OP_COUNT
} qb_op;

#define QB_MAX_IN 9
#define QB_MAX_OUT 9

/* What a group of input streams holds, for the input checks. */
typedef enum {
    QB_IN_QUAT,   /* a unit quaternion: 4 SoA streams or 1 AoS stream of stride 4 */
    QB_IN_QUAT_ANY, /* a finite, non-zero quaternion of any length (normalize's input) */
    QB_IN_VEC3,   /* a point: 3 SoA streams or 1 AoS stream of stride 3 */
    QB_IN_SCALAR, /* one float per element (t, angle) */
    QB_IN_AXIS,   /* a rotation axis: 3 SoA streams, must be non-zero */
    QB_IN_MAT3    /* a rotation matrix: 9 SoA streams */
} qb_in_kind;

typedef struct {
    const char *name;           /* "slerp", "rotate_aos", ... */
    int n_in, n_out;            /* stream counts */
    unsigned char in_stride[QB_MAX_IN];   /* floats per element */
    unsigned char out_stride[QB_MAX_OUT];
    int n_groups;               /* input groups, in stream order, for qb_check_inputs */
    qb_in_kind groups[4];
    int uses_accuracy;          /* HIGH and FAST are different kernels */
    size_t bytes_per_element;   /* what one element moves: inputs read + outputs written */
    const char *in_names[QB_MAX_IN];   /* for messages: "q0.x", "t", ... */
    const char *out_names[QB_MAX_OUT];
    const char *group_names[4];
} qb_op_desc;

extern const qb_op_desc qb_op_descs[QB_OP_COUNT];

/* The streams of one call (or of one thread's share of it). */
typedef struct {
    const float *in[QB_MAX_IN];
    float *out[QB_MAX_OUT];
} qb_streams;

/* A kernel processes elements [0, n) of the streams it is given. */
typedef void (*qb_kernel)(const qb_streams *s, size_t n);

/* The input checks' screen over elements [i0, i0 + m) of op d's inputs (src/check.c has the
 * bounds): non-zero when some element may be bad, -1 when this form does not take the layout. */
typedef int (*qb_screen_fn)(const qb_op_desc *d, const qb_streams *s, size_t i0, size_t m, float lo, float hi,
                            float lim, float margin);

/* One backend's function table, filled at build time and picked once at start-up. */
typedef struct {
    qb_kernel fn[QB_OP_COUNT][2]; /* [op][qb_accuracy] */
    qb_screen_fn screen;          /* NULL: check.c's own */
} qb_kernel_table;

extern const qb_kernel_table qb_table_scalar;
extern const qb_kernel_table qb_table_sse41;
extern const qb_kernel_table qb_table_avx2;
extern const qb_kernel_table qb_table_avx512;

#endif /* QBATCH_OPS_H */
