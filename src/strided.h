/* The strided interleaved forms (qbatch.h, "Strided interleaved arrays"): any op of src/ops.h's
 * table over arrays of structs, through its SoA kernels. */
#ifndef QBATCH_STRIDED_H
#define QBATCH_STRIDED_H

#include "context.h"

/* One strided array: element i's comps floats at (const char *)data + i * stride. */
typedef struct {
    const float *data;
    size_t stride; /* bytes; 0 is packed (comps floats) */
    int comps;
    const char *name;
} qb_sview;

/* An op's call over views: in[v] and out[v] the arrays, in_map[k] / out_map[k] which view and
 * component SoA stream k of the op reads or writes (view * 16 + component). */
typedef struct {
    qb_sview in[4], out[4];
    int n_in, n_out;
    unsigned char in_map[QB_MAX_IN], out_map[QB_MAX_OUT];
} qb_strided_call;

/* Checks the views (NULL, strides, overlaps), then runs op over n elements: in blocks through
 * the CPU kernel table, or staged through packed SoA copies (input checks, OpenCL). */
qb_status qb_run_strided(qb_context *ctx, qb_op op, const char *fn, qb_strided_call *c, size_t n);

#endif /* QBATCH_STRIDED_H */
