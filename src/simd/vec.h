/*
 * The thin vector layer the SIMD kernels are written against. Each kernel source in this
 * folder is compiled once per ISA, with that ISA's flags and QB_ISA_<NAME> defined (see
 * src/meson.build); this header picks the matching layer and names the kernels after it.
 *
 * The contract: every layer (vec_<isa>.h) provides the following, vf being a float vector of
 * QB_W lanes and vm a lane mask, and begins with an #error guard for its compiler flags.
 *   QB_W QB_INLINE vf vm
 *   v_set1 v_load v_store v_load_n v_store_n (masked tail: lanes [0, n) only, n < QB_W)
 *   v_stream v_sfence (non-temporal stores to aligned p, and their fence)
 *   v_add v_sub v_mul v_div v_fma (ab+c) v_fms (ab-c) v_fnma (c-ab) v_sqrt v_rsqrt
 *   v_min v_max v_round v_floor v_and v_xor v_signmask
 *   v_lt v_gt v_eq v_mand v_mor v_mnot v_sel (m ? a : b) v_mask_bits (lane l's verdict at bit l)
 *   v_all v_any (every lane's verdict true, some lane's: block-uniform branches)
 *   v_quadrant (turn (cos, sin) by k quarter turns, k integer-valued)
 *   v_gather_n (lanes [0, n) from base[idx], idx integer-valued floats; the rest 0)
 *   v_load_aos4 v_store_aos4 v_load_aos3 v_store_aos3 (interleaved <-> SoA, n <= QB_W)
 *   v_rec_map v_rec_offsets_v v_blend_records (per-lane records: skinning palettes and clip
 *   keys, found by clamped index and summed lane by lane; v_rec_offsets below and records.h
 *   are the shared parts)
 * and may provide its own versions of these, which vec_common.h and this header otherwise
 * supply (each behind a QB_LAYER_<NAME> define):
 *   v_dot4_accurate (a four-term dot product within ~0.5 ulp: Dot2 with FMA, or in double)
 *   v_load_fields v_store_xyz (up to 4 consecutive floats a lane at a byte stride: fields of
 *   interleaved vertices, nothing else read or written), v_store_xyz2 (two such triples side
 *   by side: a vertex's position and normal, 6 floats), v_load_aos6 v_store_aos6 (QB_W such
 *   records packed at 24 bytes, whole blocks)
 *   v_norm2_aos4 (the squared norms of QB_W interleaved quaternions, lanes in any order)
 * To add an ISA: write vec_<isa>.h with these, add a branch below, a line to the ISA dict in
 * src/meson.build, a row in src/dispatch.c's backend table and a backend enum value (docs/hacking.md,
 * "Adding a CPU backend").
 */
#ifndef QBATCH_VEC_H
#define QBATCH_VEC_H

#if defined(QB_ISA_AVX512)
#include "vec_avx512.h"
#define QB_FN(name) qb_##name##_avx512
#define QB_TABLE qb_table_avx512
#define QB_ANIM_TABLE qb_anim_table_avx512
#elif defined(QB_ISA_AVX2)
#include "vec_avx2.h"
#define QB_FN(name) qb_##name##_avx2
#define QB_TABLE qb_table_avx2
#define QB_ANIM_TABLE qb_anim_table_avx2
#elif defined(QB_ISA_SSE41)
#include "vec_sse41.h"
#define QB_FN(name) qb_##name##_sse41
#define QB_TABLE qb_table_sse41
#define QB_ANIM_TABLE qb_anim_table_sse41
#else
#error "compile src/simd/ with one of QB_ISA_AVX512, QB_ISA_AVX2, QB_ISA_SSE41 (src/meson.build)"
#endif

/* loops over components: unrolled, so arrays of vectors stay in registers */
#define QB_UNROLL _Pragma("GCC unroll 16")

#include "vec_common.h"

/* Element-by-element forms of the strided field loads and stores, for layers without masked
 * loads or stores of their own (SSE4.1 has neither, AVX2 no cheap masked store): lane l < m
 * reads or writes the floats at (char *)p + l * stride, nothing else; lanes >= m load 0. */
#ifndef QB_LAYER_LOAD_FIELDS
QB_INLINE void v_load_fields(const float *p, size_t stride, size_t m, int nf, vf *out)
{
    float b[4][QB_W] = {{0}};
    for (size_t l = 0; l < m; l++) {
        const float *q = (const float *)((const char *)p + l * stride);
        for (int f = 0; f < nf; f++) b[f][l] = q[f];
    }
    for (int f = 0; f < nf; f++) out[f] = v_load(b[f]);
}
#endif
#ifndef QB_LAYER_STORE_XYZ
QB_INLINE void v_store_xyz(float *p, size_t stride, size_t m, vf x, vf y, vf z)
{
    float b[3][QB_W];
    v_store(b[0], x), v_store(b[1], y), v_store(b[2], z);
    for (size_t l = 0; l < m; l++) {
        float *q = (float *)((char *)p + l * stride);
        q[0] = b[0][l], q[1] = b[1][l], q[2] = b[2][l];
    }
}
#endif

/* Two triples side by side: lane l < m writes a[0..5] to the six floats at (char *)p + l *
 * stride and nothing else (a position and the normal after it); here two 3-field stores. */
#ifndef QB_LAYER_STORE_XYZ2
QB_INLINE void v_store_xyz2(float *p, size_t stride, size_t m, const vf *a)
{
    v_store_xyz(p, stride, m, a[0], a[1], a[2]);
    v_store_xyz(p + 3, stride, m, a[3], a[4], a[5]);
}
#endif

/* QB_W packed 6-float records (a vertex's position and normal, 24 bytes each) <-> 6
 * registers, whole blocks only; here as two field loads and the 6-float store */
#ifndef QB_LAYER_LOAD_AOS6
QB_INLINE void v_load_aos6(const float *p, vf *o)
{
    v_load_fields(p, 6 * sizeof(float), QB_W, 4, o);
    v_load_fields(p + 4, 6 * sizeof(float), QB_W, 2, o + 4);
}
#endif
#ifndef QB_LAYER_STORE_AOS6
QB_INLINE void v_store_aos6(float *p, const vf *a) { v_store_xyz2(p, 6 * sizeof(float), QB_W, a); }
#endif

/* |q|^2 of QB_W interleaved quaternions, in a lane order of the layer's choosing (the input
 * screens ask only whether any is out of bounds): here deinterleaved, lanes in order. */
#ifndef QB_LAYER_NORM2_AOS4
QB_INLINE vf v_norm2_aos4(const float *p)
{
    vf x, y, z, w;
    v_load_aos4(p, QB_W, &x, &y, &z, &w);
    return v_fma(x, x, v_fma(y, y, v_fma(z, z, v_mul(w, w))));
}
#endif

/* The offsets, in floats, of the records v_blend_records sums: off[l K + k] =
 * rstride min(idx[l istride + k], maxj) for lanes l < n, influences k < K, clamped so that no
 * index reads outside the records; packed indices through the layer's v_rec_map, strided
 * ones (fields of interleaved vertices) element by element (records.h). */
QB_INLINE void v_rec_offsets(const void *idx, size_t istride, int idx32, unsigned maxj, int K, size_t rstride,
                             size_t n, uint32_t *off)
{
    if (istride == (size_t)K) v_rec_map(idx, idx32, maxj, rstride, n * (size_t)K, off);
    else qb_rec_offsets_scalar(idx, istride, idx32, maxj, K, rstride, n, off);
}

#endif /* QBATCH_VEC_H */
