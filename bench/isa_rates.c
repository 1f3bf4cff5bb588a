/*
 * `qbatch-bench --suite isa`: how many instructions of each kind this CPU retires per second at
 * each vector width (SSE 128-bit, AVX2 256-bit, AVX-512 512-bit), one thread. Each rate is
 * measured on 12 independent chains of the instruction (enough to cover its latency on every
 * x86 core we know), so it is the throughput, not the latency; loads and stores go to 12
 * different 64-byte slots of an L1-resident buffer.
 *
 * Why it is in the benchmark: the speed of a wider path over a narrower one is at most the
 * ratio of their lane rates. Where a 512-bit instruction issues as often as a 256-bit one
 * (Zen 5, Intel's big cores), AVX2 is at most half as fast as AVX-512 on compute-bound work
 * and SSE4.1 a quarter; where 512-bit instructions issue at half rate (as on Zen 4, not
 * measured here), AVX2 can come close to AVX-512.
 * The table prints those ratios for the instructions the kernels are made of.
 */
#include <regex.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "bench.h"
#include "qbatch/qbatch.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* one instruction on the 12 chains: registers 0..11, operand register 15 (1.0: every chain
 * keeps a normal value, no microcode assists) */
#define R12(op) op("0") op("1") op("2") op("3") op("4") op("5") op("6") op("7") op("8") op("9") op("10") op("11")
#define CLOB "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7", "xmm8", "xmm9", "xmm10", "xmm11", "xmm15"

/* SSE (legacy encoding, as the SSE4.1 backend is compiled): 2-operand forms */
#define S_MUL(r) "mulps %%xmm15, %%xmm" r "\n\t"
#define S_ADD(r) "addps %%xmm15, %%xmm" r "\n\t"
#define S_SHUF(r) "shufps $0x1b, %%xmm15, %%xmm" r "\n\t"
#define S_SQRT(r) "sqrtps %%xmm15, %%xmm" r "\n\t"
#define S_DIV(r) "divps %%xmm15, %%xmm" r "\n\t"
/* VEX / EVEX forms at width W (ymm, zmm) */
#define V_FMA(W, r) "vfmadd231ps %%" W "15, %%" W "15, %%" W r "\n\t"
#define V_MUL(W, r) "vmulps %%" W "15, %%" W r ", %%" W r "\n\t"
#define V_ADD(W, r) "vaddps %%" W "15, %%" W r ", %%" W r "\n\t"
#define V_SHUF(W, r) "vshufps $0x1b, %%" W "15, %%" W r ", %%" W r "\n\t"
#define V_SQRT(W, r) "vsqrtps %%" W "15, %%" W r "\n\t"
#define V_DIV(W, r) "vdivps %%" W "15, %%" W r ", %%" W r "\n\t"
#define Y_FMA(r) V_FMA("ymm", r)
#define Y_MUL(r) V_MUL("ymm", r)
#define Y_ADD(r) V_ADD("ymm", r)
#define Y_SHUF(r) V_SHUF("ymm", r)
#define Y_SQRT(r) V_SQRT("ymm", r)
#define Y_DIV(r) V_DIV("ymm", r)
#define Z_FMA(r) V_FMA("zmm", r)
#define Z_MUL(r) V_MUL("zmm", r)
#define Z_ADD(r) V_ADD("zmm", r)
#define Z_SHUF(r) V_SHUF("zmm", r)
#define Z_SQRT(r) V_SQRT("zmm", r)
#define Z_DIV(r) V_DIV("zmm", r)

/* ns per instruction: the best of `runs` timed runs of `iters` loop trips of 12 instructions */
#define RATE_FN(name, attr, init, fini, op)                                                    \
    attr static double name(long iters, int runs)                                              \
    {                                                                                          \
        static const float one = 1.0f;                                                         \
        double best = 1e30;                                                                    \
        for (int r = 0; r < runs; r++) {                                                       \
            __asm__ volatile(init ::"m"(one) : CLOB);                                          \
            double t0 = now();                                                                 \
            for (long i = 0; i < iters; i++) __asm__ volatile(R12(op) ::: CLOB);               \
            double t = (now() - t0) / ((double)iters * 12) * 1e9;                              \
            __asm__ volatile(fini ::: CLOB);                                                   \
            if (t < best) best = t;                                                            \
        }                                                                                      \
        return best;                                                                           \
    }

