/*
 * Run-time dispatch, in one place: which ISAs this CPU and OS support (cpuid and xgetbv,
 * read once), and one table of backends from which qb_context_create fills every table of a
 * context. QBATCH_DISABLE_ISA (a comma list of sse41, avx2, avx512) hides features, so tests
 * can run the dispatch of an older CPU here. Adding a backend is one row below.
 */
#include <stdlib.h>
#include <string.h>

#include "dispatch.h"

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>

/* cpuid leaf 1 ECX, leaf 7 EBX, and XCR0 bits */
enum {
    CPUID1_ECX_FMA = 1u << 12,
    CPUID1_ECX_SSE41 = 1u << 19,
    CPUID1_ECX_OSXSAVE = 1u << 27,
    CPUID1_ECX_AVX = 1u << 28,
    CPUID7_EBX_AVX2 = 1u << 5,
    CPUID7_EBX_AVX512 = (1u << 16) | (1u << 17) | (1u << 30) | (1u << 31), /* F DQ BW VL */
    XCR0_YMM = 0x6,  /* XMM and YMM state */
    XCR0_ZMM = 0xe6, /* plus opmask, ZMM_Hi256, Hi16_ZMM */
};

static unsigned long long xgetbv0(void)
{
    unsigned eax, edx;
    __asm__ volatile("xgetbv" : "=a"(eax), "=d"(edx) : "c"(0));
    return ((unsigned long long)edx << 32) | eax;
}

static unsigned detect(void)
{
    unsigned a, b, c, d, f = 0;
    if (!__get_cpuid(1, &a, &b, &c, &d)) return 0;
    if (c & CPUID1_ECX_SSE41) f |= QB_CPU_SSE41;
    int fma = (c & CPUID1_ECX_FMA) != 0;
    if ((c & (CPUID1_ECX_OSXSAVE | CPUID1_ECX_AVX)) != (CPUID1_ECX_OSXSAVE | CPUID1_ECX_AVX)) return f;
    unsigned long long xcr0 = xgetbv0();
    if (!__get_cpuid_count(7, 0, &a, &b, &c, &d)) return f;
    if ((xcr0 & XCR0_YMM) == XCR0_YMM && (b & CPUID7_EBX_AVX2) && fma) f |= QB_CPU_AVX2;
    if ((xcr0 & XCR0_ZMM) == XCR0_ZMM && (b & CPUID7_EBX_AVX512) == CPUID7_EBX_AVX512 && fma)
        f |= QB_CPU_AVX512;
    return f;
}
#else
static unsigned detect(void) { return 0; }
#endif

/* One row a backend. A CPU backend runs where the CPU has every feature in `need` (each ISA
 * also needs the ones below it, so hiding one hides those above it too). */
typedef struct {
    const char *isa;                 /* its name in QBATCH_DISABLE_ISA, NULL for none */
    unsigned own, need;              /* the feature it adds; all it needs */
    const char *lacks;               /* why a CPU without them cannot run it */
    qb_backend_tables tables;
} backend_row;

#define NEED_SSE41 QB_CPU_SSE41
#define NEED_AVX2 (NEED_SSE41 | QB_CPU_AVX2)
#define NEED_AVX512 (NEED_AVX2 | QB_CPU_AVX512)

static const backend_row rows[QB_BACKEND_COUNT] = {
    [QB_BACKEND_SCALAR] = {NULL, 0, 0, NULL, {&qb_table_scalar, &qb_anim_table_scalar, &qb_exec_cpu}},
    /* an ISA left out of the build (-Dsimd=disabled, a non-x86 host, or -Disas=...) has no
     * tables: qb_backend_unavailable says so */
#ifdef QB_HAVE_SSE41
    [QB_BACKEND_SSE41] = {"sse41", QB_CPU_SSE41, NEED_SSE41, "this CPU has no SSE4.1",
                          {&qb_table_sse41, &qb_anim_table_sse41, &qb_exec_cpu}},
#else
    [QB_BACKEND_SSE41] = {"sse41", QB_CPU_SSE41, NEED_SSE41, NULL, {0}},
#endif
#ifdef QB_HAVE_AVX2
    [QB_BACKEND_AVX2] = {"avx2", QB_CPU_AVX2, NEED_AVX2, "this CPU (or OS) lacks AVX2 with FMA",
                         {&qb_table_avx2, &qb_anim_table_avx2, &qb_exec_cpu}},
#else
    [QB_BACKEND_AVX2] = {"avx2", QB_CPU_AVX2, NEED_AVX2, NULL, {0}},
#endif
#ifdef QB_HAVE_AVX512
    [QB_BACKEND_AVX512] = {"avx512", QB_CPU_AVX512, NEED_AVX512, "this CPU (or OS) lacks AVX-512 F/VL/DQ/BW",
                           {&qb_table_avx512, &qb_anim_table_avx512, &qb_exec_cpu}},
#else
    [QB_BACKEND_AVX512] = {"avx512", QB_CPU_AVX512, NEED_AVX512, NULL, {0}},
#endif
    /* the device runs the kernels; the best CPU backend's animation table serves what stays
     * on the CPU (qb_exec_opencl says what) */
    [QB_BACKEND_OPENCL] = {NULL, 0, 0, NULL, {NULL, NULL, &qb_exec_opencl}},
};

static unsigned hidden_by_env(void)
{
    const char *e = getenv("QBATCH_DISABLE_ISA");
    unsigned m = 0;
    if (!e) return 0;
    for (int b = 0; b < QB_BACKEND_COUNT; b++)
        if (rows[b].isa && strstr(e, rows[b].isa)) m |= rows[b].own;
    return m;
}

unsigned qb_cpu_features(void)
{
    static unsigned cached;
    static int done;
    if (!__atomic_load_n(&done, __ATOMIC_ACQUIRE)) {
        __atomic_store_n(&cached, detect(), __ATOMIC_RELAXED);
        __atomic_store_n(&done, 1, __ATOMIC_RELEASE);
    }
    return __atomic_load_n(&cached, __ATOMIC_RELAXED) & ~hidden_by_env();
}

static int is_cpu(qb_backend b) { return rows[b].tables.exec != &qb_exec_opencl; }

const char *qb_backend_unavailable(qb_backend b)
{
    if ((unsigned)b >= QB_BACKEND_COUNT || b == QB_BACKEND_AUTO) return "not a backend";
    const backend_row *r = &rows[b];
    if (!is_cpu(b)) return r->tables.exec->available() ? NULL : "no OpenCL device (or built without OpenCL)";
    if (!r->tables.kernels)
        return "this build has no such backend (non-x86 host, -Dsimd=disabled or -Disas without it)";
    unsigned f = qb_cpu_features();
    if ((f & r->need) == r->need) return NULL;
    if (hidden_by_env() & r->need) return "hidden by QBATCH_DISABLE_ISA";
    return r->lacks;
}

qb_backend qb_backend_best(void)
{
    for (int b = QB_BACKEND_COUNT - 1; b > QB_BACKEND_SCALAR; b--)
        if (is_cpu((qb_backend)b) && !qb_backend_unavailable((qb_backend)b)) return (qb_backend)b;
    return QB_BACKEND_SCALAR;
}

qb_backend_tables qb_backend_tables_of(qb_backend b)
{
    qb_backend_tables t = rows[b].tables;
    if (!t.anim) t.anim = rows[qb_backend_best()].tables.anim;
    return t;
}

int qb_backend_available(qb_backend b)
{
    if (b == QB_BACKEND_AUTO) return 1;
    if ((unsigned)b >= QB_BACKEND_COUNT) return 0;
    return qb_backend_unavailable(b) == NULL;
}
