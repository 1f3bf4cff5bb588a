/*
 * Test and benchmark support: one table of qbatch's operations as users see them (the
 * public API), each with a long-double oracle, its documented error bound and generators
 * for the input classes that stress it. tests/ and bench/ both drive everything from it.
 */
#ifndef QBATCH_QBT_H
#define QBATCH_QBT_H

#include <stddef.h>
#include <stdint.h>

#include "qbatch/qbatch.h"

#define QBT_MAX_STREAMS 9
#define QBT_MAX_CLASSES 10

typedef qb_status (*qbt_call)(qb_context *ctx, const float *const *in, float *const *out, size_t n);
/* one element: inputs gathered in stream order (as in src/ref), outputs likewise */
typedef void (*qbt_oracle)(const float *in, long double *out);
/* one element's inputs of class cls; extrap: slerp/nlerp t in [-1, 2] instead of [0, 1] */
typedef void (*qbt_gen)(int cls, int extrap, uint64_t *rng, float *in);

typedef struct {
    const char *name;
    int n_in, n_out;
    int in_stride[QBT_MAX_STREAMS], out_stride[QBT_MAX_STREAMS];
    int in_floats, out_floats;  /* per element, summed over streams */
    int uses_accuracy;          /* HIGH and FAST differ */
    int has_t;                  /* interpolation: classes run with t in [0,1] and [-1,2] */
    int out_quat;               /* output is a unit quaternion: check its norm too */
    int sign_free;              /* q and -q are the same answer (mat3_to_quat near w = 0) */
    int scale_by_p;             /* bound is relative to |p| (rotate: in[4..6]) */
    double bound[2];            /* [accuracy]: max absolute error per component */
    qbt_call call;
    qbt_oracle oracle;
    qbt_gen gen;
    int n_classes;
    const char *classes[QBT_MAX_CLASSES];
    size_t bytes;               /* bytes moved per element (bandwidth accounting) */
    /* (the fields below are zero for the rows that do not need them) */
    int test_only;              /* a row qbatch-bench leaves out (its suites, --op, --list): the
                                 * Euler rows beyond one from_euler and one to_euler sequence */
    int scale_by_r;             /* with a = |in[0..2]| (quat_exp's rotation vector, from_euler's
                                 * angles): the bound is relative to a for the output's x, y, z
                                 * (about a/2 for small a; the error grows with a for large ones)
                                 * and to max(1, a) for its w */
    int err_mode;               /* how abs_err is measured: QBT_ERR_* */
    const char *seq;            /* the Euler rows' sequence, as passed to the API */
} qbt_op;

/* qbt_op.err_mode */
enum {
    QBT_ERR_COMPONENTS = 0, /* max component error against the oracle (sign_free, scale_by_*) */
    QBT_ERR_LOG,            /* quat_log: as COMPONENTS, divided by min(1, |r|) (relative for
                             * small rotation vectors); at w = +-0 (a half turn) r and -r are
                             * the same answer */
    QBT_ERR_TO_EULER        /* quat_to_euler: the max of (1) the middle angle's error, (2) the
                             * first and third angles' errors modulo 2 pi, each times sin of the
                             * middle angle's distance from gimbal lock (their condition number's
                             * inverse: near the lock only their sum or difference is defined),
                             * (3) the rotation angle between R(out angles) and R(q); out of
                             * range angles are +inf. At gimbal lock (the oracle's middle angle
                             * within 1e-7 of its end) the third angle must be exactly 0 (scipy's
                             * convention) and the first is compared unweighted. */
};

extern const qbt_op qbt_ops[];
extern const int qbt_op_count;
const qbt_op *qbt_find_op(const char *name);

/* The backends the tests enumerate: every value of the public enum from QB_BACKEND_SCALAR to
 * QB_BACKEND_COUNT - 1, in enum order (QB_BACKEND_AUTO names a choice, not a backend);
 * cpu_only leaves out QB_BACKEND_OPENCL. Fills out (room for QB_BACKEND_COUNT) and returns how
 * many. Whether one runs on this machine is qb_backend_available()'s answer. */
int qbt_backends(qb_backend *out, int cpu_only);

/* xorshift64* and helpers */
uint64_t qbt_next(uint64_t *s);
double qbt_uniform(uint64_t *s); /* [0, 1) */
void qbt_random_quat(uint64_t *s, double q[4]);

/* A call's arrays: every stream in its own allocation, optionally offset by `skew` floats from
 * 64-byte alignment (misaligned pointers), with n elements. */
typedef struct {
    const qbt_op *op;
    size_t n;
    float *in_base[QBT_MAX_STREAMS], *out_base[QBT_MAX_STREAMS];
    float *in[QBT_MAX_STREAMS], *out[QBT_MAX_STREAMS];
} qbt_buffers;

int qbt_alloc(qbt_buffers *b, const qbt_op *op, size_t n, int skew);
void qbt_free(qbt_buffers *b);
/* fill element range [0, n) with class cls (extrap as for qbt_gen), from seed */
void qbt_fill(qbt_buffers *b, int cls, int extrap, uint64_t seed);
void qbt_fill_mixed(qbt_buffers *b, int extrap, uint64_t seed); /* classes interleaved */
/* gather element i's inputs / outputs in stream order */
void qbt_gather_in(const qbt_buffers *b, size_t i, float *v);
void qbt_gather_out(const qbt_buffers *b, size_t i, float *v);
qb_status qbt_run(qb_context *ctx, qbt_buffers *b);

/* Error of element i against the oracle: the max absolute component error (scaled for
 * rotate, exp and from_euler; other measures per err_mode), and |norm - 1| of quaternion
 * outputs. */
typedef struct {
    double abs_err;     /* max over components of |out - oracle| (divided by |p| for rotate), or
                         * err_mode's measure: what the bound applies to */
    double norm_err;    /* | |out| - 1 | (quaternion outputs), else 0 */
    double angle_err;   /* rotation angle between out and oracle (quaternion outputs; to_euler:
                         * between R(out angles) and R(q)), rad */
} qbt_err;
qbt_err qbt_element_error(const qbt_op *op, const float *in, const float *out);

/* ulp distance between two floats (0 if bit-identical, huge for NaN vs number) */
uint32_t qbt_ulp_diff(float a, float b);

#endif /* QBATCH_QBT_H */
