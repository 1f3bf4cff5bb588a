/*
 * libFuzzer harness for the public API (include/qbatch/qbatch.h), CPU backends only.
 *
 * Input layout: a 12-byte header, then the float bit patterns of the inputs (repeated to fill
 * every stream; NaN, inf, subnormals and huge values come from raw bytes):
 *   [0] backend (among the available CPU ones)   [1] operation
 *   [2] bit 0 accuracy FAST, bit 1 check_inputs, bits 2-3 aliasing (0 disjoint, 1 exact in
 *       place, 2 a partial overlap, 3 a NULL stream), bit 4 "nice" inputs (unit quaternions,
 *       rotation matrices, t in [-1, 2], from the raw floats)
 *   [3..4] n (0..300)   [5] which element stays raw among nice ones   [6] alias choice
 *   [7..11] per-stream misalignment, one nibble per stream (0..15 floats off a 64-byte line)
 *   ([5] xor [6] also picks the Euler operations' sequence: one of the 24, or a bad one)
 * Operations are numbered as in ops[] below; new ones are added at the end, so that the seed
 * corpus (tests/fuzz/corpus/fuzz_api/opNN_*: [1] = NN) keeps its meaning.
 * Every stream is exactly n * stride floats ending where an inaccessible page begins, so any
 * access past it faults, instrumented code or not. Checks: the status is one the contract allows; a refused call
 * (QB_ERR_INVALID_ARGUMENT, QB_ERR_INVALID_INPUT) wrote nothing; with check_inputs any
 * non-finite input is refused; in place gives the same floats as out of place; for valid unit
 * inputs the outputs are finite (and unit where the operation says so; Euler angles in their
 * ranges; the conjugate exact for any input); a bad Euler sequence is refused whatever the
 * rest. Contexts are created
 * once per (backend, accuracy, check) and cached. Prints nothing unless a check fails.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include <qbatch/qbatch.h>

#define CHECK(c)                                                                             \
    do {                                                                                     \
        if (!(c)) {                                                                          \
            fprintf(stderr, "fuzz_api: %s:%d: check failed: %s (op %s, backend %s, n %zu, "  \
                    "status %d)\n", __FILE__, __LINE__, #c, g_op_name, g_be_name, g_n, g_st); \
            abort();                                                                         \
        }                                                                                    \
    } while (0)

static const char *g_op_name = "", *g_be_name = "";
static size_t g_n;
static int g_st;

/* input groups: K_QUAT_ANY any finite quaternion (the conjugate's), K_ROTVEC a rotation vector
 * (exp: |r| < 25000), K_ANGLES Euler angles (|angle| < 25000) */
enum { K_QUAT, K_VEC3, K_SCALAR, K_MAT3, K_AXIS, K_QUAT_ANY, K_ROTVEC, K_ANGLES };
enum { MAXS = 9 };

typedef struct {
    const char *name;
    int n_in, n_out;     /* streams */
    int in_stride[MAXS]; /* floats per element of each stream */
    int out_stride;      /* the same for every output stream */
    int n_groups;
    int groups[3];       /* kinds, in stream order (SoA: 4, 3, 1 or 9 streams; AoS: 1) */
    int unit_out;        /* the output is a unit quaternion for valid inputs */
    int soa;
    int euler;           /* takes a sequence; 2: outputs Euler angles (to_euler) */
} op_desc;

enum { OP_SLERP, OP_NLERP, OP_SLERP_AOS, OP_NLERP_AOS, OP_ROTATE, OP_ROTATE_AOS, OP_MUL,
       OP_TO_MAT3, OP_FROM_MAT3, OP_AXIS_ANGLE, OP_NORMALIZE, OP_CONJUGATE, OP_LOG, OP_EXP,
       OP_INTERP_LIE, OP_FROM_EULER, OP_TO_EULER, OP_COUNT };

