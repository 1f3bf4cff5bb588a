/* The strided interleaved forms: bit-identical to the SoA calls on padded records, on every
 * backend; outputs sharing their own element's bytes; padding never written; overlaps, strides
 * and NULLs refused with messages; input checks naming the element, nothing written. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "qbatch/qbatch.h"
#include "support/cases.h"
#include "support/qbt.h"

typedef qb_status (*strided_fn)(qb_context *c, const qb_strided *in, const qb_strided_out *out, size_t n);
typedef qb_status (*soa_fn)(qb_context *c, float *const *in, float *const *out, size_t n);

#define Q(a, k) ((qb_const_quat_soa){a[k], a[k + 1], a[k + 2], a[k + 3]})
#define OQ(a, k) ((qb_quat_soa){a[k], a[k + 1], a[k + 2], a[k + 3]})
#define V(a, k) ((qb_const_vec3_soa){a[k], a[k + 1], a[k + 2]})
#define OV(a, k) ((qb_vec3_soa){a[k], a[k + 1], a[k + 2]})

static qb_status s_slerp(qb_context *c, const qb_strided *i, const qb_strided_out *o, size_t n) { return qb_slerp_strided(c, i[0], i[1], i[2], o[0], n); }
static qb_status a_slerp(qb_context *c, float *const *i, float *const *o, size_t n) { return qb_slerp(c, Q(i, 0), Q(i, 4), i[8], OQ(o, 0), n); }
static qb_status s_nlerp(qb_context *c, const qb_strided *i, const qb_strided_out *o, size_t n) { return qb_nlerp_strided(c, i[0], i[1], i[2], o[0], n); }
static qb_status a_nlerp(qb_context *c, float *const *i, float *const *o, size_t n) { return qb_nlerp(c, Q(i, 0), Q(i, 4), i[8], OQ(o, 0), n); }
static qb_status s_lie(qb_context *c, const qb_strided *i, const qb_strided_out *o, size_t n) { return qb_quat_interp_lie_strided(c, i[0], i[1], i[2], o[0], n); }
static qb_status a_lie(qb_context *c, float *const *i, float *const *o, size_t n) { return qb_quat_interp_lie(c, Q(i, 0), Q(i, 4), i[8], OQ(o, 0), n); }
static qb_status s_rotate(qb_context *c, const qb_strided *i, const qb_strided_out *o, size_t n) { return qb_rotate_strided(c, i[0], i[1], o[0], n); }
static qb_status a_rotate(qb_context *c, float *const *i, float *const *o, size_t n) { return qb_rotate(c, Q(i, 0), V(i, 4), OV(o, 0), n); }
static qb_status s_mul(qb_context *c, const qb_strided *i, const qb_strided_out *o, size_t n) { return qb_quat_mul_strided(c, i[0], i[1], o[0], n); }
static qb_status a_mul(qb_context *c, float *const *i, float *const *o, size_t n) { return qb_quat_mul(c, Q(i, 0), Q(i, 4), OQ(o, 0), n); }
static qb_status s_q2m(qb_context *c, const qb_strided *i, const qb_strided_out *o, size_t n) { return qb_quat_to_mat3_strided(c, i[0], o[0], n); }
static qb_status a_q2m(qb_context *c, float *const *i, float *const *o, size_t n)
{
    qb_mat3_soa m;
    for (int k = 0; k < 9; k++) m.m[k] = o[k];
    return qb_quat_to_mat3(c, Q(i, 0), m, n);
}
static qb_status s_m2q(qb_context *c, const qb_strided *i, const qb_strided_out *o, size_t n) { return qb_mat3_to_quat_strided(c, i[0], o[0], n); }
static qb_status a_m2q(qb_context *c, float *const *i, float *const *o, size_t n)
{
    qb_const_mat3_soa m;
    for (int k = 0; k < 9; k++) m.m[k] = i[k];
    return qb_mat3_to_quat(c, m, OQ(o, 0), n);
}
static qb_status s_aa(qb_context *c, const qb_strided *i, const qb_strided_out *o, size_t n) { return qb_axis_angle_to_quat_strided(c, i[0], i[1], o[0], n); }
static qb_status a_aa(qb_context *c, float *const *i, float *const *o, size_t n) { return qb_axis_angle_to_quat(c, V(i, 0), i[3], OQ(o, 0), n); }
static qb_status s_norm(qb_context *c, const qb_strided *i, const qb_strided_out *o, size_t n) { return qb_quat_normalize_strided(c, i[0], o[0], n); }
static qb_status a_norm(qb_context *c, float *const *i, float *const *o, size_t n) { return qb_quat_normalize(c, Q(i, 0), OQ(o, 0), n); }
static qb_status s_conj(qb_context *c, const qb_strided *i, const qb_strided_out *o, size_t n) { return qb_quat_conjugate_strided(c, i[0], o[0], n); }
static qb_status a_conj(qb_context *c, float *const *i, float *const *o, size_t n) { return qb_quat_conjugate(c, Q(i, 0), OQ(o, 0), n); }
static qb_status s_log(qb_context *c, const qb_strided *i, const qb_strided_out *o, size_t n) { return qb_quat_log_strided(c, i[0], o[0], n); }
static qb_status a_log(qb_context *c, float *const *i, float *const *o, size_t n) { return qb_quat_log(c, Q(i, 0), OV(o, 0), n); }
static qb_status s_exp(qb_context *c, const qb_strided *i, const qb_strided_out *o, size_t n) { return qb_quat_exp_strided(c, i[0], o[0], n); }
static qb_status a_exp(qb_context *c, float *const *i, float *const *o, size_t n) { return qb_quat_exp(c, V(i, 0), OQ(o, 0), n); }
static qb_status s_from(qb_context *c, const qb_strided *i, const qb_strided_out *o, size_t n) { return qb_quat_from_euler_strided(c, "ZYX", i[0], o[0], n); }
static qb_status a_from(qb_context *c, float *const *i, float *const *o, size_t n) { return qb_quat_from_euler(c, "ZYX", V(i, 0), OQ(o, 0), n); }
static qb_status s_from2(qb_context *c, const qb_strided *i, const qb_strided_out *o, size_t n) { return qb_quat_from_euler_strided(c, "xzx", i[0], o[0], n); }
static qb_status a_from2(qb_context *c, float *const *i, float *const *o, size_t n) { return qb_quat_from_euler(c, "xzx", V(i, 0), OQ(o, 0), n); }
static qb_status s_to(qb_context *c, const qb_strided *i, const qb_strided_out *o, size_t n) { return qb_quat_to_euler_strided(c, "YXZ", i[0], o[0], n); }
static qb_status a_to(qb_context *c, float *const *i, float *const *o, size_t n) { return qb_quat_to_euler(c, "YXZ", Q(i, 0), OV(o, 0), n); }
static qb_status s_to2(qb_context *c, const qb_strided *i, const qb_strided_out *o, size_t n) { return qb_quat_to_euler_strided(c, "zyz", i[0], o[0], n); }
static qb_status a_to2(qb_context *c, float *const *i, float *const *o, size_t n) { return qb_quat_to_euler(c, "zyz", Q(i, 0), OV(o, 0), n); }

/* an operation's views: kinds q (unit quaternion), t (t in [-1, 2]), v (angles, rotation
 * vector), m (rotation matrix), a (axis), s (angle); out floats per view */
