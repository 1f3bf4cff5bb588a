/*
 * Loop drivers: turn a per-vector body into a kernel over n elements. The main loop runs
 * whole vectors; the last n % QB_W elements run the same body on masked loads and stores,
 * so element i's result does not depend on where it falls, and nothing outside the arrays
 * is read or written.
 *
 * A body is `void body(const vf *in, vf *out)` over the op's streams in order (src/ops.h).
 */
#ifndef QBATCH_MAP_H
#define QBATCH_MAP_H

#include <stdint.h>

#include "../ops.h"
#include "vec.h"

/*
 * Streaming (non-temporal) stores for calls whose outputs cannot stay in cache anyway: they
 * skip the read-for-ownership of every output line (a third of the write traffic).
 * They need aligned addresses, so the first few elements are peeled off with the masked path;
 * outputs whose alignments differ keep ordinary stores. Returns the peel count, or SIZE_MAX
 * for ordinary stores.
 */
#define QB_STREAM_MIN_BYTES (16u << 20)
QB_INLINE size_t qb_stream_peel(float *const *out, int nout, size_t n)
{
    const size_t vb = QB_W * sizeof(float);
    if (n * sizeof(float) * (size_t)nout < QB_STREAM_MIN_BYTES) return (size_t)-1;
    uintptr_t a = (uintptr_t)out[0] % vb;
    if (a % sizeof(float)) return (size_t)-1;
    for (int k = 1; k < nout; k++)
        if ((uintptr_t)out[k] % vb != a) return (size_t)-1;
    return ((vb - a) % vb) / sizeof(float);
}

/*
 * Arrays that share one misalignment (all from malloc, new or numpy: 16 bytes from a 32- or
 * 64-byte boundary) would split a vector load or store across cache lines in every other
 * iteration; the first few elements are peeled off through the masked path, so the loop's
 * loads and stores fall on vector boundaries, as with aligned arrays. Returns that count, or
 * 0 where the streams are aligned already or their misalignments differ.
 */
QB_INLINE size_t qb_head_peel(const qb_streams *s, int nin, int nout, size_t n)
{
    const size_t vb = QB_W * sizeof(float);
    uintptr_t a = (uintptr_t)s->in[0] % vb;
    if (!a || a % sizeof(float) || n < 4 * QB_W) return 0;
    for (int k = 1; k < nin; k++)
        if ((uintptr_t)s->in[k] % vb != a) return 0;
    for (int k = 0; k < nout; k++)
        if ((uintptr_t)s->out[k] % vb != a) return 0;
    return (vb - a) / sizeof(float);
}

/* Pieces the SoA drivers share. */
/* the inputs of the two vectors at i */
#define QB_LOAD2(s, i, NIN, in, in2)                                                           \
    _Pragma("GCC unroll 16") for (int k = 0; k < NIN; k++) in[k] = v_load(s->in[k] + (i));     \
    _Pragma("GCC unroll 16") for (int k = 0; k < NIN; k++) in2[k] = v_load(s->in[k] + (i) + QB_W)
/* the outputs of the two vectors at i, streamed with nt */
#define QB_STORE2(s, i, NOUT, out, out2, nt)                                                   \
    _Pragma("GCC unroll 16") for (int k = 0; k < NOUT; k++) {                                  \
        if (nt) v_stream(s->out[k] + (i), out[k]), v_stream(s->out[k] + (i) + QB_W, out2[k]);  \
        else v_store(s->out[k] + (i), out[k]), v_store(s->out[k] + (i) + QB_W, out2[k]);       \
    }