static const op_desc ops[OP_COUNT] = {
    [OP_SLERP] = {"slerp", 9, 4, {1, 1, 1, 1, 1, 1, 1, 1, 1}, 1, 3, {K_QUAT, K_QUAT, K_SCALAR}, 1, 1, 0},
    [OP_NLERP] = {"nlerp", 9, 4, {1, 1, 1, 1, 1, 1, 1, 1, 1}, 1, 3, {K_QUAT, K_QUAT, K_SCALAR}, 1, 1, 0},
    [OP_SLERP_AOS] = {"slerp_aos", 3, 1, {4, 4, 1}, 4, 3, {K_QUAT, K_QUAT, K_SCALAR}, 1, 0, 0},
    [OP_NLERP_AOS] = {"nlerp_aos", 3, 1, {4, 4, 1}, 4, 3, {K_QUAT, K_QUAT, K_SCALAR}, 1, 0, 0},
    [OP_ROTATE] = {"rotate", 7, 3, {1, 1, 1, 1, 1, 1, 1}, 1, 2, {K_QUAT, K_VEC3}, 0, 1, 0},
    [OP_ROTATE_AOS] = {"rotate_aos", 2, 1, {4, 3}, 3, 2, {K_QUAT, K_VEC3}, 0, 0, 0},
    [OP_MUL] = {"quat_mul", 8, 4, {1, 1, 1, 1, 1, 1, 1, 1}, 1, 2, {K_QUAT, K_QUAT}, 0, 1, 0},
    [OP_TO_MAT3] = {"quat_to_mat3", 4, 9, {1, 1, 1, 1}, 1, 1, {K_QUAT}, 0, 1, 0},
    [OP_FROM_MAT3] = {"mat3_to_quat", 9, 4, {1, 1, 1, 1, 1, 1, 1, 1, 1}, 1, 1, {K_MAT3}, 1, 1, 0},
    [OP_AXIS_ANGLE] = {"axis_angle_to_quat", 4, 4, {1, 1, 1, 1}, 1, 2, {K_AXIS, K_SCALAR}, 1, 1, 0},
    [OP_NORMALIZE] = {"quat_normalize", 4, 4, {1, 1, 1, 1}, 1, 1, {K_QUAT}, 1, 1, 0},
    [OP_CONJUGATE] = {"quat_conjugate", 4, 4, {1, 1, 1, 1}, 1, 1, {K_QUAT_ANY}, 0, 1, 0},
    [OP_LOG] = {"quat_log", 4, 3, {1, 1, 1, 1}, 1, 1, {K_QUAT}, 0, 1, 0},
    [OP_EXP] = {"quat_exp", 3, 4, {1, 1, 1}, 1, 1, {K_ROTVEC}, 1, 1, 0},
    [OP_INTERP_LIE] = {"quat_interp_lie", 9, 4, {1, 1, 1, 1, 1, 1, 1, 1, 1}, 1, 3, {K_QUAT, K_QUAT, K_SCALAR}, 1, 1, 0},
    [OP_FROM_EULER] = {"quat_from_euler", 3, 4, {1, 1, 1}, 1, 1, {K_ANGLES}, 1, 1, 1},
    [OP_TO_EULER] = {"quat_to_euler", 4, 3, {1, 1, 1, 1}, 1, 1, {K_QUAT}, 0, 1, 2},
};

/* the Euler operations' sequences: scipy's 24, then bad ones (refused by name) */
static const char *const seqs[] = {"xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy",
                                   "zxz", "zyz", "XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX",
                                   "YXY", "YZY", "ZXZ", "ZYZ", "xxy", "xYz", "xyzx", NULL};
enum { N_GOOD_SEQS = 24, N_SEQS = sizeof seqs / sizeof seqs[0] };
static const char *g_seq;

static int kind_width(int k) { return k == K_QUAT || k == K_QUAT_ANY ? 4 : k == K_MAT3 ? 9 : k == K_SCALAR ? 1 : 3; }

/* ---- contexts, cached ----------------------------------------------------------------- */
static const qb_backend cpu_backends[] = {QB_BACKEND_SCALAR, QB_BACKEND_SSE41, QB_BACKEND_AVX2,
                                          QB_BACKEND_AVX512};
static qb_backend avail[4];
static int n_avail = -1;
static qb_context *ctx_cache[4][2][2];

static qb_context *get_ctx(int bi, int fast, int check)
{
    qb_context **c = &ctx_cache[bi][fast][check];
    if (!*c) {
        qb_options o;
        memset(&o, 0, sizeof o);
        o.backend = avail[bi];
        o.accuracy = fast ? QB_ACCURACY_FAST : QB_ACCURACY_HIGH;
        o.threads = 1;
        o.check_inputs = check;
        qb_status st = qb_context_create(&o, c);
        g_st = (int)st;
        CHECK(st == QB_OK && *c);
        CHECK(qb_context_backend(*c) == avail[bi]);
    }
    return *c;
}

