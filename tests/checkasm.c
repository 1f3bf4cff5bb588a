/*
 * checkasm: every (operation, backend, accuracy) against the long-double oracle, in the
 * spirit of dav1d's tests/checkasm. For each input class:
 *   - a batch of N_BIG elements, each within the documented bound (and unit norm where the
 *     output is a rotation);
 *   - every tail length n = 0..67, on misaligned pointers and at a shifted position, bit-
 *     identical to the same elements of the big batch (element i never depends on n, its
 *     position or alignment);
 *   - two threads bit-identical to one.
 * Failures print the seed (QBT_SEED overrides it), the class and the first failing element.
 * `checkasm --bench` times every pair instead (ns per element, median of 15 runs).
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cmocka.h>

#include "support/qbt.h"

#define N_BIG 16411
#define N_TAIL 67
#define N_THREADS_TEST 40000

typedef struct {
    const qbt_op *op;
    qb_backend backend;
    qb_accuracy acc;
    char name[64];
} pair;

static uint64_t g_seed = 20261212;

static int same_bits(const float *a, const float *b, size_t n)
{
    return memcmp(a, b, n * sizeof(float)) == 0;
}

static void print_element(const qbt_op *op, const qbt_buffers *b, size_t i)
{
    float in[40], out[40];
    qbt_gather_in(b, i, in);
    qbt_gather_out(b, i, out);
    long double ref[40];
    op->oracle(in, ref);
    print_message("#    in :");
    for (int k = 0; k < op->in_floats; k++) print_message(" %.9g", (double)in[k]);
    print_message("\n#    out:");
    for (int k = 0; k < op->out_floats; k++) print_message(" %.9g", (double)out[k]);
    print_message("\n#    ref:");
    for (int k = 0; k < op->out_floats; k++) print_message(" %.9Lg", ref[k]);
    print_message("\n");
}

/* copy elements [from, from + n) of src's inputs into dst's [0, n) */
static void copy_inputs(qbt_buffers *dst, const qbt_buffers *src, size_t from, size_t n)
{
    for (int k = 0; k < src->op->n_in; k++) {
        size_t st = (size_t)src->op->in_stride[k];
        memcpy(dst->in[k], src->in[k] + from * st, n * st * sizeof(float));
    }
}

static int outputs_match(const qbt_buffers *a, size_t from, const qbt_buffers *b, size_t n)
{
    for (int k = 0; k < a->op->n_out; k++) {
        size_t st = (size_t)a->op->out_stride[k];
        if (!same_bits(a->out[k] + from * st, b->out[k], n * st)) return 0;
    }
    return 1;
}

static qb_context *make_ctx(const pair *p, int threads)
{
    qb_options o = {0};
    o.backend = p->backend, o.accuracy = p->acc, o.threads = threads;
    qb_context *c = NULL;
    qb_status st = qb_context_create(&o, &c);
    if (st != QB_OK) fail_msg("%s: qb_context_create: %s: %s", p->name, qb_status_string(st), qb_last_error_global());
    return c;
}

static void run_class(const pair *p, qb_context *ctx, int cls, int extrap, uint64_t seed)
{
    const qbt_op *op = p->op;
    qbt_buffers big;
    assert_int_equal(qbt_alloc(&big, op, N_BIG, 0), 0);
    qbt_fill(&big, cls, extrap, seed);
    qb_status st = qbt_run(ctx, &big);
    if (st != QB_OK) fail_msg("%s: %s", p->name, qb_context_last_error(ctx));

    double bound = op->bound[p->acc];
    double worst = 0, worst_norm = 0;
    for (size_t i = 0; i < N_BIG; i++) {
        float in[40], out[40];
        qbt_gather_in(&big, i, in);
        qbt_gather_out(&big, i, out);
        qbt_err e = qbt_element_error(op, in, out);
        if (e.abs_err > worst) worst = e.abs_err;
        if (e.norm_err > worst_norm) worst_norm = e.norm_err;
        if (!(e.abs_err <= bound) || !(e.norm_err <= bound)) {
            print_message("# %s: class %s%s, seed %llu: element %zu: error %.3g, norm error %.3g, "
                          "bound %.3g\n", p->name, op->classes[cls], extrap ? " (t in [-1,2])" : "",
                          (unsigned long long)seed, i, e.abs_err, e.norm_err, bound);
            print_element(op, &big, i);
            qbt_free(&big);
            fail();
        }
    }
    if (getenv("QBT_VERBOSE"))
        print_message("#  %-28s %-15s %s max err %.3e, norm %.3e\n", p->name, op->classes[cls],
                      extrap ? "t[-1,2]" : "t[0,1] ", worst, worst_norm);

    /* every tail length, misaligned, and at a shifted position: bit-identical */
    for (size_t n = 0; n <= N_TAIL; n++) {
        for (int skew = 1; skew <= 3; skew += 2) {
            size_t from = skew == 1 ? 0 : 5 + n % 11;
            qbt_buffers sm;
            assert_int_equal(qbt_alloc(&sm, op, n, skew), 0);
            copy_inputs(&sm, &big, from, n);
            st = qbt_run(ctx, &sm);
            if (st != QB_OK) fail_msg("%s n=%zu: %s", p->name, n, qb_context_last_error(ctx));
            if (!outputs_match(&big, from, &sm, n)) {
                print_message("# %s: class %s, seed %llu: n = %zu at element %zu, %d floats off "
                              "alignment differs from the same elements in a batch of %d\n",
                              p->name, op->classes[cls], (unsigned long long)seed, n, from, skew, N_BIG);
                qbt_free(&sm);
                qbt_free(&big);
                fail();
            }
            qbt_free(&sm);
        }
    }
    qbt_free(&big);
}

