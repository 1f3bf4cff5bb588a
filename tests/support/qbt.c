/* The operation table for tests and benchmarks: public calls, long-double oracles, bounds
 * and input generators (qbt.h). */
#include "qbt.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* ---- backends ------------------------------------------------------------------------ */

int qbt_backends(qb_backend *out, int cpu_only)
{
    int n = 0;
    for (int b = QB_BACKEND_SCALAR; b < QB_BACKEND_COUNT; b++)
        if (!cpu_only || b != QB_BACKEND_OPENCL) out[n++] = (qb_backend)b;
    return n;
}

/* ---- random numbers ------------------------------------------------------------------ */

uint64_t qbt_next(uint64_t *s)
{
    uint64_t x = *s ? *s : 0x9E3779B97F4A7C15ull;
    x ^= x >> 12, x ^= x << 25, x ^= x >> 27;
    *s = x;
    return x * 2685821657736338717ull;
}

double qbt_uniform(uint64_t *s) { return (double)(qbt_next(s) >> 11) * (1.0 / 9007199254740992.0); }

static double urange(uint64_t *s, double lo, double hi) { return lo + (hi - lo) * qbt_uniform(s); }

/* uniform on S^3 by rejection from the cube */
void qbt_random_quat(uint64_t *s, double q[4])
{
    double n;
    do {
        n = 0;
        for (int i = 0; i < 4; i++) q[i] = urange(s, -1, 1), n += q[i] * q[i];
    } while (n > 1 || n < 1e-4);
    n = sqrt(n);
    for (int i = 0; i < 4; i++) q[i] /= n;
}

static void random_dir(uint64_t *s, double v[3])
{
    double n;
    do {
        n = 0;
        for (int i = 0; i < 3; i++) v[i] = urange(s, -1, 1), n += v[i] * v[i];
    } while (n > 1 || n < 1e-4);
    n = sqrt(n);
    for (int i = 0; i < 3; i++) v[i] /= n;
}

static void to_float(const double *d, float *f, int k)
{
    for (int i = 0; i < k; i++) f[i] = (float)d[i];
}

/* ---- long-double quaternion helpers ---------------------------------------------------- */

typedef long double ld;

static void unitl(const float *q, ld *u)
{
    ld n = sqrtl((ld)q[0] * q[0] + (ld)q[1] * q[1] + (ld)q[2] * q[2] + (ld)q[3] * q[3]);
    for (int i = 0; i < 4; i++) u[i] = q[i] / n;
}

static void qmull(const ld *a, const ld *b, ld *r)
{
    ld x = a[3] * b[0] + b[3] * a[0] + a[1] * b[2] - a[2] * b[1];
    ld y = a[3] * b[1] + b[3] * a[1] + a[2] * b[0] - a[0] * b[2];
    ld z = a[3] * b[2] + b[3] * a[2] + a[0] * b[1] - a[1] * b[0];
    ld w = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
    r[0] = x, r[1] = y, r[2] = z, r[3] = w;
}

static void mat_of_quatl(const ld *q, ld *m)
{
    ld x = q[0], y = q[1], z = q[2], w = q[3];
    m[0] = 1 - 2 * (y * y + z * z), m[1] = 2 * (x * y - w * z), m[2] = 2 * (x * z + w * y);
    m[3] = 2 * (x * y + w * z), m[4] = 1 - 2 * (x * x + z * z), m[5] = 2 * (y * z - w * x);
    m[6] = 2 * (x * z - w * y), m[7] = 2 * (y * z + w * x), m[8] = 1 - 2 * (x * x + y * y);
}

static ld sincl(ld x) { return fabsl(x) < 1e-6L ? 1 - x * x / 6 : sinl(x) / x; }

/* ---- oracles: independent of src/ref (other formulas, long double) -------------------- */

