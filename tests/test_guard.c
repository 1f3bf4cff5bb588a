/*
 * Guard pages: every stream of every operation is placed flush against an inaccessible page
 * (after its end, then before its start), so a kernel that reads or writes one float outside
 * the arrays it was given crashes the test. All tail lengths 0..67 and some larger n, every
 * backend available here.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "support/anim.h"
#include "support/cases.h"
#include "support/qbt.h"

static void run_guarded(qb_context *c, const qbt_op *op, size_t n, int at_end)
{
    guarded gi[QBT_MAX_STREAMS], go[QBT_MAX_STREAMS];
    const float *in[QBT_MAX_STREAMS];
    float *out[QBT_MAX_STREAMS];
    qbt_buffers src;
    assert_int_equal(qbt_alloc(&src, op, n ? n : 1, 0), 0);
    src.n = n;
    qbt_fill_mixed(&src, 1, n);
    for (int k = 0; k < op->n_in; k++) {
        gi[k] = guarded_alloc(n * (size_t)op->in_stride[k] * sizeof(float), at_end);
        memcpy(gi[k].p, src.in[k], n * (size_t)op->in_stride[k] * sizeof(float));
        in[k] = gi[k].p;
    }
    for (int k = 0; k < op->n_out; k++) {
        go[k] = guarded_alloc(n * (size_t)op->out_stride[k] * sizeof(float), at_end);
        out[k] = go[k].p;
    }
    qb_status st = op->call(c, in, out, n);
    if (st != QB_OK) fail_msg("%s n=%zu: %s", op->name, n, qb_context_last_error(c));
    for (int k = 0; k < op->n_in; k++) guarded_free(gi[k]);
    for (int k = 0; k < op->n_out; k++) guarded_free(go[k]);
    qbt_free(&src);
}

static void test_backend(void **state)
{
    qb_backend b = qbt_case_backend(state);
    static const size_t big[] = {100, 257, 1000, 4097};
    for (int a = 0; a < 2; a++) {
        qb_options o = {.backend = b, .accuracy = (qb_accuracy)a};
        qb_context *c = NULL;
        assert_int_equal(qb_context_create(&o, &c), QB_OK);
        for (int i = 0; i < qbt_op_count; i++) {
            if (a && !qbt_ops[i].uses_accuracy) continue;
            for (int at_end = 0; at_end < 2; at_end++) {
                for (size_t n = 0; n <= 67; n++) run_guarded(c, &qbt_ops[i], n, at_end);
                for (size_t k = 0; k < sizeof big / sizeof big[0]; k++) run_guarded(c, &qbt_ops[i], big[k], at_end);
            }
        }
        qb_context_destroy(c);
    }
}

int main(int argc, char **argv)
{
    static const qbt_case cases[] = {{"guard", test_backend, 1}};
    return qbt_run_cases("guard", cases, 1, NULL, 0, argc, argv);
}