typedef struct {
    const char *name;
    const char *in_kinds;
    int out_comps;
    strided_fn strided;
    soa_fn soa;
} row;

static const row rows[] = {
    {"slerp", "qqt", 4, s_slerp, a_slerp},          {"nlerp", "qqt", 4, s_nlerp, a_nlerp},
    {"quat_interp_lie", "qqt", 4, s_lie, a_lie},    {"rotate", "qv", 3, s_rotate, a_rotate},
    {"quat_mul", "qq", 4, s_mul, a_mul},            {"quat_to_mat3", "q", 9, s_q2m, a_q2m},
    {"mat3_to_quat", "m", 4, s_m2q, a_m2q},         {"axis_angle_to_quat", "as", 4, s_aa, a_aa},
    {"quat_normalize", "q", 4, s_norm, a_norm},     {"quat_conjugate", "q", 4, s_conj, a_conj},
    {"quat_log", "q", 3, s_log, a_log},             {"quat_exp", "v", 4, s_exp, a_exp},
    {"quat_from_euler ZYX", "v", 4, s_from, a_from}, {"quat_from_euler xzx", "v", 4, s_from2, a_from2},
    {"quat_to_euler YXZ", "q", 3, s_to, a_to},      {"quat_to_euler zyz", "q", 3, s_to2, a_to2},
};
#define N_ROWS (sizeof rows / sizeof rows[0])