/* loads and stores, L1-resident: 12 different 64-byte slots of buf (address in %0) */
#define RATE_MEM_FN(name, attr, fini, op)                                                      \
    attr static double name(long iters, int runs)                                              \
    {                                                                                          \
        static float buf[12 * 16] __attribute__((aligned(64)));                                \
        double best = 1e30;                                                                    \
        for (int r = 0; r < runs; r++) {                                                       \
            double t0 = now();                                                                 \
            for (long i = 0; i < iters; i++) __asm__ volatile(R12(op) ::"r"(buf) : CLOB, "memory"); \
            double t = (now() - t0) / ((double)iters * 12) * 1e9;                              \
            __asm__ volatile(fini ::: CLOB);                                                   \
            if (t < best) best = t;                                                            \
        }                                                                                      \
        return best;                                                                           \
    }
#define S_LOAD(r) "movups " r "*64(%0), %%xmm" r "\n\t"
#define S_STORE(r) "movups %%xmm" r ", " r "*64(%0)\n\t"
#define Y_LOAD(r) "vmovups " r "*64(%0), %%ymm" r "\n\t"
#define Y_STORE(r) "vmovups %%ymm" r ", " r "*64(%0)\n\t"
#define Z_LOAD(r) "vmovups " r "*64(%0), %%zmm" r "\n\t"
#define Z_STORE(r) "vmovups %%zmm" r ", " r "*64(%0)\n\t"

/* every register of the chains and the operand set to 1.0f (fma and add count up from it,
 * mul and div keep it: normal values throughout, no microcode assists) */
#define COPY(mov, W) mov " %%" W "15, %%" W "0\n\t" mov " %%" W "15, %%" W "1\n\t" mov " %%" W "15, %%" W "2\n\t" \
    mov " %%" W "15, %%" W "3\n\t" mov " %%" W "15, %%" W "4\n\t" mov " %%" W "15, %%" W "5\n\t"                  \
    mov " %%" W "15, %%" W "6\n\t" mov " %%" W "15, %%" W "7\n\t" mov " %%" W "15, %%" W "8\n\t"                  \
    mov " %%" W "15, %%" W "9\n\t" mov " %%" W "15, %%" W "10\n\t" mov " %%" W "15, %%" W "11\n\t"
#define INIT_X "movss %0, %%xmm15\n\tshufps $0, %%xmm15, %%xmm15\n\t" COPY("movaps", "xmm")
#define INIT_Y "vbroadcastss %0, %%ymm15\n\t" COPY("vmovaps", "ymm")
#define INIT_Z "vbroadcastss %0, %%zmm15\n\t" COPY("vmovaps", "zmm")
/* no dirty upper halves left for legacy SSE code after the run */
#define FINI_X ""
#define FINI_V "vzeroupper\n\t"

#define SSE_ATTR __attribute__((target("sse4.1")))
#define AVX2_ATTR __attribute__((target("avx2,fma")))
#define AVX512_ATTR __attribute__((target("avx512f")))