static void test_pair(void **state)
{
    const pair *p = *state;
    if (!qb_backend_available(p->backend)) {
        print_message("# %s: backend not available here (skipped)\n", p->name);
        skip();
    }
    qb_context *ctx = make_ctx(p, 1);
    const qbt_op *op = p->op;
    for (int cls = 0; cls < op->n_classes; cls++) {
        run_class(p, ctx, cls, 0, g_seed + (uint64_t)cls);
        /* HIGH bounds hold for t in [-1, 2]; FAST's for t in [0, 1] */
        if (op->has_t && p->acc == QB_ACCURACY_HIGH) run_class(p, ctx, cls, 1, g_seed + 100 + (uint64_t)cls);
    }

    /* threads: results must not depend on the thread count */
    qb_context *ctx2 = make_ctx(p, 2);
    qbt_buffers a, b;
    assert_int_equal(qbt_alloc(&a, op, N_THREADS_TEST, 0), 0);
    assert_int_equal(qbt_alloc(&b, op, N_THREADS_TEST, 0), 0);
    qbt_fill_mixed(&a, op->has_t, g_seed + 999);
    copy_inputs(&b, &a, 0, N_THREADS_TEST);
    assert_int_equal(qbt_run(ctx, &a), QB_OK);
    assert_int_equal(qbt_run(ctx2, &b), QB_OK);
    if (!outputs_match(&a, 0, &b, N_THREADS_TEST)) {
        qbt_free(&a), qbt_free(&b);
        fail_msg("%s: 2 threads differ from 1 (seed %llu)", p->name, (unsigned long long)g_seed);
    }
    qbt_free(&a), qbt_free(&b);

    /* calls large enough for streaming stores (and their alignment peel, skew 1) give the
     * same bits as the same elements computed in small calls */
    size_t nbig = (16u << 20) / (sizeof(float) * (size_t)op->n_out) + 37;
    int simd = p->backend >= QB_BACKEND_SSE41 && p->backend <= QB_BACKEND_AVX512 &&
               (p->acc == QB_ACCURACY_HIGH || op->uses_accuracy);
    for (int skew = 0; simd && skew <= 1; skew++) {
        assert_int_equal(qbt_alloc(&a, op, nbig, skew), 0);
        /* inputs: one random block of every class, repeated (only bits are compared here) */
        qbt_buffers blk;
        assert_int_equal(qbt_alloc(&blk, op, 4096, 0), 0);
        qbt_fill_mixed(&blk, op->has_t, g_seed + 7 + (uint64_t)skew);
        for (int k = 0; k < op->n_in; k++) {
            size_t st = (size_t)op->in_stride[k];
            for (size_t e = 0; e < nbig; e += 4096)
                memcpy(a.in[k] + e * st, blk.in[k], (nbig - e < 4096 ? nbig - e : 4096) * st * sizeof(float));
        }
        qbt_free(&blk);
        assert_int_equal(qbt_run(ctx, &a), QB_OK);
        const size_t chunk = 65537;
        for (size_t from = 0; from < nbig; from += chunk) {
            size_t m = nbig - from < chunk ? nbig - from : chunk;
            assert_int_equal(qbt_alloc(&b, op, m, 0), 0);
            copy_inputs(&b, &a, from, m);
            assert_int_equal(qbt_run(ctx, &b), QB_OK);
            int same = outputs_match(&a, from, &b, m);
            qbt_free(&b);
            if (!same) {
                qbt_free(&a);
                fail_msg("%s: a call of %zu elements (skew %d) differs from small calls at [%zu, %zu)",
                         p->name, nbig, skew, from, from + m);
            }
        }
        qbt_free(&a);
    }
    qb_context_destroy(ctx2);
    qb_context_destroy(ctx);
}