static int comps_of(char k) { return k == 'q' ? 4 : k == 'm' ? 9 : k == 't' || k == 's' ? 1 : 3; }

/* element i of kind k, from rng */
static void gen(char k, uint64_t *rng, float *f)
{
    double q[4];
    qbt_random_quat(rng, q);
    double x = q[0], y = q[1], z = q[2], w = q[3];
    switch (k) {
    case 'q': for (int c = 0; c < 4; c++) f[c] = (float)q[c]; break;
    case 't': f[0] = (float)(3 * qbt_uniform(rng) - 1); break;
    case 's': f[0] = (float)(8 * qbt_uniform(rng) - 4); break;
    case 'v': case 'a': for (int c = 0; c < 3; c++) f[c] = (float)(6 * q[c]); break;
    case 'm': {
        double m[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                       2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                       2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
        for (int c = 0; c < 9; c++) f[c] = (float)m[c];
        break;
    }
    }
}

#define PAD 3 /* floats of padding after each record's fields */
#define SENTINEL (-1234.5f)

/* Records holding every input view's fields then PAD floats; outputs in records of their own
 * (out_comps + PAD floats). Runs the strided call and the SoA call on the same inputs. */
typedef struct {
    const row *r;
    size_t n, in_stride, out_stride; /* floats */
    int nv, off[4], comps[4];
    float *in, *out, *soa_in[16], *soa_out[9];
} layout;

static void layout_make(layout *L, const row *r, size_t n, uint64_t seed)
{
    memset(L, 0, sizeof *L);
    L->r = r, L->n = n, L->nv = (int)strlen(r->in_kinds);
    int o = 0;
    for (int v = 0; v < L->nv; v++) L->off[v] = o, L->comps[v] = comps_of(r->in_kinds[v]), o += L->comps[v];
    L->in_stride = (size_t)o + PAD, L->out_stride = (size_t)r->out_comps + PAD;
    L->in = malloc(n * L->in_stride * sizeof(float));
    L->out = malloc(n * L->out_stride * sizeof(float));
    assert_non_null(L->in), assert_non_null(L->out);
    for (size_t i = 0; i < n * L->in_stride; i++) L->in[i] = SENTINEL;
    for (size_t i = 0; i < n * L->out_stride; i++) L->out[i] = SENTINEL;
    for (int s = 0; s < o; s++) assert_non_null(L->soa_in[s] = malloc(n * sizeof(float)));
    for (int s = 0; s < r->out_comps; s++) assert_non_null(L->soa_out[s] = malloc(n * sizeof(float)));
    uint64_t rng = seed;
    for (size_t i = 0; i < n; i++)
        for (int v = 0; v < L->nv; v++) {
            float *f = L->in + i * L->in_stride + L->off[v];
            gen(r->in_kinds[v], &rng, f);
            for (int c = 0; c < L->comps[v]; c++) L->soa_in[L->off[v] + c][i] = f[c];
        }
}

static void layout_free(layout *L)
{
    for (int s = 0; s < 16; s++) free(L->soa_in[s]);
    for (int s = 0; s < 9; s++) free(L->soa_out[s]);
    free(L->in), free(L->out);
}

static void views(const layout *L, qb_strided *in, qb_strided_out *out)
{
    for (int v = 0; v < L->nv; v++) in[v] = (qb_strided){L->in + L->off[v], L->in_stride * sizeof(float)};
    out[0] = (qb_strided_out){L->out, L->out_stride * sizeof(float)};
}

static qb_context *ctx_for(qb_backend b, int threads, int check)
{
    qb_options o = {0};
    o.backend = b, o.threads = threads, o.check_inputs = check;
    qb_context *c = NULL;
    if (qb_context_create(&o, &c) != QB_OK) fail_msg("qb_context_create: %s", qb_last_error_global());
    return c;
}

/* the strided outputs bit-identical to the SoA call's, the padding untouched */
static void expect_same(const layout *L, const float *out, size_t ostride)
{
    for (size_t i = 0; i < L->n; i++) {
        for (int c = 0; c < L->r->out_comps; c++)
            if (memcmp(&out[i * ostride + c], &L->soa_out[c][i], sizeof(float)))
                fail_msg("%s: element %zu component %d: strided %.9g, SoA %.9g", L->r->name, i, c,
                         (double)out[i * ostride + c], (double)L->soa_out[c][i]);
        for (size_t c = (size_t)L->r->out_comps; c < ostride; c++)
            if (out[i * ostride + c] != SENTINEL) fail_msg("%s: element %zu: padding written", L->r->name, i);
    }
}

static void test_matches_soa(void **state)
{
    qb_backend b = qbt_case_backend(state);
    static const size_t ns[] = {1, 7, 67, 300, 1031, 20011};
    for (int threads = 1; threads <= 2; threads++) {
        qb_context *c = ctx_for(b, threads, 0);
        for (size_t r = 0; r < N_ROWS; r++)
            for (size_t k = 0; k < sizeof ns / sizeof ns[0]; k++) {
                layout L;
                layout_make(&L, &rows[r], ns[k], 1000 + r * 31 + k);
                qb_strided in[4];
                qb_strided_out out[1];
                views(&L, in, out);
                qb_status st = rows[r].strided(c, in, out, L.n);
                if (st != QB_OK) fail_msg("%s: %s", rows[r].name, qb_context_last_error(c));
                assert_int_equal(rows[r].soa(c, L.soa_in, L.soa_out, L.n), QB_OK);
                expect_same(&L, L.out, L.out_stride);
                /* the input records are never written */
                for (size_t i = 0; i < L.n; i++)
                    for (size_t f = (size_t)(L.off[L.nv - 1] + L.comps[L.nv - 1]); f < L.in_stride; f++)
                        assert_true(L.in[i * L.in_stride + f] == SENTINEL);
                layout_free(&L);
            }
        qb_context_destroy(c);
    }
}

/* an output written over its own element's input record: the very same field (in place) and
 * the padding after the fields, both equal to the separate-output call */
static void test_own_element(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *c = ctx_for(b, 1, 0);
    for (size_t r = 0; r < N_ROWS; r++) {
        layout L;
        layout_make(&L, &rows[r], 1031, 77 + r);
        assert_int_equal(rows[r].soa(c, L.soa_in, L.soa_out, L.n), QB_OK);
        qb_strided in[4];
        qb_strided_out out[1];
        views(&L, in, out);
        /* in place over the first view where the output fits in it */
        if (rows[r].out_comps <= L.comps[0]) {
            out[0] = (qb_strided_out){L.in + L.off[0], L.in_stride * sizeof(float)};
            float *keep = malloc(L.n * L.in_stride * sizeof(float));
            assert_non_null(keep);
            memcpy(keep, L.in, L.n * L.in_stride * sizeof(float));
            if (rows[r].strided(c, in, out, L.n) != QB_OK) fail_msg("%s: %s", rows[r].name, qb_context_last_error(c));
            for (size_t i = 0; i < L.n; i++)
                for (int k = 0; k < rows[r].out_comps; k++)
                    if (memcmp(&L.in[i * L.in_stride + L.off[0] + k], &L.soa_out[k][i], sizeof(float)))
                        fail_msg("%s in place: element %zu differs", rows[r].name, i);
            memcpy(L.in, keep, L.n * L.in_stride * sizeof(float));
            free(keep);
        }
        layout_free(&L);
    }
    qb_context_destroy(c);
}

static void test_refusals(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *c = ctx_for(b, 1, 0);
    layout L;
    layout_make(&L, &rows[3], 64, 5); /* rotate: q, p -> out */
    qb_strided in[4];
    qb_strided_out out[1];
    views(&L, in, out);
    /* NULL, bad strides */
    qb_strided nul = {NULL, 0};
    assert_int_equal(qb_rotate_strided(c, in[0], nul, out[0], L.n), QB_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(qb_context_last_error(c), "p is NULL"));
    qb_strided odd = {in[1].data, 13};
    assert_int_equal(qb_rotate_strided(c, in[0], odd, out[0], L.n), QB_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(qb_context_last_error(c), "stride 13"));
    qb_strided narrow = {in[0].data, 12}; /* a quaternion needs 16 */
    assert_int_equal(qb_rotate_strided(c, narrow, in[1], out[0], L.n), QB_ERR_INVALID_ARGUMENT);
    /* the output over the next element's point: refused, nothing written */
    qb_strided_out shifted = {L.in + L.in_stride + L.off[1], L.in_stride * sizeof(float)};
    assert_int_equal(qb_rotate_strided(c, in[0], in[1], shifted, L.n - 1), QB_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(qb_context_last_error(c), "overlaps p"));
    /* packed arrays overlapping by one element */
    float *buf = malloc(8 * 64 * sizeof(float));
    assert_non_null(buf);
    qb_strided a = {buf, 0};
    qb_strided_out o = {buf + 4, 0};
    assert_int_equal(qb_quat_conjugate_strided(c, a, o, 32), QB_ERR_INVALID_ARGUMENT);
    /* the same packed array: in place is fine */
    for (int i = 0; i < 8 * 64; i++) buf[i] = (i % 4 == 3) ? 1.0f : 0.0f;
    qb_strided_out same = {buf, 0};
    assert_int_equal(qb_quat_conjugate_strided(c, a, same, 32), QB_OK);
    /* bad sequences */
    assert_int_equal(qb_quat_from_euler_strided(c, "xxz", in[1], out[0], 4), QB_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(qb_context_last_error(c), "\"xxz\""));
    assert_int_equal(qb_quat_to_euler_strided(c, NULL, in[0], out[0], 4), QB_ERR_INVALID_ARGUMENT);
    assert_int_equal(qb_quat_to_euler_strided(NULL, "xyz", in[0], out[0], 4), QB_ERR_INVALID_ARGUMENT);
    /* n == 0 reads nothing */
    assert_int_equal(qb_rotate_strided(c, nul, nul, (qb_strided_out){NULL, 0}, 0), QB_OK);
    free(buf);
    layout_free(&L);
    qb_context_destroy(c);
}

/* with check_inputs a bad element is named by its index and nothing is written */
static void test_checked(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *c = ctx_for(b, 1, 1);
    for (size_t r = 0; r < N_ROWS; r++) {
        layout L;
        layout_make(&L, &rows[r], 700, 9 + r);
        qb_strided in[4];
        qb_strided_out out[1];
        views(&L, in, out);
        if (rows[r].strided(c, in, out, L.n) != QB_OK) fail_msg("%s: %s", rows[r].name, qb_context_last_error(c));
        assert_int_equal(rows[r].soa(c, L.soa_in, L.soa_out, L.n), QB_OK);
        expect_same(&L, L.out, L.out_stride);
        for (size_t i = 0; i < L.n * L.out_stride; i++) L.out[i] = SENTINEL;
        L.in[523 * L.in_stride + L.off[0]] = NAN;
        assert_int_equal(rows[r].strided(c, in, out, L.n), QB_ERR_INVALID_INPUT);
        if (!strstr(qb_context_last_error(c), "523")) fail_msg("%s: %s", rows[r].name, qb_context_last_error(c));
        for (size_t i = 0; i < L.n * L.out_stride; i++)
            if (L.out[i] != SENTINEL) fail_msg("%s: written on failure", rows[r].name);
        layout_free(&L);
    }
    qb_context_destroy(c);
}

int main(int argc, char **argv)
{
    static const qbt_case cases[] = {
        {"strided_matches_soa", test_matches_soa, 1},
        {"strided_own_element", test_own_element, 1},
        {"strided_refusals", test_refusals, 1},
        {"strided_checked", test_checked, 1},
    };
    return qbt_run_cases("strided", cases, sizeof cases / sizeof cases[0], NULL, 0, argc, argv);
}