RATE_FN(s_mul, SSE_ATTR, INIT_X, FINI_X, S_MUL)
RATE_FN(s_add, SSE_ATTR, INIT_X, FINI_X, S_ADD)
RATE_FN(s_shuf, SSE_ATTR, INIT_X, FINI_X, S_SHUF)
RATE_FN(s_sqrt, SSE_ATTR, INIT_X, FINI_X, S_SQRT)
RATE_FN(s_div, SSE_ATTR, INIT_X, FINI_X, S_DIV)
RATE_FN(y_fma, AVX2_ATTR, INIT_Y, FINI_V, Y_FMA)
RATE_FN(y_mul, AVX2_ATTR, INIT_Y, FINI_V, Y_MUL)
RATE_FN(y_add, AVX2_ATTR, INIT_Y, FINI_V, Y_ADD)
RATE_FN(y_shuf, AVX2_ATTR, INIT_Y, FINI_V, Y_SHUF)
RATE_FN(y_sqrt, AVX2_ATTR, INIT_Y, FINI_V, Y_SQRT)
RATE_FN(y_div, AVX2_ATTR, INIT_Y, FINI_V, Y_DIV)
RATE_FN(z_fma, AVX512_ATTR, INIT_Z, FINI_V, Z_FMA)
RATE_FN(z_mul, AVX512_ATTR, INIT_Z, FINI_V, Z_MUL)
RATE_FN(z_add, AVX512_ATTR, INIT_Z, FINI_V, Z_ADD)
RATE_FN(z_shuf, AVX512_ATTR, INIT_Z, FINI_V, Z_SHUF)
RATE_FN(z_sqrt, AVX512_ATTR, INIT_Z, FINI_V, Z_SQRT)
RATE_FN(z_div, AVX512_ATTR, INIT_Z, FINI_V, Z_DIV)

RATE_MEM_FN(s_load, SSE_ATTR, FINI_X, S_LOAD)
RATE_MEM_FN(s_store, SSE_ATTR, FINI_X, S_STORE)
RATE_MEM_FN(y_load, AVX2_ATTR, FINI_V, Y_LOAD)
RATE_MEM_FN(y_store, AVX2_ATTR, FINI_V, Y_STORE)
RATE_MEM_FN(z_load, AVX512_ATTR, FINI_V, Z_LOAD)
RATE_MEM_FN(z_store, AVX512_ATTR, FINI_V, Z_STORE)

typedef double (*rate_fn)(long iters, int runs);