/* m <= QB_W elements at i through body: a whole vector or the masked tail */
#define QB_SOA_ONE(name, NIN, NOUT, body)                                                      \
    QB_INLINE void name##_one(const qb_streams *s, size_t i, size_t m)                         \
    {                                                                                          \
        vf in[NIN], out[NOUT];                                                                 \
        _Pragma("GCC unroll 16") for (int k = 0; k < NIN; k++)                                 \
            in[k] = m == QB_W ? v_load(s->in[k] + i) : v_load_n(s->in[k] + i, m);              \
        body(in, out);                                                                         \
        _Pragma("GCC unroll 16") for (int k = 0; k < NOUT; k++) {                              \
            if (m == QB_W) v_store(s->out[k] + i, out[k]);                                     \
            else v_store_n(s->out[k] + i, out[k], m);                                          \
        }                                                                                      \
    }
/* The loop over n: pairs(s, i, m, nt) runs m pairs of vectors from i (streaming stores past
 * QB_STREAM_MIN_BYTES, after an alignment peel; else after the shared-misalignment peel),
 * then one vector, then the masked tail. */
#define QB_SOA_LOOP(name, NIN, NOUT, pairs)                                                    \
    void QB_FN(name)(const qb_streams *s, size_t n)                                            \
    {                                                                                          \
        const size_t pw = 2 * QB_W;                                                            \
        size_t i = 0, peel = qb_stream_peel(s->out, NOUT, n);                                  \
        if (peel != (size_t)-1) {                                                              \
            if (peel) name##_one(s, 0, peel);                                                  \
            i = peel;                                                                          \
            if ((n - i) / pw) pairs(s, i, (n - i) / pw, 1);                                    \
            i += (n - i) / pw * pw;                                                            \
            v_sfence();                                                                        \
        } else if ((peel = qb_head_peel(s, NIN, NOUT, n)) != 0) {                              \
            name##_one(s, 0, peel);                                                            \
            i = peel;                                                                          \
        }                                                                                      \
        if ((n - i) / pw) pairs(s, i, (n - i) / pw, 0);                                        \
        i += (n - i) / pw * pw;                                                                \
        for (; i + QB_W <= n; i += QB_W) name##_one(s, i, QB_W);                               \
        if (i < n) name##_one(s, i, n - i);                                                    \
    }