/* ---- streams: exactly n * stride floats that end where an inaccessible page begins -------
 * (so a read or write past a stream faults even in code the sanitizers do not instrument, the
 * library's kernels in an unsanitised build); `off` floats are left between the mapping's
 * first page and the stream's start when it would otherwise start on it. The mapping's size
 * sits in its first page, which the stream never reaches. Freed with guard_free. */
static float *alloc_end(size_t floats, unsigned off, void **base)
{
    const size_t page = (size_t)sysconf(_SC_PAGESIZE);
    size_t bytes = (floats + off) * sizeof(float);
    size_t body = (bytes + page - 1) / page * page, total = page + body + page;
    unsigned char *m = mmap(NULL, total, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    CHECK(m != MAP_FAILED);
    CHECK(mprotect(m + page + body, page, PROT_NONE) == 0);
    memcpy(m, &total, sizeof total);
    *base = m;
    return (float *)(m + page + body) - floats;
}

static void guard_free(void *base)
{
    if (!base) return;
    size_t total;
    memcpy(&total, base, sizeof total);
    munmap(base, total);
}

static int finite_n(const float *v, size_t k)
{
    for (size_t i = 0; i < k; i++)
        if (!isfinite(v[i])) return 0;
    return 1;
}

static double dot4(const float *a, const float *b) { return (double)a[0] * b[0] + (double)a[1] * b[1] + (double)a[2] * b[2] + (double)a[3] * b[3]; }

/* element i of group g as k floats (SoA: from its w streams; AoS: one stream of stride w) */
static void gather(const op_desc *d, float *const *in, int first, int kind, size_t i, float *v)
{
    int w = kind_width(kind);
    for (int c = 0; c < w; c++) v[c] = d->soa || kind == K_SCALAR ? in[first + c][i] : in[first][i * (size_t)w + c];
}
static void scatter(const op_desc *d, float *const *in, int first, int kind, size_t i, const float *v)
{
    int w = kind_width(kind);
    for (int c = 0; c < w; c++) {
        if (d->soa || kind == K_SCALAR) in[first + c][i] = v[c];
        else in[first][i * (size_t)w + c] = v[c];
    }
}
static int group_streams(const op_desc *d, int kind) { return d->soa || kind == K_SCALAR ? kind_width(kind) : 1; }

/* "nice" element: unit quaternion, rotation matrix, t in [-1, 2], angle in [-10, 10] */
static void make_nice(int kind, float *v)
{
    if (!finite_n(v, (size_t)kind_width(kind))) return; /* left as it is */
    switch (kind) {
    case K_QUAT: {
        double n = sqrt(dot4(v, v));
        if (n > 1e-12 && isfinite(n))
            for (int c = 0; c < 4; c++) v[c] = (float)(v[c] / n);
        else v[0] = v[1] = v[2] = 0, v[3] = 1;
        break;
    }
    case K_SCALAR:
        v[0] = (float)(fmod(fabs((double)v[0]), 3.0) - 1.0);
        break;
    case K_MAT3: {
        double q[4] = {v[0], v[1], v[2], v[3]};
        double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if (!(n > 1e-12) || !isfinite(n)) q[0] = q[1] = q[2] = 0, q[3] = n = 1;
        for (int c = 0; c < 4; c++) q[c] /= n;
        double x = q[0], y = q[1], z = q[2], w = q[3];
        double m[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
                       2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
                       2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)};
        for (int c = 0; c < 9; c++) v[c] = (float)m[c];
        break;
    }
    case K_ROTVEC: /* |r| <= 50 */
    case K_ANGLES: /* each in [-10, 10] */
        for (int c = 0; c < 3; c++) v[c] = (float)fmod((double)v[c], kind == K_ROTVEC ? 50.0 / sqrt(3.0) : 10.0);
        break;
    case K_AXIS:
    case K_QUAT_ANY:
        break;
    default:
        break;
    }
}