/* --bench: ns per element of every available pair, median of 15 timed runs */
static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int bench(pair *pairs, int np)
{
    const size_t n = 16384;
    printf("%-32s %10s %10s %10s\n", "pair (n = 16384)", "ns/elem", "Melem/s", "min ns");
    for (int i = 0; i < np; i++) {
        pair *p = &pairs[i];
        if (!qb_backend_available(p->backend)) continue;
        qb_options o = {.backend = p->backend, .accuracy = p->acc};
        qb_context *c;
        if (qb_context_create(&o, &c) != QB_OK) continue;
        qbt_buffers b;
        /* QBT_SKEW=F: every array F floats past a 64-byte boundary (4: 16-byte aligned, as
         * from malloc or numpy) */
        if (qbt_alloc(&b, p->op, n, getenv("QBT_SKEW") ? atoi(getenv("QBT_SKEW")) : 0)) return 1;
        /* QBT_CLASS=K: class K alone (0: uniform pairs); QBT_EXTRAP=1: t in [-1, 2] */
        int ex = getenv("QBT_EXTRAP") && atoi(getenv("QBT_EXTRAP"));
        if (getenv("QBT_CLASS")) qbt_fill(&b, atoi(getenv("QBT_CLASS")), ex, 1);
        else qbt_fill_mixed(&b, ex, 1);
        double r[15];
        int reps = 1;
        for (;;) { /* calibrate to >= 2 ms a run */
            double t0 = now();
            for (int k = 0; k < reps; k++) qbt_run(c, &b);
            if (now() - t0 > 2e-3) break;
            reps *= 2;
        }
        for (int j = 0; j < 15; j++) {
            double t0 = now();
            for (int k = 0; k < reps; k++) qbt_run(c, &b);
            r[j] = (now() - t0) / reps / (double)n * 1e9;
        }
        qsort(r, 15, sizeof r[0], cmp_d);
        printf("%-32s %10.3f %10.1f %10.3f\n", p->name, r[7], 1e3 / r[7], r[0]);
        qbt_free(&b);
        qb_context_destroy(c);
    }
    return 0;
}

int main(int argc, char **argv)
{
    qb_backend backends[QB_BACKEND_COUNT];
    const int n_backends = qbt_backends(backends, 0);
    const char *only = NULL;
    int do_bench = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--bench")) do_bench = 1;
        else if (!strncmp(argv[i], "--only=", 7)) only = argv[i] + 7;
        else {
            fprintf(stderr, "usage: checkasm [--bench] [--only=SUBSTRING]\n");
            return 2;
        }
    }
    if (getenv("QBT_SEED")) g_seed = strtoull(getenv("QBT_SEED"), NULL, 10);

    const size_t cap = (size_t)qbt_op_count * (size_t)n_backends * 2;
    pair *pairs = calloc(cap, sizeof *pairs);
    struct CMUnitTest *tests = calloc(cap, sizeof *tests);
    if (!pairs || !tests) {
        fprintf(stderr, "checkasm: out of memory\n");
        return 1;
    }
    int np = 0;
    for (int o = 0; o < qbt_op_count; o++)
        for (int b = 0; b < n_backends; b++)
            for (int a = 0; a < 2; a++) {
                pair *p = &pairs[np];
                p->op = &qbt_ops[o], p->backend = backends[b], p->acc = (qb_accuracy)a;
                snprintf(p->name, sizeof p->name, "%s/%s/%s", qbt_ops[o].name,
                         qb_backend_name(backends[b]), a ? "fast" : "high");
                if (only && !strstr(p->name, only)) continue;
                tests[np] = (struct CMUnitTest){p->name, test_pair, NULL, NULL, p};
                np++;
            }
    int r;
    if (do_bench) {
        r = bench(pairs, np);
    } else {
        print_message("# checkasm: seed %llu (set QBT_SEED to change)\n", (unsigned long long)g_seed);
        r = _cmocka_run_group_tests("checkasm", tests, (size_t)np, NULL, NULL);
    }
    free(pairs), free(tests);
    return r;
}
