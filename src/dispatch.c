/*
 * Run-time dispatch: which ISAs this CPU and OS support (cpuid and xgetbv), and the function
 * table of each CPU backend. The features are read once; QBATCH_DISABLE_ISA (a comma list
 * of sse41, avx2, avx512) hides some, so tests can run the dispatch of an older CPU here.
 */
#include <stdlib.h>
#include <string.h>

#include "context.h"

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>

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
    int sse41 = (c >> 19) & 1, fma = (c >> 12) & 1, osxsave = (c >> 27) & 1, avx = (c >> 28) & 1;
    if (sse41) f |= QB_CPU_SSE41;
    if (!osxsave || !avx) return f;
    unsigned long long xcr0 = xgetbv0();
    int os_ymm = (xcr0 & 0x6) == 0x6;    /* XMM and YMM state saved by the OS */
    int os_zmm = (xcr0 & 0xe6) == 0xe6;  /* plus opmask, ZMM_Hi256, Hi16_ZMM */
    if (!__get_cpuid_count(7, 0, &a, &b, &c, &d)) return f;
    int avx2 = (b >> 5) & 1;
    int avx512 = ((b >> 16) & 1) && ((b >> 17) & 1) && ((b >> 30) & 1) && ((b >> 31) & 1); /* F DQ BW VL */
    if (os_ymm && avx2 && fma) f |= QB_CPU_AVX2;
    if (os_zmm && avx512 && fma && (f & QB_CPU_AVX2)) f |= QB_CPU_AVX512;
    return f;
}
#else
static unsigned detect(void) { return 0; }
#endif

static unsigned hidden_by_env(void)
{
    const char *e = getenv("QBATCH_DISABLE_ISA");
    unsigned m = 0;
    if (!e) return 0;
    if (strstr(e, "avx512")) m |= QB_CPU_AVX512;
    if (strstr(e, "avx2")) m |= QB_CPU_AVX2 | QB_CPU_AVX512;
    if (strstr(e, "sse41")) m |= QB_CPU_SSE41 | QB_CPU_AVX2 | QB_CPU_AVX512;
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

const qb_kernel_table *qb_cpu_table(qb_backend b)
{
    switch (b) {
    case QB_BACKEND_SCALAR: return &qb_table_scalar;
#ifdef QB_HAVE_X86_SIMD
    case QB_BACKEND_SSE41: return &qb_table_sse41;
    case QB_BACKEND_AVX2: return &qb_table_avx2;
    case QB_BACKEND_AVX512: return &qb_table_avx512;
#endif
    default: return NULL;
    }
}

const char *qb_cpu_unavailable_reason(qb_backend b)
{
    static const unsigned need[] = {[QB_BACKEND_SSE41] = QB_CPU_SSE41,
                                    [QB_BACKEND_AVX2] = QB_CPU_AVX2,
                                    [QB_BACKEND_AVX512] = QB_CPU_AVX512};
    if (b == QB_BACKEND_SCALAR) return NULL;
    if (b < QB_BACKEND_SSE41 || b > QB_BACKEND_AVX512) return "not a CPU backend";
    if (!qb_cpu_table(b)) return "this build has no x86 SIMD backends (non-x86 host or -Dsimd=disabled)";
    if (qb_cpu_features() & need[b]) return NULL;
    if (hidden_by_env() & need[b]) return "hidden by QBATCH_DISABLE_ISA";
    switch (b) {
    case QB_BACKEND_SSE41: return "this CPU has no SSE4.1";
    case QB_BACKEND_AVX2: return "this CPU (or OS) lacks AVX2 with FMA";
    default: return "this CPU (or OS) lacks AVX-512 F/VL/DQ/BW";
    }
}

qb_backend qb_backend_best(void)
{
    unsigned f = qb_cpu_features();
    if (qb_cpu_table(QB_BACKEND_AVX512) && (f & QB_CPU_AVX512)) return QB_BACKEND_AVX512;
    if (qb_cpu_table(QB_BACKEND_AVX2) && (f & QB_CPU_AVX2)) return QB_BACKEND_AVX2;
    if (qb_cpu_table(QB_BACKEND_SSE41) && (f & QB_CPU_SSE41)) return QB_BACKEND_SSE41;
    return QB_BACKEND_SCALAR;
}