/* Lie-group route: slerp = q0 (q0^-1 q1)^t, the power through the axis-angle of q0^-1 q1. */
static void oracle_slerp_q(const float *in, int flip, ld *out)
{
    ld a[4], b[4], ac[4], r[4], e[4];
    unitl(in, a);
    unitl(in + 4, b);
    ld t = in[8];
    ld d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    if ((d < 0) != (flip != 0))
        for (int i = 0; i < 4; i++) b[i] = -b[i];
    ac[0] = -a[0], ac[1] = -a[1], ac[2] = -a[2], ac[3] = a[3];
    qmull(ac, b, r);
    ld vn = sqrtl(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    ld phi = atan2l(vn, r[3]);
    ld k = vn > 0 ? phi / vn : 1 / r[3]; /* phi / |v|, the limit at |v| = 0 */
    ld s = t * k * sincl(t * phi);
    e[0] = s * r[0], e[1] = s * r[1], e[2] = s * r[2], e[3] = cosl(t * phi);
    qmull(a, e, out);
}
static void oracle_slerp(const float *in, ld *out) { oracle_slerp_q(in, 0, out); }

static void oracle_nlerp_q(const float *in, int flip, ld *out)
{
    ld a[4], b[4];
    unitl(in, a);
    unitl(in + 4, b);
    ld t = in[8], d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    ld sg = ((d < 0) != (flip != 0)) ? -1 : 1, n = 0;
    for (int i = 0; i < 4; i++) out[i] = (1 - t) * a[i] + t * sg * b[i], n += out[i] * out[i];
    n = sqrtl(n);
    for (int i = 0; i < 4; i++) out[i] /= n;
}
static void oracle_nlerp(const float *in, ld *out) { oracle_nlerp_q(in, 0, out); }

/* R(q) p with the matrix of q / |q| */
static void oracle_rotate(const float *in, ld *out)
{
    ld q[4], m[9];
    unitl(in, q);
    mat_of_quatl(q, m);
    for (int r = 0; r < 3; r++) out[r] = m[3 * r] * in[4] + m[3 * r + 1] * in[5] + m[3 * r + 2] * in[6];
}

static void oracle_quat_mul(const float *in, ld *out)
{
    ld a[4], b[4];
    for (int i = 0; i < 4; i++) a[i] = in[i], b[i] = in[4 + i];
    qmull(a, b, out);
}

static void oracle_quat_to_mat3(const float *in, ld *out)
{
    ld q[4];
    unitl(in, q);
    mat_of_quatl(q, out);
}

/* the unit quaternion whose matrix is nearest (for the inputs used: R of a unit q, rounded)
 * by Shepperd's pivot in long double; sign fixed later (sign_free) */
static void oracle_mat3_to_quat(const float *in, ld *out)
{
    ld m[9], q[4];
    for (int i = 0; i < 9; i++) m[i] = in[i];
    ld c[4] = {1 + m[0] - m[4] - m[8], 1 - m[0] + m[4] - m[8], 1 - m[0] - m[4] + m[8], 1 + m[0] + m[4] + m[8]};
    int p = 0;
    for (int i = 1; i < 4; i++)
        if (c[i] > c[p]) p = i;
    ld r = 0.5L * sqrtl(c[p]), s = 0.25L / r;
    ld dx = m[7] - m[5], dy = m[2] - m[6], dz = m[3] - m[1];
    ld sxy = m[1] + m[3], sxz = m[2] + m[6], syz = m[5] + m[7];
    switch (p) {
    case 0: q[0] = r, q[1] = sxy * s, q[2] = sxz * s, q[3] = dx * s; break;
    case 1: q[1] = r, q[0] = sxy * s, q[2] = syz * s, q[3] = dy * s; break;
    case 2: q[2] = r, q[0] = sxz * s, q[1] = syz * s, q[3] = dz * s; break;
    default: q[3] = r, q[0] = dx * s, q[1] = dy * s, q[2] = dz * s; break;
    }
    ld n = sqrtl(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (int i = 0; i < 4; i++) out[i] = q[i] / n;
}

static void oracle_axis_angle(const float *in, ld *out)
{
    ld n = sqrtl((ld)in[0] * in[0] + (ld)in[1] * in[1] + (ld)in[2] * in[2]);
    ld h = (ld)in[3] / 2, s = sinl(h) / n;
    out[0] = in[0] * s, out[1] = in[1] * s, out[2] = in[2] * s, out[3] = cosl(h);
}

static void oracle_normalize(const float *in, ld *out) { unitl(in, out); }

/* ---- generators ------------------------------------------------------------------------ */

/* q1 = q0 (rotation by `angle` about a random axis), in double */
static void near_rotation(uint64_t *s, const double *q0, double angle, double *q1)
{
    double n[3];
    random_dir(s, n);
    double h = angle / 2, e[4] = {n[0] * sin(h), n[1] * sin(h), n[2] * sin(h), cos(h)};
    ld a[4] = {q0[0], q0[1], q0[2], q0[3]}, b[4] = {e[0], e[1], e[2], e[3]}, r[4];
    qmull(a, b, r);
    for (int i = 0; i < 4; i++) q1[i] = (double)r[i];
}

enum { C_UNIFORM, C_IDENTICAL, C_OPPOSITE, C_NEAR_ID, C_NEAR_OPP, C_DOT0, C_T_ENDS };

static void gen_interp(int cls, int extrap, uint64_t *s, float *in)
{
    double q0[4], q1[4];
    qbt_random_quat(s, q0);
    switch (cls) {
    case C_IDENTICAL: memcpy(q1, q0, sizeof q1); break;
    case C_OPPOSITE: for (int i = 0; i < 4; i++) q1[i] = -q0[i]; break;
    case C_NEAR_ID:
    case C_NEAR_OPP:
        near_rotation(s, q0, pow(10, urange(s, -7, -2)), q1);
        if (cls == C_NEAR_OPP)
            for (int i = 0; i < 4; i++) q1[i] = -q1[i];
        break;
    case C_DOT0: {
        double v[4], d = 0, n = 0, eps = pow(10, urange(s, -8, -3)) * (qbt_next(s) & 1 ? 1 : -1);
        qbt_random_quat(s, v);
        for (int i = 0; i < 4; i++) d += v[i] * q0[i];
        for (int i = 0; i < 4; i++) v[i] -= d * q0[i], n += v[i] * v[i];
        n = sqrt(n);
        for (int i = 0; i < 4; i++) q1[i] = v[i] / n * sqrt(1 - eps * eps) + eps * q0[i];
        break;
    }
    default: qbt_random_quat(s, q1); break;
    }
    to_float(q0, in, 4);
    to_float(q1, in + 4, 4);
    if (cls == C_T_ENDS) in[8] = (float)(qbt_next(s) & 1);
    else in[8] = extrap ? (float)urange(s, -1, 2) : (float)qbt_uniform(s);
}

static void gen_rotate(int cls, int extrap, uint64_t *s, float *in)
{
    (void)extrap;
    double q[4], p[3];
    qbt_random_quat(s, q);
    if (cls == 1) q[0] = q[1] = q[2] = 0, q[3] = 1;
    if (cls == 2) { /* half turn: w = 0 */
        double v[3];
        random_dir(s, v);
        q[0] = v[0], q[1] = v[1], q[2] = v[2], q[3] = 0;
    }
    random_dir(s, p);
    double r = pow(10, urange(s, -3, 3));
    for (int i = 0; i < 3; i++) p[i] *= r;
    to_float(q, in, 4);
    to_float(p, in + 4, 3);
}

static void gen_quat_mul(int cls, int extrap, uint64_t *s, float *in)
{
    (void)extrap;
    double a[4], b[4];
    qbt_random_quat(s, a);
    qbt_random_quat(s, b);
    if (cls == 1) b[0] = b[1] = b[2] = 0, b[3] = 1;
    if (cls == 2) b[0] = -a[0], b[1] = -a[1], b[2] = -a[2], b[3] = a[3];
    to_float(a, in, 4);
    to_float(b, in + 4, 4);
}

/* quaternions with structure: 0 uniform, 1 identity, 2 half turns, 3 coordinate-axis half
 * turns, 4 near half turns (w ~ 1e-4) */
static void special_quat(int cls, uint64_t *s, double *q)
{
    qbt_random_quat(s, q);
    if (cls == 1) q[0] = q[1] = q[2] = 0, q[3] = 1;
    if (cls == 2 || cls == 4) {
        double v[3], w = cls == 4 ? pow(10, urange(s, -6, -2)) : 0;
        random_dir(s, v);
        for (int i = 0; i < 3; i++) q[i] = v[i] * sqrt(1 - w * w);
        q[3] = w;
    }
    if (cls == 3) {
        int a = (int)(qbt_next(s) % 3);
        q[0] = q[1] = q[2] = q[3] = 0;
        q[a] = 1;
    }
}

static void gen_quat_to_mat3(int cls, int extrap, uint64_t *s, float *in)
{
    (void)extrap;
    double q[4];
    special_quat(cls, s, q);
    to_float(q, in, 4);
}

static void gen_mat3_to_quat(int cls, int extrap, uint64_t *s, float *in)
{
    (void)extrap;
    double q[4];
    special_quat(cls, s, q);
    ld ql[4] = {q[0], q[1], q[2], q[3]}, m[9];
    mat_of_quatl(ql, m);
    for (int i = 0; i < 9; i++) in[i] = (float)m[i];
}

static void gen_axis_angle(int cls, int extrap, uint64_t *s, float *in)
{
    (void)extrap;
    double v[3];
    random_dir(s, v);
    double r = pow(10, urange(s, -3, 3));
    for (int i = 0; i < 3; i++) in[i] = (float)(v[i] * r);
    in[3] = cls == 1 ? (float)urange(s, -1e4, 1e4) : cls == 2 ? 0.0f : (float)urange(s, -4 * M_PI, 4 * M_PI);
}

static void gen_normalize(int cls, int extrap, uint64_t *s, float *in)
{
    (void)extrap;
    double q[4];
    qbt_random_quat(s, q);
    double r = cls == 0 ? 1 + urange(s, -1e-3, 1e-3) : pow(10, urange(s, -15, 15));
    for (int i = 0; i < 4; i++) in[i] = (float)(q[i] * r);
}

/* ---- calls through the public API -------------------------------------------------------- */

#define CQ(p, k) ((qb_const_quat_soa){p[k], p[k + 1], p[k + 2], p[k + 3]})
#define OQ(p, k) ((qb_quat_soa){p[k], p[k + 1], p[k + 2], p[k + 3]})

static qb_status call_slerp(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_slerp(c, CQ(i, 0), CQ(i, 4), i[8], OQ(o, 0), n);
}
static qb_status call_nlerp(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_nlerp(c, CQ(i, 0), CQ(i, 4), i[8], OQ(o, 0), n);
}
static qb_status call_rotate(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_rotate(c, CQ(i, 0), (qb_const_vec3_soa){i[4], i[5], i[6]},
                     (qb_vec3_soa){o[0], o[1], o[2]}, n);
}
static qb_status call_quat_mul(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_quat_mul(c, CQ(i, 0), CQ(i, 4), OQ(o, 0), n);
}
static qb_status call_quat_to_mat3(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    qb_mat3_soa m;
    for (int k = 0; k < 9; k++) m.m[k] = o[k];
    return qb_quat_to_mat3(c, CQ(i, 0), m, n);
}
static qb_status call_mat3_to_quat(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    qb_const_mat3_soa m;
    for (int k = 0; k < 9; k++) m.m[k] = i[k];
    return qb_mat3_to_quat(c, m, OQ(o, 0), n);
}
static qb_status call_axis_angle(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_axis_angle_to_quat(c, (qb_const_vec3_soa){i[0], i[1], i[2]}, i[3], OQ(o, 0), n);
}
static qb_status call_normalize(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_quat_normalize(c, CQ(i, 0), OQ(o, 0), n);
}
static qb_status call_slerp_aos(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_slerp_aos(c, i[0], i[1], i[2], o[0], n);
}
static qb_status call_nlerp_aos(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_nlerp_aos(c, i[0], i[1], i[2], o[0], n);
}
static qb_status call_rotate_aos(qb_context *c, const float *const *i, float *const *o, size_t n)
{
    return qb_rotate_aos(c, i[0], i[1], o[0], n);
}

#define ONES9 {1, 1, 1, 1, 1, 1, 1, 1, 1}
#define INTERP_CLASSES 7, {"uniform", "identical", "opposite", "near-identical", "near-opposite", "dot~0", "t-ends"}

const qbt_op qbt_ops[] = {
    {"slerp", 9, 4, ONES9, ONES9, 9, 4, 1, 1, 1, 0, 0, {3e-7, 1e-6}, call_slerp, oracle_slerp, gen_interp, INTERP_CLASSES, 52},
    {"nlerp", 9, 4, ONES9, ONES9, 9, 4, 0, 1, 1, 0, 0, {3e-7, 3e-7}, call_nlerp, oracle_nlerp, gen_interp, INTERP_CLASSES, 52},
    {"rotate", 7, 3, ONES9, ONES9, 7, 3, 0, 0, 0, 0, 1, {5e-7, 5e-7}, call_rotate, oracle_rotate, gen_rotate, 3, {"uniform", "identity", "half-turn"}, 40},
    {"quat_mul", 8, 4, ONES9, ONES9, 8, 4, 0, 0, 0, 0, 0, {3e-7, 3e-7}, call_quat_mul, oracle_quat_mul, gen_quat_mul, 3, {"uniform", "identity", "inverse"}, 48},
    {"quat_to_mat3", 4, 9, ONES9, ONES9, 4, 9, 0, 0, 0, 0, 0, {3e-7, 3e-7}, call_quat_to_mat3, oracle_quat_to_mat3, gen_quat_to_mat3, 5, {"uniform", "identity", "half-turn", "axis-half-turn", "near-half-turn"}, 52},
    {"mat3_to_quat", 9, 4, ONES9, ONES9, 9, 4, 0, 0, 1, 1, 0, {3e-7, 3e-7}, call_mat3_to_quat, oracle_mat3_to_quat, gen_mat3_to_quat, 5, {"uniform", "identity", "half-turn", "axis-half-turn", "near-half-turn"}, 52},
    {"axis_angle_to_quat", 4, 4, ONES9, ONES9, 4, 4, 0, 0, 1, 0, 0, {3e-7, 3e-7}, call_axis_angle, oracle_axis_angle, gen_axis_angle, 3, {"uniform", "large-angle", "zero-angle"}, 32},
    {"quat_normalize", 4, 4, ONES9, ONES9, 4, 4, 0, 0, 1, 0, 0, {3e-7, 3e-7}, call_normalize, oracle_normalize, gen_normalize, 2, {"near-unit", "any-scale"}, 32},
    {"slerp_aos", 3, 1, {4, 4, 1}, {4}, 9, 4, 1, 1, 1, 0, 0, {3e-7, 1e-6}, call_slerp_aos, oracle_slerp, gen_interp, INTERP_CLASSES, 52},
    {"nlerp_aos", 3, 1, {4, 4, 1}, {4}, 9, 4, 0, 1, 1, 0, 0, {3e-7, 3e-7}, call_nlerp_aos, oracle_nlerp, gen_interp, INTERP_CLASSES, 52},
    {"rotate_aos", 2, 1, {4, 3}, {3}, 7, 3, 0, 0, 0, 0, 1, {5e-7, 5e-7}, call_rotate_aos, oracle_rotate, gen_rotate, 3, {"uniform", "identity", "half-turn"}, 40},
};
const int qbt_op_count = (int)(sizeof qbt_ops / sizeof qbt_ops[0]);

const qbt_op *qbt_find_op(const char *name)
{
    for (int i = 0; i < qbt_op_count; i++)
        if (!strcmp(qbt_ops[i].name, name)) return &qbt_ops[i];
    return NULL;
}

/* ---- buffers ------------------------------------------------------------------------------ */

int qbt_alloc(qbt_buffers *b, const qbt_op *op, size_t n, int skew)
{
    memset(b, 0, sizeof *b);
    b->op = op, b->n = n;
    for (int k = 0; k < op->n_in; k++) {
        b->in_base[k] = qb_aligned_alloc((n * (size_t)op->in_stride[k] + (size_t)skew + 16) * sizeof(float));
        if (!b->in_base[k]) return qbt_free(b), -1;
        b->in[k] = b->in_base[k] + skew;
    }
    for (int k = 0; k < op->n_out; k++) {
        b->out_base[k] = qb_aligned_alloc((n * (size_t)op->out_stride[k] + (size_t)skew + 16) * sizeof(float));
        if (!b->out_base[k]) return qbt_free(b), -1;
        b->out[k] = b->out_base[k] + skew;
        memset(b->out[k], 0, n * (size_t)op->out_stride[k] * sizeof(float));
    }
    return 0;
}

void qbt_free(qbt_buffers *b)
{
    for (int k = 0; k < QBT_MAX_STREAMS; k++) qb_aligned_free(b->in_base[k]), qb_aligned_free(b->out_base[k]);
    memset(b, 0, sizeof *b);
}

static void scatter_in(qbt_buffers *b, size_t i, const float *v)
{
    int j = 0;
    for (int k = 0; k < b->op->n_in; k++)
        for (int c = 0; c < b->op->in_stride[k]; c++) b->in[k][i * (size_t)b->op->in_stride[k] + (size_t)c] = v[j++];
}

void qbt_gather_in(const qbt_buffers *b, size_t i, float *v)
{
    int j = 0;
    for (int k = 0; k < b->op->n_in; k++)
        for (int c = 0; c < b->op->in_stride[k]; c++) v[j++] = b->in[k][i * (size_t)b->op->in_stride[k] + (size_t)c];
}

void qbt_gather_out(const qbt_buffers *b, size_t i, float *v)
{
    int j = 0;
    for (int k = 0; k < b->op->n_out; k++)
        for (int c = 0; c < b->op->out_stride[k]; c++) v[j++] = b->out[k][i * (size_t)b->op->out_stride[k] + (size_t)c];
}

void qbt_fill(qbt_buffers *b, int cls, int extrap, uint64_t seed)
{
    uint64_t s = seed * 0x9E3779B97F4A7C15ull + 1;
    float v[QBT_MAX_STREAMS * 4];
    for (size_t i = 0; i < b->n; i++) {
        b->op->gen(cls, extrap, &s, v);
        scatter_in(b, i, v);
    }
}

void qbt_fill_mixed(qbt_buffers *b, int extrap, uint64_t seed)
{
    uint64_t s = seed * 0x9E3779B97F4A7C15ull + 7;
    float v[QBT_MAX_STREAMS * 4];
    for (size_t i = 0; i < b->n; i++) {
        b->op->gen((int)(qbt_next(&s) % (uint64_t)b->op->n_classes), extrap, &s, v);
        scatter_in(b, i, v);
    }
}

qb_status qbt_run(qb_context *ctx, qbt_buffers *b)
{
    return b->op->call(ctx, (const float *const *)b->in, b->out, b->n);
}

/* ---- errors -------------------------------------------------------------------------------- */

/* the angle between the rotations of quaternions a and b, either sign: 4 atan2(|a - b|, |a + b|)
 * on the nearer sign (for unit ones |a -+ b| = 2 sin, 2 cos of a quarter of that angle) */
static ld rotation_anglel(const ld *a, const ld *b)
{
    ld dm = 0, dp = 0;
    for (int i = 0; i < 4; i++) dm += (a[i] - b[i]) * (a[i] - b[i]), dp += (a[i] + b[i]) * (a[i] + b[i]);
    dm = sqrtl(dm), dp = sqrtl(dp);
    return 4 * atan2l(dm < dp ? dm : dp, dm < dp ? dp : dm);
}

static qbt_err error_vs(const qbt_op *op, const float *in, const float *out, const ld *ref)
{
    qbt_err e = {0, 0, 0};
    ld scale = 1;
    if (op->scale_by_p) {
        scale = sqrtl((ld)in[4] * in[4] + (ld)in[5] * in[5] + (ld)in[6] * in[6]);
        if (scale < 1e-30L) scale = 1e-30L;
    }
    int flip = 0;
    if (op->sign_free) {
        ld d = 0;
        for (int i = 0; i < 4; i++) d += out[i] * ref[i];
        flip = d < 0;
    }
    for (int i = 0; i < op->out_floats; i++) {
        ld r = flip ? -ref[i] : ref[i];
        double a = (double)(fabsl(out[i] - r) / scale);
        if (!(a <= e.abs_err)) e.abs_err = isnan(a) ? INFINITY : a;
    }
    if (op->out_quat) {
        ld n = 0, o[4];
        for (int i = 0; i < 4; i++) n += (ld)out[i] * out[i], o[i] = out[i];
        e.norm_err = (double)fabsl(sqrtl(n) - 1);
        e.angle_err = (double)rotation_anglel(o, ref);
        if (isnan(e.norm_err)) e.norm_err = INFINITY, e.angle_err = INFINITY;
    }
    return e;
}

qbt_err qbt_element_error(const qbt_op *op, const float *in, const float *out)
{
    ld ref[QBT_MAX_STREAMS * 4];
    op->oracle(in, ref);
    qbt_err e = error_vs(op, in, out, ref);
    if (op->has_t) {
        /* within 1e-6 of dot = 0 both arcs are equally short to float precision: accept either */
        ld d = 0, n0 = 0, n1 = 0;
        for (int i = 0; i < 4; i++) d += (ld)in[i] * in[4 + i], n0 += (ld)in[i] * in[i], n1 += (ld)in[4 + i] * in[4 + i];
        if (fabsl(d) < 1e-6L * sqrtl(n0 * n1)) {
            if (op->oracle == oracle_slerp) oracle_slerp_q(in, 1, ref);
            else oracle_nlerp_q(in, 1, ref);
            qbt_err f = error_vs(op, in, out, ref);
            if (f.abs_err < e.abs_err) e = f;
        }
    }
    return e;
}

uint32_t qbt_ulp_diff(float a, float b)
{
    if (isnan(a) || isnan(b)) return isnan(a) && isnan(b) ? 0 : UINT32_MAX;
    int32_t ia, ib;
    memcpy(&ia, &a, 4), memcpy(&ib, &b, 4);
    if (ia < 0) ia = (int32_t)(0x80000000u - (uint32_t)ia);
    if (ib < 0) ib = (int32_t)(0x80000000u - (uint32_t)ib);
    int64_t d = (int64_t)ia - ib;
    return (uint32_t)(d < 0 ? -d : d);
}
