/*
 * Accuracy sweep: the largest error of one (operation, backend, accuracy) against the
 * long-double oracle over N elements of every input class (docs/accuracy.md's tables).
 *   accuracy_sweep OP BACKEND N [high|fast]      e.g. accuracy_sweep slerp avx512 1000000
 * Prints one line per class: max component error and max norm error. Not a test (slow).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "support/qbt.h"

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: accuracy_sweep OP BACKEND N [high|fast]\n");
        return 2;
    }
    const qbt_op *op = qbt_find_op(argv[1]);
    int be = qb_backend_from_name(argv[2]);
    long n = atol(argv[3]);
    int fast = argc > 4 && !strcmp(argv[4], "fast");
    if (!op || be <= 0 || n <= 0) {
        fprintf(stderr, "accuracy_sweep: unknown operation or backend, or bad N\n");
        return 2;
    }
    qb_options o = {.backend = (qb_backend)be, .accuracy = fast ? QB_ACCURACY_FAST : QB_ACCURACY_HIGH};
    qb_context *c;
    if (qb_context_create(&o, &c) != QB_OK) {
        fprintf(stderr, "accuracy_sweep: %s\n", qb_last_error_global());
        return 1;
    }
    for (int cls = 0; cls < op->n_classes; cls++)
        for (int ex = 0; ex <= (op->has_t && !fast); ex++) {
            qbt_buffers b;
            if (qbt_alloc(&b, op, (size_t)n, 0)) return 1;
            qbt_fill(&b, cls, ex, 12345 + (uint64_t)cls);
            if (qbt_run(c, &b) != QB_OK) return 1;
            double me = 0, mn = 0;
            for (size_t i = 0; i < (size_t)n; i++) {
                float in[40], out[40];
                qbt_gather_in(&b, i, in);
                qbt_gather_out(&b, i, out);
                qbt_err e = qbt_element_error(op, in, out);
                if (e.abs_err > me) me = e.abs_err;
                if (e.norm_err > mn) mn = e.norm_err;
            }
            printf("%s %s %s %-15s %s: max err %.3e, norm %.3e (bound %.1e)\n", op->name, argv[2],
                   fast ? "fast" : "high", op->classes[cls], ex ? "t[-1,2]" : "t[0,1] ", me, mn,
                   op->bound[fast]);
            qbt_free(&b);
        }
    qb_context_destroy(c);
    return 0;
}
