/* The memory-bandwidth roof, measured in the same run: STREAM-style copy (c = a, 16 B per
 * element) and triad (a = b + s c, 24 B per element) on double arrays far larger than the
 * last-level cache, one thread and all cores; the best of several passes, as STREAM reports.
 * Bytes are counted as STREAM does (no write-allocate traffic), like qbt_op.bytes. A third
 * pass copies with non-temporal stores, which is what qbatch's kernels do for big outputs
 * (no write-allocate reads): without it such rows would beat the roof. */
#include "bench.h"

#include <stdlib.h>
#include <string.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#ifdef _OPENMP
#include <omp.h>
#endif

static double pass(int kind, double *a, double *b, double *c, long long n, int threads)
{
    double t0 = timer_now();
    if (kind == 0) {
#pragma omp parallel for schedule(static) num_threads(threads)
        for (long long i = 0; i < n; i++) c[i] = a[i];
    } else if (kind == 2) {
#if defined(__SSE2__)
        /* copy with non-temporal stores (no write-allocate reads), as qbatch's kernels use for
         * big outputs: n is a multiple of 8 and the arrays are 64-byte aligned */
#pragma omp parallel for schedule(static) num_threads(threads)
        for (long long i = 0; i < n; i += 2) _mm_stream_pd(c + i, _mm_load_pd(a + i));
        _mm_sfence();
#else
#pragma omp parallel for schedule(static) num_threads(threads)
        for (long long i = 0; i < n; i++) c[i] = a[i];
#endif
    } else {
        const double s = 3.0;
#pragma omp parallel for schedule(static) num_threads(threads)
        for (long long i = 0; i < n; i++) a[i] = b[i] + s * c[i];
    }
    return timer_now() - t0;
}

static double measure(int kind, double *a, double *b, double *c, long long n, int threads, double min_time)
{
    double best = 1e30, total = 0;
    int passes = 0;
    /* no separate warm-up: the pages are touched at allocation and the best pass is kept */
    while (passes < 3 || (total < min_time && passes < 20)) {
        double t = pass(kind, a, b, c, n, threads);
        if (t < best) best = t;
        total += t, passes++;
    }
    double bytes = (double)n * sizeof(double) * (kind == 1 ? 3 : 2);
    return bytes / best * 1e-9;
}

void roof_measure(bench_roof *roof, size_t bytes, double min_time)
{
    memset(roof, 0, sizeof *roof);
    long long n = (long long)(bytes / 3 / sizeof(double));
    if (n < 1024) n = 1024;
    n &= ~7LL;
    double *a = qb_aligned_alloc((size_t)n * sizeof(double));
    double *b = qb_aligned_alloc((size_t)n * sizeof(double));
    double *c = qb_aligned_alloc((size_t)n * sizeof(double));
    int all = 1;
#ifdef _OPENMP
    all = omp_get_num_procs();
#endif
    roof->threads_all = all;
    if (a && b && c) {
        /* first touch by all threads, as the all-cores passes will use the pages */
#pragma omp parallel for schedule(static) num_threads(all)
        for (long long i = 0; i < n; i++) a[i] = 1.0, b[i] = 2.0, c[i] = 0.5;
        for (int t = 0; t < 2; t++) {
            int th = t == 0 ? 1 : all;
            timer_pin(th);
            roof->copy_gbps[t] = measure(0, a, b, c, n, th, min_time);
            roof->triad_gbps[t] = measure(1, a, b, c, n, th, min_time);
            roof->copy_nt_gbps[t] = measure(2, a, b, c, n, th, min_time);
        }
        volatile double sink = a[n / 2] + c[n / 3];
        (void)sink;
        roof->bytes = (size_t)n * 3 * sizeof(double);
        roof->done = 1;
    }
    qb_aligned_free(a), qb_aligned_free(b), qb_aligned_free(c);
}

/* the roof for a row with this many threads: the best of copy, triad and non-temporal copy
 * (all cores: and of the one-thread figure) */
double roof_gbps(const bench_roof *roof, int threads)
{
    if (!roof->done) return 0;
    double one = roof->copy_gbps[0] > roof->triad_gbps[0] ? roof->copy_gbps[0] : roof->triad_gbps[0];
    double all = roof->copy_gbps[1] > roof->triad_gbps[1] ? roof->copy_gbps[1] : roof->triad_gbps[1];
    if (roof->copy_nt_gbps[0] > one) one = roof->copy_nt_gbps[0];
    if (roof->copy_nt_gbps[1] > all) all = roof->copy_nt_gbps[1];
    /* all cores can always do what one thread does: on a noisy machine take the better */
    return threads > 1 && all > one ? all : one;
}