int bench_isa_suite(const bench_config *c)
{
    enum { NI = 8 };
    static const char *const names[NI] = {"fma", "mul", "add", "shuffle", "sqrt", "div", "load", "store"};
    static const char *const wname[3] = {"sse41", "avx2", "avx512"};
    static const qb_backend wb[3] = {QB_BACKEND_SSE41, QB_BACKEND_AVX2, QB_BACKEND_AVX512};
    static const rate_fn fns[3][NI] = {{NULL, s_mul, s_add, s_shuf, s_sqrt, s_div, s_load, s_store},
                                       {y_fma, y_mul, y_add, y_shuf, y_sqrt, y_div, y_load, y_store},
                                       {z_fma, z_mul, z_add, z_shuf, z_sqrt, z_div, z_load, z_store}};
    static const int lanes[3] = {4, 8, 16};
    /* the library's own detection (cpuid and the OS's register support, xgetbv) */
    int have[3] = {qb_backend_available(QB_BACKEND_SSE41), qb_backend_available(QB_BACKEND_AVX2),
                   qb_backend_available(QB_BACKEND_AVX512)};
    const int runs = c->repeat_given ? c->repeat : 5;
    regex_t re_, *re = NULL;
    if (c->filter && regcomp(&re_, c->filter, REG_EXTENDED | REG_NOSUB) == 0) re = &re_;
    int any_w = 0, any_row = 0;
    for (int w = 0; w < 3; w++) any_w |= suite_backend_picked(c, wb[w]) && have[w];
    for (int i = 0; i < NI; i++)
        for (int w = 0; w < 3; w++) {
            char nm[32];
            snprintf(nm, sizeof nm, "%s/%s", names[i], wname[w]);
            any_row |= suite_backend_picked(c, wb[w]) && (!re || !regexec(re, names[i], 0, NULL, 0) || !regexec(re, nm, 0, NULL, 0));
        }
    if (!any_w || !any_row) {
        fprintf(stderr, "qbatch-bench: %s matches no row of --suite isa (rows: INSTR or INSTR/WIDTH, INSTR one of "
                        "fma, mul, add, shuffle, sqrt, div, load, store; WIDTH, as --backend, sse41, avx2, avx512, "
                        "those this CPU has)\n", !any_w ? "--backend" : "--benchmark_filter");
        if (re) regfree(re);
        return EXIT_BENCH_USAGE;
    }
    printf("qbatch-bench --suite isa: instruction throughput at each vector width, one thread, 12\n"
           "independent chains an instruction (ns per instruction, best of %d runs of about %.3g s), and\n"
           "what it makes of the lane rate (floats per ns) of each backend; '-' where the CPU lacks the ISA\n"
           "(SSE has no FMA) or --backend leaves it out. A wider backend can be at most 'lanes ratio'\n"
           "times as fast on work bound by these instructions.\n\n", runs, c->min_time / runs);
    printf("%-8s %10s %10s %10s   %8s %8s %8s   %11s %11s\n", "instr", "sse ns", "avx2 ns", "avx512 ns",
           "sse f/ns", "avx2", "avx512", "avx2/avx512", "sse/avx512");
    for (int i = 0; i < NI; i++) {
        double ns[3] = {0, 0, 0};
        int shown = 0;
        for (int w = 0; w < 3; w++) {
            char nm[32];
            snprintf(nm, sizeof nm, "%s/%s", names[i], wname[w]);
            if (!have[w] || !fns[w][i] || !suite_backend_picked(c, wb[w])) continue;
            if (re && regexec(re, names[i], 0, NULL, 0) && regexec(re, nm, 0, NULL, 0)) continue;
            /* --min-time over the runs: iterations from a short probe's rate */
            const double probe = fns[w][i](2000, 1), per = 12e-9 * (probe > 1e-3 ? probe : 1e-3);
            const double it = c->min_time / runs / per;
            ns[w] = fns[w][i](it < 1000 ? 1000 : it > 1e9 ? 1000000000L : (long)it, runs), shown = 1;
        }
        if (!shown) continue;
        printf("%-8s", names[i]);
        for (int w = 0; w < 3; w++) {
            if (ns[w] > 0) printf(" %10.3f", ns[w]);
            else printf(" %10s", "-");
        }
        printf("  ");
        for (int w = 0; w < 3; w++) {
            if (ns[w] > 0) printf(" %8.1f", lanes[w] / ns[w]);
            else printf(" %8s", "-");
        }
        printf("  ");
        for (int w = 1; w >= 0; w--) { /* avx2, then sse */
            if (ns[w] > 0 && ns[2] > 0) printf(" %11.2f", (lanes[w] / ns[w]) / (16 / ns[2]));
            else printf(" %11s", "-");
        }
        printf("\n");
    }
    if (re) regfree(re);
    printf("\nRatios near 0.50 and 0.25: 512-bit instructions issue as fast as narrower ones here, so\n"
           "compute-bound kernels cannot run AVX2 at more than half of AVX-512's speed, nor SSE4.1 at\n"
           "more than a quarter (docs/bench.md, 'Instruction rates').\n");
    return 0;
}

void bench_lane_rates(double rate[3])
{
    static const rate_fn fns[3][3] = {{NULL, s_mul, s_add}, {y_fma, y_mul, y_add}, {z_fma, z_mul, z_add}};
    static const int lanes[3] = {4, 8, 16};
    const int have[3] = {qb_backend_available(QB_BACKEND_SSE41), qb_backend_available(QB_BACKEND_AVX2),
                         qb_backend_available(QB_BACKEND_AVX512)};
    for (int w = 0; w < 3; w++) {
        double sum = 0;
        int k = 0;
        for (int i = 0; i < 3 && have[w]; i++)
            if (fns[w][i]) sum += lanes[w] / fns[w][i](500000L, 5), k++;
        rate[w] = k ? sum / k : 0;
    }
}

#else

void bench_lane_rates(double rate[3]) { rate[0] = rate[1] = rate[2] = 0; }

int bench_isa_suite(const bench_config *c)
{
    (void)c;
    printf("qbatch-bench --suite isa: measures x86 vector instruction rates; not available on this "
           "architecture or compiler\n");
    return 0;
}

#endif
