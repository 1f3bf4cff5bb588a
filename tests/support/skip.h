/* Suites forced onto one backend through QBATCH_BACKEND skip themselves (exit status 77, which
 * meson reports as SKIP) where that backend cannot run, e.g. the avx512 run on a CPU without
 * AVX-512. */
#ifndef QBATCH_SKIP_H
#define QBATCH_SKIP_H

#include <stdio.h>
#include <stdlib.h>

#include "qbatch/qbatch.h"

static inline int qbt_skip_unavailable_backend(void)
{
    const char *e = getenv("QBATCH_BACKEND");
    int b = e ? qb_backend_from_name(e) : -1;
    if (b <= 0 || qb_backend_available((qb_backend)b)) return 0;
    printf("SKIP: backend %s is not available on this machine\n", e);
    return 77;
}

#endif
