/*
 * The one split of a batch across threads, used by every batch entry point: [0, n) is cut
 * into one chunk a thread, each starting on a multiple of QB_PAR_ALIGN elements (so a cache
 * line of every stream stays with one thread), and no thread gets fewer than `grain`
 * elements (below that, a parallel region costs more than it saves). Each element's result
 * depends on that element alone, so the results are bit-identical for any thread count.
 */
#ifndef QBATCH_PARALLEL_H
#define QBATCH_PARALLEL_H

#include <stddef.h>

#define QB_PAR_ALIGN 64

/* fn(arg, begin, end) processes elements [begin, end) */
typedef void (*qb_range_fn)(void *arg, size_t begin, size_t end);

/* the threads qb_parallel_for uses for n elements */
static inline int qb_parallel_threads(int threads, size_t n, size_t grain)
{
    if (threads > 1 && n / (size_t)threads < grain) threads = n / grain > 1 ? (int)(n / grain) : 1;
    return threads;
}

void qb_parallel_run(int threads, size_t n, qb_range_fn fn, void *arg); /* parallel.c */

static inline __attribute__((always_inline)) void qb_parallel_for(int threads, size_t n, size_t grain,
                                                                  qb_range_fn fn, void *arg)
{
    int nt = qb_parallel_threads(threads, n, grain);
    if (nt > 1) qb_parallel_run(nt, n, fn, arg);
    else fn(arg, 0, n);
}

#endif /* QBATCH_PARALLEL_H */
