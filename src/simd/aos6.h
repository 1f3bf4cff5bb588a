/*
 * The shuffle network of packed 6-float records (a vertex's position and normal, 24 bytes),
 * written once over a vector layer's in-lane shuffles and included by each vec_<isa>.h:
 * within each 128-bit lane, 4 records are 6 quads q0..q5 (record r's float f in quad
 * (6 r + f) / 4). To SoA: one shufps pairs two records' floats f, f + 1, a second gathers
 * float f of all four (12 shuffles); back: unpacks pair fields f, f + 1 of two records, shufps
 * rebuild the quads (12). T the register type, SHUF/LO/HI the layer's shufps/unpacklo/unpackhi.
 */
#ifndef QBATCH_SIMD_AOS6_H
#define QBATCH_SIMD_AOS6_H

#define QB_AOS6_TO_SOA(T, SHUF, q, o)                                                              \
    do {                                                                                           \
        const T a_ = SHUF((q)[0], (q)[1], 0xE4), b_ = SHUF((q)[3], (q)[4], 0xE4); /* floats 0, 1 */ \
        const T c_ = SHUF((q)[0], (q)[2], 0x4E), d_ = SHUF((q)[3], (q)[5], 0x4E); /* 2, 3 */       \
        const T e_ = SHUF((q)[1], (q)[2], 0xE4), f_ = SHUF((q)[4], (q)[5], 0xE4); /* 4, 5 */       \
        (o)[0] = SHUF(a_, b_, 0x88), (o)[1] = SHUF(a_, b_, 0xDD);                                  \
        (o)[2] = SHUF(c_, d_, 0x88), (o)[3] = SHUF(c_, d_, 0xDD);                                  \
        (o)[4] = SHUF(e_, f_, 0x88), (o)[5] = SHUF(e_, f_, 0xDD);                                  \
    } while (0)

#define QB_SOA_TO_AOS6(T, SHUF, LO, HI, a, q)                                                      \
    do {                                                                                           \
        const T l01_ = LO((a)[0], (a)[1]), h01_ = HI((a)[0], (a)[1]);                              \
        const T l23_ = LO((a)[2], (a)[3]), h23_ = HI((a)[2], (a)[3]);                              \
        const T l45_ = LO((a)[4], (a)[5]), h45_ = HI((a)[4], (a)[5]);                              \
        (q)[0] = SHUF(l01_, l23_, 0x44), (q)[1] = SHUF(l45_, l01_, 0xE4);                          \
        (q)[2] = SHUF(l23_, l45_, 0xEE), (q)[3] = SHUF(h01_, h23_, 0x44);                          \
        (q)[4] = SHUF(h45_, h01_, 0xE4), (q)[5] = SHUF(h23_, h45_, 0xEE);                          \
    } while (0)

#endif /* QBATCH_SIMD_AOS6_H */
