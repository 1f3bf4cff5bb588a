/* The one dispatch point (dispatch.c): CPU features, and every table of a backend. */
#ifndef QBATCH_DISPATCH_H
#define QBATCH_DISPATCH_H

#include "backend.h"

/* CPU features, one bit each (cpuid and xgetbv, minus QBATCH_DISABLE_ISA) */
enum {
    QB_CPU_SSE41 = 1u << 0,  /* SSE4.1 */
    QB_CPU_AVX2 = 1u << 1,   /* AVX2 and FMA, YMM state saved by the OS */
    QB_CPU_AVX512 = 1u << 2, /* AVX-512 F, DQ, BW, VL, ZMM and opmask state saved by the OS */
};
unsigned qb_cpu_features(void);

/* What a context of one backend runs with. */
typedef struct {
    const qb_kernel_table *kernels;
    const qb_anim_table *anim;
    const qb_exec *exec;
} qb_backend_tables;

/* The best CPU backend of this machine. */
qb_backend qb_backend_best(void);
/* NULL when backend b can run here, else why not (for OpenCL: only whether the build has it;
 * the device is looked for by its executor's create). */
const char *qb_backend_unavailable(qb_backend b);
/* The tables of backend b (which must be available). */
qb_backend_tables qb_backend_tables_of(qb_backend b);

#endif /* QBATCH_DISPATCH_H */