/* inputs under which the contract promises finite outputs */
static int valid_elem(int kind, const float *v, int is_angle)
{
    if (!finite_n(v, (size_t)kind_width(kind))) return 0;
    switch (kind) {
    case K_QUAT: return fabs(sqrt(dot4(v, v)) - 1) <= 1e-3;
    case K_QUAT_ANY: return dot4(v, v) > 0; /* the input checks refuse a zero quaternion */
    case K_ROTVEC: return sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]) < 25000;
    case K_ANGLES: return fabs(v[0]) < 25000 && fabs(v[1]) < 25000 && fabs(v[2]) < 25000;
    case K_SCALAR: return is_angle ? fabs(v[0]) <= 1e4 : v[0] >= -1 && v[0] <= 2;
    case K_VEC3:
        for (int c = 0; c < 3; c++)
            if (fabs(v[c]) > 1e30) return 0;
        return 1;
    case K_AXIS: {
        double n2 = 0;
        for (int c = 0; c < 3; c++) {
            if (fabs(v[c]) > 1e15) return 0;
            n2 += (double)v[c] * v[c];
        }
        return n2 >= 1e-30;
    }
    case K_MAT3: {
        for (int a = 0; a < 3; a++)
            for (int b = a; b < 3; b++) {
                double dt = 0;
                for (int r = 0; r < 3; r++) dt += (double)v[3 * r + a] * v[3 * r + b];
                if (fabs(dt - (a == b)) > 2e-3) return 0;
            }
        double det = v[0] * ((double)v[4] * v[8] - (double)v[5] * v[7]) -
                     v[1] * ((double)v[3] * v[8] - (double)v[5] * v[6]) +
                     v[2] * ((double)v[3] * v[7] - (double)v[4] * v[6]);
        return det > 0.5;
    }
    }
    return 0;
}

static qb_status call(qb_context *ctx, int op, float *const *in, float *const *out, size_t n)
{
    const float *const *i = (const float *const *)in;
    switch (op) {
    case OP_SLERP:
    case OP_NLERP: {
        qb_const_quat_soa q0 = {i[0], i[1], i[2], i[3]}, q1 = {i[4], i[5], i[6], i[7]};
        qb_quat_soa o = {out[0], out[1], out[2], out[3]};
        return op == OP_SLERP ? qb_slerp(ctx, q0, q1, i[8], o, n) : qb_nlerp(ctx, q0, q1, i[8], o, n);
    }
    case OP_SLERP_AOS: return qb_slerp_aos(ctx, i[0], i[1], i[2], out[0], n);
    case OP_NLERP_AOS: return qb_nlerp_aos(ctx, i[0], i[1], i[2], out[0], n);
    case OP_ROTATE: {
        qb_const_quat_soa q = {i[0], i[1], i[2], i[3]};
        qb_const_vec3_soa p = {i[4], i[5], i[6]};
        qb_vec3_soa o = {out[0], out[1], out[2]};
        return qb_rotate(ctx, q, p, o, n);
    }
    case OP_ROTATE_AOS: return qb_rotate_aos(ctx, i[0], i[1], out[0], n);
    case OP_MUL: {
        qb_const_quat_soa a = {i[0], i[1], i[2], i[3]}, b = {i[4], i[5], i[6], i[7]};
        qb_quat_soa o = {out[0], out[1], out[2], out[3]};
        return qb_quat_mul(ctx, a, b, o, n);
    }
    case OP_TO_MAT3: {
        qb_const_quat_soa q = {i[0], i[1], i[2], i[3]};
        qb_mat3_soa m;
        for (int k = 0; k < 9; k++) m.m[k] = out[k];
        return qb_quat_to_mat3(ctx, q, m, n);
    }
    case OP_FROM_MAT3: {
        qb_const_mat3_soa m;
        for (int k = 0; k < 9; k++) m.m[k] = i[k];
        qb_quat_soa o = {out[0], out[1], out[2], out[3]};
        return qb_mat3_to_quat(ctx, m, o, n);
    }
    case OP_AXIS_ANGLE: {
        qb_const_vec3_soa ax = {i[0], i[1], i[2]};
        qb_quat_soa o = {out[0], out[1], out[2], out[3]};
        return qb_axis_angle_to_quat(ctx, ax, i[3], o, n);
    }
    case OP_NORMALIZE: {
        qb_const_quat_soa q = {i[0], i[1], i[2], i[3]};
        qb_quat_soa o = {out[0], out[1], out[2], out[3]};
        return qb_quat_normalize(ctx, q, o, n);
    }
    case OP_CONJUGATE: {
        qb_const_quat_soa q = {i[0], i[1], i[2], i[3]};
        qb_quat_soa o = {out[0], out[1], out[2], out[3]};
        return qb_quat_conjugate(ctx, q, o, n);
    }
    case OP_LOG: {
        qb_const_quat_soa q = {i[0], i[1], i[2], i[3]};
        return qb_quat_log(ctx, q, (qb_vec3_soa){out[0], out[1], out[2]}, n);
    }
    case OP_EXP: {
        qb_quat_soa o = {out[0], out[1], out[2], out[3]};
        return qb_quat_exp(ctx, (qb_const_vec3_soa){i[0], i[1], i[2]}, o, n);
    }
    case OP_INTERP_LIE: {
        qb_const_quat_soa q0 = {i[0], i[1], i[2], i[3]}, q1 = {i[4], i[5], i[6], i[7]};
        qb_quat_soa o = {out[0], out[1], out[2], out[3]};
        return qb_quat_interp_lie(ctx, q0, q1, i[8], o, n);
    }
    case OP_FROM_EULER: {
        qb_quat_soa o = {out[0], out[1], out[2], out[3]};
        return qb_quat_from_euler(ctx, g_seq, (qb_const_vec3_soa){i[0], i[1], i[2]}, o, n);
    }
    case OP_TO_EULER: {
        qb_const_quat_soa q = {i[0], i[1], i[2], i[3]};
        return qb_quat_to_euler(ctx, g_seq, q, (qb_vec3_soa){out[0], out[1], out[2]}, n);
    }
    }
    return QB_ERR_INVALID_ARGUMENT;
}