/* All streams SoA (stride 1). */
#define QB_SOA_KERNEL(name, NIN, NOUT, body)                                                   \
    QB_SOA_ONE(name, NIN, NOUT, body)                                                          \
    /* two independent vectors an iteration: their dependency chains interleave, which the   \
     * kernels (latency-bound, not port-bound) turn into throughput */                       \
    QB_INLINE void name##_pairs(const qb_streams *s, size_t i, size_t m, int nt)               \
    {                                                                                          \
        for (size_t j = 0; j < m; j++, i += 2 * QB_W) {                                        \
            vf in[NIN], out[NOUT], in2[NIN], out2[NOUT];                                       \
            QB_LOAD2(s, i, NIN, in, in2);                                                      \
            body(in, out);                                                                     \
            body(in2, out2);                                                                   \
            QB_STORE2(s, i, NOUT, out, out2, nt)                                               \
        }                                                                                      \
    }                                                                                          \
    QB_SOA_LOOP(name, NIN, NOUT, name##_pairs)

/*
 * The same for a body split in two phases, coef(in, c) -> NC vectors, then apply(in, c, out),
 * with the inputs loaded again between them. The second phase needs the inputs again (the
 * slerps' q0 and q1), and holding 8 of them per vector across the first phase's long
 * polynomial chains, for two vectors, overflows the register file: the compiler then spills
 * and reloads them from the stack anyway. An L1 load is cheaper than a spill and its reload;
 * the empty asm with a memory clobber keeps the compiler from merging the loads.
 * QB_SOA_PHASES defines name_one, name_coef2, name_apply2 and name_pairs (the pipelined
 * loop); QB_SOA_KERNEL_2PHASE adds the kernel, QB_SOA_KERNEL_3PHASE a deeper pipeline.
 */
#define QB_SOA_PHASES(name, NIN, NOUT, NC, coef, apply)                                        \
    QB_INLINE void name##_both(const vf *in, vf *out)                                          \
    {                                                                                          \
        vf c[NC];                                                                              \
        coef(in, c);                                                                           \
        apply(in, c, out);                                                                     \
    }                                                                                          \
    QB_SOA_ONE(name, NIN, NOUT, name##_both)                                                   \
    /* phase one for the two vectors at i, into c */                                          \
    QB_INLINE void name##_coef2(const qb_streams *s, size_t i, vf *c)                          \
    {                                                                                          \
        vf in[NIN], in2[NIN];                                                                  \
        QB_LOAD2(s, i, NIN, in, in2);                                                          \
        coef(in, c);                                                                           \
        coef(in2, c + NC);                                                                     \
    }                                                                                          \
    /* phase two for the two vectors at i, from c, inputs loaded again */                     \
    QB_INLINE void name##_apply2(const qb_streams *s, size_t i, const vf *c, int nt)           \
    {                                                                                          \
        vf in[NIN], in2[NIN], out[NOUT], out2[NOUT];                                           \
        __asm__ volatile("" ::: "memory");                                                     \
        QB_LOAD2(s, i, NIN, in, in2);                                                          \
        apply(in, c, out);                                                                     \
        apply(in2, c + NC, out2);                                                              \
        QB_STORE2(s, i, NOUT, out, out2, nt)                                                   \
    }                                                                                          \
    /* Software-pipelined: phase one of the next pair runs beside phase two of the previous  \
     * one, so that the out-of-order core finds independent work next to each long chain.    \
     * Covers [i, i + 2 QB_W m) for the m pairs it is given. */                               \
    QB_INLINE void name##_pairs(const qb_streams *s, size_t i, size_t m, int nt)               \
    {                                                                                          \
        vf c[2 * NC], c2[2 * NC];                                                              \
        name##_coef2(s, i, c);                                                                 \
        for (size_t j = 1; j < m; j++) {                                                       \
            name##_coef2(s, i + 2 * QB_W * j, c2);                                             \
            name##_apply2(s, i + 2 * QB_W * (j - 1), c, nt);                                   \
            _Pragma("GCC unroll 16") for (int k = 0; k < 2 * NC; k++) c[k] = c2[k];            \
        }                                                                                      \
        name##_apply2(s, i + 2 * QB_W * (m - 1), c, nt);                                       \
    }

#define QB_SOA_KERNEL_2PHASE(name, NIN, NOUT, NC, coef, apply)                                  \
    QB_SOA_PHASES(name, NIN, NOUT, NC, coef, apply)                                             \
    QB_SOA_LOOP(name, NIN, NOUT, name##_pairs)

/*
 * Three phases, p1(in, S) -> NS vectors, p2(in, S, c) -> NC, apply(in, c, out), pipelined
 * three deep: an iteration runs p1 of pair j + 2, p2 of pair j + 1 and apply of pair j, so
 * three independent dependency chains sit side by side in the instruction stream (the slerp
 * HIGH chain is ~150 cycles long). Inputs are loaded again for each phase (see above).
 */
#define QB_SOA_PIPE3(name, NIN, NOUT, NS, NC, p1, p2, apply)                                     \
    QB_INLINE void name##_p12(const vf *in, vf *c)                                             \
    {                                                                                          \
        vf st[NS];                                                                             \
        p1(in, st);                                                                            \
        p2(in, st, c);                                                                         \
    }                                                                                          \
    QB_INLINE void name##_p1x2(const qb_streams *s, size_t i, vf *st)                          \
    {                                                                                          \
        vf in[NIN], in2[NIN];                                                                  \
        QB_LOAD2(s, i, NIN, in, in2);                                                          \
        p1(in, st);                                                                            \
        p1(in2, st + NS);                                                                      \
    }                                                                                          \
    QB_INLINE void name##_p2x2(const qb_streams *s, size_t i, const vf *st, vf *c)             \
    {                                                                                          \
        vf in[NIN], in2[NIN];                                                                  \
        __asm__ volatile("" ::: "memory");                                                     \
        QB_LOAD2(s, i, NIN, in, in2);                                                          \
        p2(in, st, c);                                                                         \
        p2(in2, st + NS, c + NC);                                                              \
    }                                                                                          \
    QB_SOA_PHASES(name, NIN, NOUT, NC, name##_p12, apply)                                       \
    QB_INLINE void name##_pairs3(const qb_streams *s, size_t i, size_t m, int nt)              \
    {                                                                                          \
        vf st[2 * NS], st2[2 * NS], c[2 * NC], c2[2 * NC];                                     \
        const size_t pw = 2 * QB_W;                                                            \
        if (m < 2) {                                                                           \
            name##_pairs(s, i, m, nt);                                                         \
            return;                                                                            \
        }                                                                                      \
        name##_p1x2(s, i, st);                                                                 \
        name##_p2x2(s, i, st, c);                                                              \
        name##_p1x2(s, i + pw, st);                                                            \
        for (size_t j = 2; j < m; j++) {                                                       \
            name##_p1x2(s, i + pw * j, st2);                                                   \
            name##_p2x2(s, i + pw * (j - 1), st, c2);                                          \
            name##_apply2(s, i + pw * (j - 2), c, nt);                                         \
            _Pragma("GCC unroll 32") for (int k = 0; k < 2 * NS; k++) st[k] = st2[k];          \
            _Pragma("GCC unroll 32") for (int k = 0; k < 2 * NC; k++) c[k] = c2[k];            \
        }                                                                                      \
        name##_p2x2(s, i + pw * (m - 1), st, c2);                                              \
        name##_apply2(s, i + pw * (m - 2), c, nt);                                             \
        name##_apply2(s, i + pw * (m - 1), c2, nt);                                            \
    }
#define QB_SOA_KERNEL_3PHASE(name, NIN, NOUT, NS, NC, p1, p2, apply)                             \
    QB_SOA_PIPE3(name, NIN, NOUT, NS, NC, p1, p2, apply)                                         \
    QB_SOA_LOOP(name, NIN, NOUT, name##_pairs3)

/*
 * Three bodies behind one kernel: kind(s, i) sorts each pair of vectors at i into 1 (every
 * lane takes the short two-phase body A: NCA coefficients, coefa, applya), 2 (the two-phase
 * body B: NCB, coefb, applyb) or 0 (the general three-phase one), and runs of one kind take
 * their body. The general body, and B, must give a lane the result the narrower bodies give it
 * (they select lane by lane), so the split changes the speed only, never a result; the single
 * vectors and the masked tail take the general body.
 */
#define QB_SOA_KERNEL_SPLIT(name, NIN, NOUT, kind, NCA, coefa, applya, NCB, coefb, applyb, NS, NC, p1, p2, \
                            apply)                                                             \
    QB_SOA_PHASES(name##_a, NIN, NOUT, NCA, coefa, applya)                                     \
    QB_SOA_PHASES(name##_b, NIN, NOUT, NCB, coefb, applyb)                                     \
    QB_SOA_PIPE3(name, NIN, NOUT, NS, NC, p1, p2, apply)                                         \
    QB_INLINE void name##_split(const qb_streams *s, size_t i, size_t m, int nt)               \
    {                                                                                          \
        const size_t pw = 2 * QB_W;                                                            \
        (void)name##_a_one, (void)name##_b_one; /* single vectors take the general body */    \
        for (size_t j = 0; j < m;) {                                                           \
            int k0 = kind(s, i + pw * j);                                                      \
            size_t k = j + 1;                                                                  \
            while (k < m && kind(s, i + pw * k) == k0) k++;                                    \
            if (k0 == 1) name##_a_pairs(s, i + pw * j, k - j, nt);                             \
            else if (k0 == 2) name##_b_pairs(s, i + pw * j, k - j, nt);                        \
            else name##_pairs3(s, i + pw * j, k - j, nt);                                      \
            j = k;                                                                             \
        }                                                                                      \
    }                                                                                          \
    QB_SOA_LOOP(name, NIN, NOUT, name##_split)

/* AoS interpolation: q0 (stride 4), q1 (stride 4), t (stride 1) -> out (stride 4); blocks of
 * QB_W elements are transposed in registers (vec_*.h), two blocks an iteration. */
#define QB_AOS_QQT_KERNEL(name, body)                                                          \
    QB_INLINE void name##_load(const qb_streams *s, size_t i, size_t m, vf *in)                \
    {                                                                                          \
        v_load_aos4(s->in[0] + 4 * i, m, &in[0], &in[1], &in[2], &in[3]);                      \
        v_load_aos4(s->in[1] + 4 * i, m, &in[4], &in[5], &in[6], &in[7]);                      \
        in[8] = m == QB_W ? v_load(s->in[2] + i) : v_load_n(s->in[2] + i, m);                  \
    }                                                                                          \
    void QB_FN(name)(const qb_streams *s, size_t n)                                            \
    {                                                                                          \
        size_t i = 0;                                                                          \
        for (; i + 2 * QB_W <= n; i += 2 * QB_W) {                                             \
            vf in[9], out[4], in2[9], out2[4];                                                 \
            name##_load(s, i, QB_W, in);                                                       \
            name##_load(s, i + QB_W, QB_W, in2);                                               \
            body(in, out);                                                                     \
            body(in2, out2);                                                                   \
            v_store_aos4(s->out[0] + 4 * i, QB_W, out[0], out[1], out[2], out[3]);             \
            v_store_aos4(s->out[0] + 4 * (i + QB_W), QB_W, out2[0], out2[1], out2[2], out2[3]); \
        }                                                                                      \
        for (; i < n; i += QB_W) {                                                             \
            size_t m = n - i < QB_W ? n - i : QB_W;                                            \
            vf in[9], out[4];                                                                  \
            name##_load(s, i, m, in);                                                          \
            body(in, out);                                                                     \
            v_store_aos4(s->out[0] + 4 * i, m, out[0], out[1], out[2], out[3]);                \
        }                                                                                      \
    }

/* AoS rotation: q (stride 4), p (stride 3) -> out (stride 3). */
#define QB_AOS_QP_KERNEL(name, body)                                                           \
    QB_INLINE void name##_load(const qb_streams *s, size_t i, size_t m, vf *in)                \
    {                                                                                          \
        v_load_aos4(s->in[0] + 4 * i, m, &in[0], &in[1], &in[2], &in[3]);                      \
        v_load_aos3(s->in[1] + 3 * i, m, &in[4], &in[5], &in[6]);                              \
    }                                                                                          \
    void QB_FN(name)(const qb_streams *s, size_t n)                                            \
    {                                                                                          \
        size_t i = 0;                                                                          \
        for (; i + 2 * QB_W <= n; i += 2 * QB_W) {                                             \
            vf in[7], out[3], in2[7], out2[3];                                                 \
            name##_load(s, i, QB_W, in);                                                       \
            name##_load(s, i + QB_W, QB_W, in2);                                               \
            body(in, out);                                                                     \
            body(in2, out2);                                                                   \
            v_store_aos3(s->out[0] + 3 * i, QB_W, out[0], out[1], out[2]);                     \
            v_store_aos3(s->out[0] + 3 * (i + QB_W), QB_W, out2[0], out2[1], out2[2]);         \
        }                                                                                      \
        for (; i < n; i += QB_W) {                                                             \
            size_t m = n - i < QB_W ? n - i : QB_W;                                            \
            vf in[7], out[3];                                                                  \
            name##_load(s, i, m, in);                                                          \
            body(in, out);                                                                     \
            v_store_aos3(s->out[0] + 3 * i, m, out[0], out[1], out[2]);                        \
        }                                                                                      \
    }

#endif /* QBATCH_MAP_H */
