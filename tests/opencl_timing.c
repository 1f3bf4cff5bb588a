/*
 * opencl_timing: OpenCL against the CPU backends at a large n (docs/opencl.md's table).
 *   opencl_timing [N] [REPS] [op,op,...]
 * For every operation: the best over REPS calls (the backends called in turn) of the wall time of the CPU backends
 * (AVX-512 and AVX2 with 2 threads, or QBT_CPU_THREADS; scalar with 1) and of OpenCL's kernel time (profiling
 * events) and end-to-end time (mapping included), as Melem/s; plus the build times. A test-
 * local helper (not installed, not run by `meson test`).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "support/qbt.h"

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

/* the best of the calls: on a shared machine, the one least disturbed by other work */
static double best(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_d);
    return v[0];
}

/* The backends compared, timed call by call in turn (so that a change in the machine's load
 * affects all of them alike): best wall seconds, and OpenCL's kernel and total seconds. */
enum { B_SCALAR, B_AVX2, B_AVX512, B_OPENCL, B_COUNT };

static int time_all(qb_accuracy acc, qbt_buffers *b, int reps, double *wall, double *kern, double *total)
{
    static const qb_backend be[B_COUNT] = {QB_BACKEND_SCALAR, QB_BACKEND_AVX2, QB_BACKEND_AVX512,
                                           QB_BACKEND_OPENCL};
    int cpu_threads = getenv("QBT_CPU_THREADS") ? atoi(getenv("QBT_CPU_THREADS")) : 2;
    const int threads[B_COUNT] = {1, cpu_threads, cpu_threads, 1};
    qb_context *c[B_COUNT] = {0};
    static double w[B_COUNT][64], k[64], t[64];
    if (reps > 64) reps = 64;
    int rc = 0;
    for (int i = 0; i < B_COUNT && !rc; i++) {
        qb_options o = {.backend = be[i], .accuracy = acc, .threads = threads[i]};
        if (qb_context_create(&o, &c[i]) != QB_OK) {
            fprintf(stderr, "%s: %s\n", qb_backend_name(be[i]), qb_last_error_global());
            rc = -1;
        } else if (qbt_run(c[i], b) != QB_OK) { /* warm: page faults, caches */
            rc = -1;
        }
    }
    for (int r = 0; r < reps && !rc; r++)
        for (int i = 0; i < B_COUNT; i++) {
            if (i == B_SCALAR && r >= 3) continue; /* slow; three are enough */
            double t0 = now();
            if (qbt_run(c[i], b) != QB_OK) {
                fprintf(stderr, "%s: %s\n", qb_backend_name(be[i]), qb_context_last_error(c[i]));
                rc = -1;
                break;
            }
            w[i][r] = now() - t0;
            qb_opencl_stats st;
            if (i == B_OPENCL && qb_context_opencl_stats(c[i], &st) == QB_OK)
                k[r] = st.last_kernel_seconds, t[r] = st.last_total_seconds;
        }
    if (!rc) {
        for (int i = 0; i < B_COUNT; i++) wall[i] = best(w[i], i == B_SCALAR && reps > 3 ? 3 : reps);
        *kern = best(k, reps), *total = best(t, reps);
    }
    for (int i = 0; i < B_COUNT; i++) qb_context_destroy(c[i]);
    return rc;
}

int main(int argc, char **argv)
{
    size_t n = argc > 1 ? (size_t)strtoull(argv[1], NULL, 10) : 8000000;
    int reps = argc > 2 ? atoi(argv[2]) : 9;
    const char *only = argc > 3 ? argv[3] : NULL;
    if (!qb_backend_available(QB_BACKEND_OPENCL)) {
        fprintf(stderr, "no OpenCL device\n");
        return 77;
    }
    for (int a = 0; a < 2; a++) {
        qb_options o = {.backend = QB_BACKEND_OPENCL, .accuracy = (qb_accuracy)a};
        qb_context *c;
        double t0 = now();
        if (qb_context_create(&o, &c) != QB_OK) {
            fprintf(stderr, "opencl: %s\n", qb_last_error_global());
            return 1;
        }
        qb_opencl_stats st;
        qb_context_opencl_stats(c, &st);
        printf("# %s, %s: qb_context_create %.3f s (build %.3f s, %s)\n", st.device_name,
               a ? "fast" : "high", now() - t0, st.build_seconds,
               st.build_cached ? "from PoCL's cache" : "compiled");
        qb_context_destroy(c);
    }
    printf("# n = %zu, best of %d calls each (backends in turn), Melem/s (higher is better)\n", n, reps);
    printf("%-24s %10s %10s %10s %10s %10s %8s %8s\n", "op", "scalar", "avx2x2", "avx512x2",
           "cl-kernel", "cl-total", "k/avx512", "tot/k");
    for (int i = 0; i < qbt_op_count; i++) {
        const qbt_op *op = &qbt_ops[i];
        for (int a = 0; a < (op->uses_accuracy ? 2 : 1); a++) {
            char name[64];
            snprintf(name, sizeof name, "%s%s", op->name, op->uses_accuracy ? (a ? "/fast" : "/high") : "");
            if (only && !strstr(only, op->name)) continue;
            qbt_buffers b;
            if (qbt_alloc(&b, op, n, 0)) return 1;
            qbt_fill_mixed(&b, 0, 42);
            double w[B_COUNT], wk = 0, wt = 0;
            if (time_all((qb_accuracy)a, &b, reps, w, &wk, &wt)) {
                qbt_free(&b);
                return 1;
            }
            double ws = w[B_SCALAR], w2 = w[B_AVX2], w5 = w[B_AVX512];
            double m = (double)n * 1e-6;
            printf("%-24s %10.1f %10.1f %10.1f %10.1f %10.1f %7.0f%% %8.2f\n", name, m / ws, m / w2,
                   m / w5, m / wk, m / wt, 100.0 * w5 / wk, wt / wk);
            fflush(stdout);
            qbt_free(&b);
        }
    }
    return 0;
}