/* float equality for the in-place comparison: same bits, or both NaN */
static int same_f(float a, float b)
{
    uint32_t x, y;
    memcpy(&x, &a, 4), memcpy(&y, &b, 4);
    return x == y || (isnan(a) && isnan(b));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (n_avail < 0) {
        n_avail = 0;
        for (int k = 0; k < 4; k++)
            if (qb_backend_available(cpu_backends[k])) avail[n_avail++] = cpu_backends[k];
        if (!n_avail) abort(); /* the scalar backend always runs */
    }
    if (size < 12) return 0;
    int bi = data[0] % n_avail, op = data[1] % OP_COUNT;
    int fast = data[2] & 1, check = (data[2] >> 1) & 1, alias = (data[2] >> 2) & 3, nice = (data[2] >> 4) & 1;
    size_t n = (size_t)(data[3] | data[4] << 8) % 301;
    size_t raw_elem = data[5];
    unsigned alias_choice = data[6];
    const uint8_t *offs = data + 7;
    const uint8_t *fl = data + 12;
    size_t nfl = (size - 12) / 4;
    const op_desc *d = &ops[op];
    qb_context *ctx = get_ctx(bi, fast, check);
    g_op_name = d->name, g_be_name = qb_backend_name(avail[bi]), g_n = n, g_st = 0;
    int seq_i = (data[5] ^ data[6]) % N_SEQS, bad_seq = d->euler && seq_i >= N_GOOD_SEQS;
    g_seq = d->euler ? seqs[seq_i] : NULL;
    if (n == 0 && alias >= 2) alias = 0;
    if (n == 1 && alias == 2 && op != OP_SLERP_AOS && op != OP_NLERP_AOS && op != OP_ROTATE_AOS)
        alias = 0; /* one float a stream: no partial overlap exists */

    /* inputs */
    float *in[MAXS] = {0}, *out[MAXS] = {0};
    void *in_base[MAXS] = {0}, *out_base[MAXS] = {0}, *extra_base = NULL;
    size_t fi = 0;
    for (int k = 0; k < d->n_in; k++) {
        size_t len = n * (size_t)d->in_stride[k];
        in[k] = alloc_end(len, (offs[k / 2] >> (4 * (k & 1))) & 15, &in_base[k]);
        for (size_t j = 0; j < len; j++, fi++) {
            if (nfl) memcpy(&in[k][j], fl + 4 * (fi % nfl), 4);
            else in[k][j] = 0;
        }
    }
    if (nice)
        for (size_t i = 0; i < n; i++) {
            if (i == raw_elem) continue;
            for (int g = 0, first = 0; g < d->n_groups; first += group_streams(d, d->groups[g]), g++) {
                float v[9];
                gather(d, in, first, d->groups[g], i, v);
                make_nice(d->groups[g], v);
                scatter(d, in, first, d->groups[g], i, v);
            }
        }
    /* what the inputs are: any non-finite float; all elements valid */
    int any_nonfinite = 0, all_valid = 1;
    for (int k = 0; k < d->n_in; k++) any_nonfinite |= !finite_n(in[k], n * (size_t)d->in_stride[k]);
    for (size_t i = 0; i < n && all_valid; i++)
        for (int g = 0, first = 0; g < d->n_groups; first += group_streams(d, d->groups[g]), g++) {
            float v[9];
            gather(d, in, first, d->groups[g], i, v);
            if (!valid_elem(d->groups[g], v, op == OP_AXIS_ANGLE)) all_valid = 0;
        }

    /* outputs: own arrays (filled with a pattern), or aliases */
    size_t olen = n * (size_t)d->out_stride;
    int aliased_to[MAXS];
    for (int k = 0; k < d->n_out; k++) {
        aliased_to[k] = -1;
        out[k] = alloc_end(olen, (offs[(d->n_in + k) / 2 % 5] >> (4 * ((d->n_in + k) & 1))) & 15, &out_base[k]);
        for (size_t j = 0; j < olen; j++) out[k][j] = (float)(0x5a5a + (int)j);
    }
    float *ref_in[MAXS] = {0}; /* copies of the inputs, for the in-place comparison */
    if (alias == 1) {
        /* each output stream takes an input stream of the same length not yet taken */
        int taken[MAXS] = {0};
        for (int k = 0; k < d->n_out; k++) {
            if (!((alias_choice >> (k % 8)) & 1) && k) continue;
            for (int t = 0; t < d->n_in; t++) {
                int j = (int)((unsigned)(t + alias_choice) % (unsigned)d->n_in);
                if (!taken[j] && d->in_stride[j] == d->out_stride) {
                    taken[j] = 1, aliased_to[k] = j;
                    break;
                }
            }
        }
        for (int j = 0; j < d->n_in; j++) {
            size_t len = n * (size_t)d->in_stride[j];
            ref_in[j] = malloc(len * sizeof(float) + 1);
            CHECK(ref_in[j]);
            memcpy(ref_in[j], in[j], len * sizeof(float));
        }
    }
    int partial_k = -1;
    if (alias == 2) {
        /* output k and input j in one allocation, start shifted by 1 .. len - 1 floats either
         * way: a partial overlap, to be refused */
        partial_k = (int)(alias_choice % (unsigned)d->n_out);
        int j = (int)((alias_choice >> 4) % (unsigned)d->n_in);
        size_t ilen = n * (size_t)d->in_stride[j];
        size_t mn = ilen < olen ? ilen : olen, shift = (size_t)raw_elem % mn;
        if (ilen == olen && shift == 0) shift = 1; /* same start and length is in place */
        int neg = (alias_choice >> 3) & 1;
        float *blk = alloc_end((ilen > olen ? ilen : olen) + shift, 0, &extra_base);
        float *ip = neg ? blk + shift : blk, *op_ = neg ? blk : blk + shift;
        memcpy(ip, in[j], ilen * sizeof(float));
        guard_free(in_base[j]);
        in_base[j] = NULL;
        in[j] = ip;
        out[partial_k] = op_;
        for (size_t q = 0; q < olen; q++) if (!(op_ + q >= ip && op_ + q < ip + ilen)) op_[q] = 7.0f;
    }
    int null_k = -1;
    if (alias == 3 && n > 0) null_k = (int)(alias_choice % (unsigned)(d->n_in + d->n_out));

    /* the reference run, out of place, before the in-place one */
    float *ref_out[MAXS] = {0};
    qb_status ref_st = QB_OK;
    if (alias == 1) {
        for (int k = 0; k < d->n_out; k++) CHECK((ref_out[k] = malloc(olen * sizeof(float) + 1)));
        qb_status rs = call(ctx, op, in, ref_out, n);
        g_st = (int)rs;
        ref_st = rs;
        CHECK(rs == QB_OK || (check && rs == QB_ERR_INVALID_INPUT) || (bad_seq && rs == QB_ERR_INVALID_ARGUMENT));
        if (rs != QB_OK)
            for (int k = 0; k < d->n_out; k++) { free(ref_out[k]); ref_out[k] = NULL; }
        for (int k = 0; k < d->n_out; k++)
            if (aliased_to[k] >= 0) out[k] = in[aliased_to[k]];
    }
    /* snapshot of every output byte (and the inputs: a refused call writes nothing) */
    float *snap_out[MAXS] = {0}, *snap_in[MAXS] = {0};
    for (int k = 0; k < d->n_out; k++) {
        snap_out[k] = malloc(olen * sizeof(float) + 1);
        CHECK(snap_out[k]);
        memcpy(snap_out[k], out[k], olen * sizeof(float));
    }
    for (int j = 0; j < d->n_in; j++) {
        size_t len = n * (size_t)d->in_stride[j];
        snap_in[j] = malloc(len * sizeof(float) + 1);
        CHECK(snap_in[j]);
        memcpy(snap_in[j], in[j], len * sizeof(float));
    }
    float *saved_null = NULL;
    if (null_k >= 0) {
        if (null_k < d->n_in) saved_null = in[null_k], in[null_k] = NULL;
        else saved_null = out[null_k - d->n_in], out[null_k - d->n_in] = NULL;
    }

    qb_status st = call(ctx, op, in, out, n);
    g_st = (int)st;
    if (alias == 1) CHECK(st == ref_st);

    if (null_k >= 0) {
        if (null_k < d->n_in) in[null_k] = saved_null;
        else out[null_k - d->n_in] = saved_null;
    }
    if (bad_seq) CHECK(st == QB_ERR_INVALID_ARGUMENT && (g_seq ? strstr(qb_context_last_error(ctx), g_seq) != NULL : 1));
    else if (n == 0) CHECK(st == QB_OK);
    else if (alias >= 2) CHECK(st == QB_ERR_INVALID_ARGUMENT);
    else if (check && any_nonfinite) CHECK(st == QB_ERR_INVALID_INPUT);
    else if (check) CHECK(st == QB_OK || st == QB_ERR_INVALID_INPUT);
    else CHECK(st == QB_OK);
    if (check && all_valid && alias < 2 && !bad_seq) CHECK(st == QB_OK || n == 0);
    if (st != QB_OK) {
        const char *msg = qb_context_last_error(ctx);
        CHECK(msg && msg[0]);
        for (int k = 0; k < d->n_out; k++)
            if (out[k]) CHECK(memcmp(snap_out[k], out[k], olen * sizeof(float)) == 0);
        for (int j = 0; j < d->n_in; j++)
            CHECK(memcmp(snap_in[j], in[j], n * (size_t)d->in_stride[j] * sizeof(float)) == 0);
    } else {
        /* inputs not aliased by an output are read only */
        for (int j = 0; j < d->n_in; j++) {
            int written = 0;
            for (int k = 0; k < d->n_out; k++) written |= aliased_to[k] == j;
            if (!written) CHECK(memcmp(snap_in[j], in[j], n * (size_t)d->in_stride[j] * sizeof(float)) == 0);
        }
        if (alias == 1 && ref_out[0])
            for (int k = 0; k < d->n_out; k++)
                for (size_t q = 0; q < olen; q++) CHECK(same_f(out[k][q], ref_out[k][q]));
        if (op == OP_CONJUGATE) /* exact, whatever the input (NaN: any NaN) */
            for (size_t i = 0; i < n; i++)
                for (int c = 0; c < 4; c++) {
                    float x = snap_in[c][i]; /* the inputs before the call */
                    CHECK(same_f(out[c][i], c < 3 ? -x : x));
                }
        if (all_valid) {
            for (int k = 0; k < d->n_out; k++) CHECK(finite_n(out[k], olen));
            if (d->euler == 2) { /* first and third in [-pi, pi], the second in its range */
                int proper = (g_seq[0] | 0x20) == (g_seq[2] | 0x20);
                for (size_t i = 0; i < n; i++) {
                    CHECK(fabsf(out[0][i]) <= (float)M_PI && fabsf(out[2][i]) <= (float)M_PI);
                    CHECK(proper ? out[1][i] >= 0 && out[1][i] <= (float)M_PI : fabsf(out[1][i]) <= (float)M_PI_2);
                }
            }
            if (d->unit_out)
                for (size_t i = 0; i < n; i++) {
                    float v[4];
                    for (int c = 0; c < 4; c++) v[c] = d->soa ? out[c][i] : out[0][4 * i + (size_t)c];
                    CHECK(fabs(sqrt(dot4(v, v)) - 1) <= 2e-2);
                }
        }
    }

    for (int j = 0; j < d->n_in; j++) guard_free(in_base[j]), free(ref_in[j]), free(snap_in[j]);
    for (int k = 0; k < d->n_out; k++) guard_free(out_base[k]), free(ref_out[k]), free(snap_out[k]);
    guard_free(extra_base);
    return 0;
}
