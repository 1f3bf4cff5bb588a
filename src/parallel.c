/* qb_parallel_for's threaded half (OpenMP; without it, one thread does everything). */
#include "parallel.h"

#ifdef _OPENMP
#include <omp.h>
#endif

void qb_parallel_run(int threads, size_t n, qb_range_fn fn, void *arg)
{
#ifdef _OPENMP
#pragma omp parallel num_threads(threads)
    {
        size_t t = (size_t)omp_get_thread_num(), T = (size_t)omp_get_num_threads();
        size_t chunk = (n + T - 1) / T;
        chunk = (chunk + QB_PAR_ALIGN - 1) / QB_PAR_ALIGN * QB_PAR_ALIGN;
        size_t b = t * chunk, e = b + chunk < n ? b + chunk : n;
        if (b < e) fn(arg, b, e);
    }
#else
    (void)threads;
    fn(arg, 0, n);
#endif
}
