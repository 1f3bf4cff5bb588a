/* Vector layer, AVX2 + FMA: 8 float lanes, masks as all-ones lanes. */
#ifndef QBATCH_VEC_AVX2_H
#define QBATCH_VEC_AVX2_H

#if !(defined(__AVX2__) && defined(__FMA__))
#error "vec_avx2.h needs -mavx2 -mfma (src/meson.build passes them to its ISA's build)"
#endif

#include <immintrin.h>
#include <stddef.h>
#include <stdint.h>

#include "aos6.h"
#include "records.h"

#define QB_W 8
typedef __m256 vf;
typedef __m256 vm;

#define QB_INLINE static inline __attribute__((always_inline))

QB_INLINE vf v_set1(float a) { return _mm256_set1_ps(a); }
QB_INLINE vf v_load(const float *p) { return _mm256_loadu_ps(p); }
QB_INLINE void v_store(float *p, vf a) { _mm256_storeu_ps(p, a); }
/* lane mask for the first n lanes: vmaskmovps never touches memory of masked-out lanes */
QB_INLINE __m256i v_lanes_(size_t n)
{
    return _mm256_cmpgt_epi32(_mm256_set1_epi32((int)n), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}
QB_INLINE vf v_load_n(const float *p, size_t n) { return _mm256_maskload_ps(p, v_lanes_(n)); }
QB_INLINE void v_store_n(float *p, vf a, size_t n) { _mm256_maskstore_ps(p, v_lanes_(n), a); }

/* non-temporal store (p aligned to the vector) and the fence that orders them */
QB_INLINE void v_stream(float *p, vf a) { _mm256_stream_ps(p, a); }
QB_INLINE void v_sfence(void) { _mm_sfence(); }

QB_INLINE vf v_add(vf a, vf b) { return _mm256_add_ps(a, b); }
QB_INLINE vf v_sub(vf a, vf b) { return _mm256_sub_ps(a, b); }
QB_INLINE vf v_mul(vf a, vf b) { return _mm256_mul_ps(a, b); }
QB_INLINE vf v_div(vf a, vf b) { return _mm256_div_ps(a, b); }
QB_INLINE vf v_fma(vf a, vf b, vf c) { return _mm256_fmadd_ps(a, b, c); }
QB_INLINE vf v_fms(vf a, vf b, vf c) { return _mm256_fmsub_ps(a, b, c); }
QB_INLINE vf v_fnma(vf a, vf b, vf c) { return _mm256_fnmadd_ps(a, b, c); }
QB_INLINE vf v_sqrt(vf a) { return _mm256_sqrt_ps(a); }
QB_INLINE vf v_min(vf a, vf b) { return _mm256_min_ps(a, b); }
QB_INLINE vf v_max(vf a, vf b) { return _mm256_max_ps(a, b); }
QB_INLINE vf v_round(vf a) { return _mm256_round_ps(a, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC); }
QB_INLINE vf v_and(vf a, vf b) { return _mm256_and_ps(a, b); }
QB_INLINE vf v_xor(vf a, vf b) { return _mm256_xor_ps(a, b); }
QB_INLINE vf v_signmask(void) { return _mm256_castsi256_ps(_mm256_set1_epi32((int)0x80000000u)); }

/* 1/sqrt(a) to about 1 ulp from the 12-bit estimate and two Newton steps,
 * y' = y + y (1 - a y^2) / 2: a few multiplies and adds instead of sqrt and divide (on Zen 5 a
 * ymm sqrt occupies its unit 5 cycles, as long as the 9 operations here take on the FMAs). */
QB_INLINE vf v_rsqrt(vf a)
{
    vf y = _mm256_rsqrt_ps(a), h = v_set1(0.5f), one = v_set1(1.0f);
    y = v_fma(v_mul(y, h), v_fnma(v_mul(a, y), y, one), y);
    return v_fma(v_mul(y, h), v_fnma(v_mul(a, y), y, one), y);
}

/* (c, s) <- (cos, sin)(psi + k pi/2) from c = cos psi, s = sin psi, k integer-valued: an odd k
 * swaps them; cos is negated for k = 1, 2 (mod 4), sin for k = 2, 3 (mod 4). */
QB_INLINE void v_quadrant(vf k, vf *c, vf *s)
{
    __m256i ki = _mm256_cvtps_epi32(k), one = _mm256_set1_epi32(1);
    vf odd = _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_and_si256(ki, one), one));
    vf negc = _mm256_castsi256_ps(_mm256_slli_epi32(_mm256_add_epi32(ki, one), 30));
    vf negs = _mm256_castsi256_ps(_mm256_slli_epi32(ki, 30));
    vf c1 = _mm256_blendv_ps(*c, *s, odd), s1 = _mm256_blendv_ps(*s, *c, odd);
    *c = _mm256_xor_ps(c1, _mm256_and_ps(negc, v_signmask())); /* bit 1 of k+1 -> sign bit */
    *s = _mm256_xor_ps(s1, _mm256_and_ps(negs, v_signmask()));
}

QB_INLINE vm v_lt(vf a, vf b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
QB_INLINE vm v_gt(vf a, vf b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
QB_INLINE vm v_eq(vf a, vf b) { return _mm256_cmp_ps(a, b, _CMP_EQ_OQ); }
QB_INLINE vm v_mand(vm a, vm b) { return _mm256_and_ps(a, b); }
QB_INLINE vm v_mor(vm a, vm b) { return _mm256_or_ps(a, b); }
QB_INLINE vm v_mnot(vm a) { return _mm256_xor_ps(a, _mm256_castsi256_ps(_mm256_set1_epi32(-1))); }
QB_INLINE vf v_sel(vm m, vf a, vf b) { return _mm256_blendv_ps(b, a, m); }

/* partial loads for the AoS helpers: k floats of register j of an AoS block */
QB_INLINE vf v_load_k_(const float *p, size_t k) { return k >= QB_W ? v_load(p) : v_load_n(p, k); }
QB_INLINE void v_store_k_(float *p, vf a, size_t k)
{
    if (k >= QB_W) v_store(p, a);
    else if (k) v_store_n(p, a, k);
}
#define QB_AOS_K_(n, s, j) ((n) * (s) > (size_t)(j) * QB_W ? (n) * (s) - (size_t)(j) * QB_W : 0)

/* Deinterleave n <= 8 quaternions: 128-bit halves regrouped so a 4x4 transpose per half
 * yields elements in order. */
QB_INLINE void v_load_aos4(const float *p, size_t n, vf *x, vf *y, vf *z, vf *w)
{
    vf l0 = v_load_k_(p, QB_AOS_K_(n, 4, 0)), l1 = v_load_k_(p + 8, QB_AOS_K_(n, 4, 1));
    vf l2 = v_load_k_(p + 16, QB_AOS_K_(n, 4, 2)), l3 = v_load_k_(p + 24, QB_AOS_K_(n, 4, 3));
    vf r0 = _mm256_permute2f128_ps(l0, l2, 0x20), r1 = _mm256_permute2f128_ps(l0, l2, 0x31);
    vf r2 = _mm256_permute2f128_ps(l1, l3, 0x20), r3 = _mm256_permute2f128_ps(l1, l3, 0x31);
    vf t0 = _mm256_unpacklo_ps(r0, r1), t1 = _mm256_unpackhi_ps(r0, r1);
    vf t2 = _mm256_unpacklo_ps(r2, r3), t3 = _mm256_unpackhi_ps(r2, r3);
    *x = _mm256_shuffle_ps(t0, t2, 0x44);
    *y = _mm256_shuffle_ps(t0, t2, 0xEE);
    *z = _mm256_shuffle_ps(t1, t3, 0x44);
    *w = _mm256_shuffle_ps(t1, t3, 0xEE);
}

QB_INLINE void v_store_aos4(float *p, size_t n, vf x, vf y, vf z, vf w)
{
    vf t0 = _mm256_unpacklo_ps(x, y), t1 = _mm256_unpackhi_ps(x, y);
    vf t2 = _mm256_unpacklo_ps(z, w), t3 = _mm256_unpackhi_ps(z, w);
    vf r0 = _mm256_shuffle_ps(t0, t2, 0x44), r1 = _mm256_shuffle_ps(t0, t2, 0xEE);
    vf r2 = _mm256_shuffle_ps(t1, t3, 0x44), r3 = _mm256_shuffle_ps(t1, t3, 0xEE);
    v_store_k_(p, _mm256_permute2f128_ps(r0, r1, 0x20), QB_AOS_K_(n, 4, 0));
    v_store_k_(p + 8, _mm256_permute2f128_ps(r2, r3, 0x20), QB_AOS_K_(n, 4, 1));
    v_store_k_(p + 16, _mm256_permute2f128_ps(r0, r1, 0x31), QB_AOS_K_(n, 4, 2));
    v_store_k_(p + 24, _mm256_permute2f128_ps(r2, r3, 0x31), QB_AOS_K_(n, 4, 3));
}

/* |q|^2 of 8 interleaved quaternions by horizontal adds within each 128-bit half, no
 * deinterleaving: lanes (0, 2, 4, 6, 1, 3, 5, 7). */
#define QB_LAYER_NORM2_AOS4
QB_INLINE vf v_norm2_aos4(const float *p)
{
    vf a = v_load(p), b = v_load(p + 8), c = v_load(p + 16), d = v_load(p + 24);
    vf ab = _mm256_hadd_ps(v_mul(a, a), v_mul(b, b)), cd = _mm256_hadd_ps(v_mul(c, c), v_mul(d, d));
    return _mm256_hadd_ps(ab, cd);
}

/* Deinterleave n <= 8 points. Component c of point e sits at float 3e + c: the lanes each
 * register holds of one component are disjoint, so two blends collect a component and one
 * lane permutation (an involution) puts it in order. */
QB_INLINE void v_load_aos3(const float *p, size_t n, vf *x, vf *y, vf *z)
{
    vf l0 = v_load_k_(p, QB_AOS_K_(n, 3, 0)), l1 = v_load_k_(p + 8, QB_AOS_K_(n, 3, 1));
    vf l2 = v_load_k_(p + 16, QB_AOS_K_(n, 3, 2));
    vf bx = _mm256_blend_ps(_mm256_blend_ps(l0, l1, 0x92), l2, 0x24);
    vf by = _mm256_blend_ps(_mm256_blend_ps(l0, l1, 0x24), l2, 0x49);
    vf bz = _mm256_blend_ps(_mm256_blend_ps(l0, l1, 0x49), l2, 0x92);
    *x = _mm256_permutevar8x32_ps(bx, _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5));
    *y = _mm256_permutevar8x32_ps(by, _mm256_setr_epi32(1, 4, 7, 2, 5, 0, 3, 6));
    *z = _mm256_permutevar8x32_ps(bz, _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7));
}

QB_INLINE void v_store_aos3(float *p, size_t n, vf x, vf y, vf z)
{
    vf bx = _mm256_permutevar8x32_ps(x, _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5));
    vf by = _mm256_permutevar8x32_ps(y, _mm256_setr_epi32(5, 0, 3, 6, 1, 4, 7, 2));
    vf bz = _mm256_permutevar8x32_ps(z, _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7));
    v_store_k_(p, _mm256_blend_ps(_mm256_blend_ps(bx, by, 0x92), bz, 0x24), QB_AOS_K_(n, 3, 0));
    v_store_k_(p + 8, _mm256_blend_ps(_mm256_blend_ps(bx, by, 0x24), bz, 0x49), QB_AOS_K_(n, 3, 1));
    v_store_k_(p + 16, _mm256_blend_ps(_mm256_blend_ps(bx, by, 0x49), bz, 0x92), QB_AOS_K_(n, 3, 2));
}

/* ---- additions for the animation kernels (src/simd/anim/sample.c, skin_lbs.c, skin_dqs.c) ---- */
/* floor, lane by lane */
QB_INLINE vf v_floor(vf a) { return _mm256_floor_ps(a); }
/* bit l set where lane l of m is true */
QB_INLINE unsigned v_mask_bits(vm m) { return (unsigned)_mm256_movemask_ps(m); }
QB_INLINE int v_all(vm m) { return _mm256_movemask_ps(m) == 0xff; }
QB_INLINE int v_any(vm m) { return _mm256_movemask_ps(m) != 0; }
/* Lanes [0, n) are base[idx[l]] (idx: exact non-negative integers as floats, < 2^24), the
 * rest 0; n <= QB_W. vgatherdps with a lane mask: masked lanes read nothing. */
QB_INLINE vf v_gather_n(const float *base, vf idx, size_t n)
{
    __m256i i = _mm256_cvttps_epi32(idx);
    if (n >= QB_W) return _mm256_i32gather_ps(base, i, 4);
    return _mm256_mask_i32gather_ps(_mm256_setzero_ps(), base, i, _mm256_castsi256_ps(v_lanes_(n)), 4);
}

/* off[i] = rstride min(idx[i], maxj), i < len, 8 at a time (the AVX-512 layer says why) */
QB_INLINE void v_rec_map(const void *idx, int idx32, unsigned maxj, size_t rstride, size_t len, uint32_t *off)
{
    const __m256i mx = _mm256_set1_epi32((int)maxj), sc = _mm256_set1_epi32((int)rstride);
    size_t i = 0;
    for (; i + 8 <= len; i += 8) {
        __m256i v = idx32 ? _mm256_loadu_si256((const __m256i *)((const uint32_t *)idx + i))
                          : _mm256_cvtepu16_epi32(_mm_loadu_si128((const __m128i *)((const uint16_t *)idx + i)));
        _mm256_storeu_si256((__m256i *)(off + i), _mm256_mullo_epi32(_mm256_min_epu32(v, mx), sc));
    }
    qb_rec_map_scalar(idx, idx32, maxj, rstride, i, len, off);
}

/* off[l] = rstride min(idx[l], maxj), l < 8, from float indices (exact integers; NaN and
 * negative lanes clamp to maxj): a block's record offsets (clip keys) */
QB_INLINE void v_rec_offsets_v(vf idx, unsigned maxj, size_t rstride, uint32_t *off)
{
    _mm256_storeu_si256((__m256i *)off, _mm256_mullo_epi32(_mm256_min_epu32(_mm256_cvttps_epi32(idx), _mm256_set1_epi32((int)maxj)), _mm256_set1_epi32((int)rstride)));
}

/* Weighted sums of per-lane records (skinning palettes): for lanes l < m,
 *     out[e][l] = sum_{k < K} w[l wstride + k] base[off[l ostride + k] + e],   e < R (8 or 12),
 * (off from v_rec_offsets, weights straight from the vertex stream, strides in elements),
 * lanes >= m are 0; w == NULL: unweighted, the records themselves (no multiply-add by 1).
 * Each lane's record is blended in registers first (floats 0..7 in a ymm, 8..11 in an xmm),
 * then transposed into lane order once (8x8 and 4x8), instead of gathering every entry.
 * Reads base[off + e], e < R, only. */
QB_INLINE void v_blend_records(const float *base, const uint32_t *off, size_t ostride, const float *w, size_t wstride,
                               int K, int R, size_t m, vf *out)
{
    __m256 lo[8];
    __m128 hi[8];
    _Pragma("GCC unroll 8") for (int l = 0; l < 8; l++) {
        lo[l] = _mm256_setzero_ps(), hi[l] = _mm_setzero_ps();
        if ((size_t)l >= m) continue;
        for (int k = 0; k < K; k++) {
            const float *p = base + off[(size_t)l * ostride + (size_t)k];
            const __m256 x = _mm256_loadu_ps(p);
            /* one broadcast load serves both halves of the record (the load ports bound this loop) */
            const __m256 wk = w ? _mm256_broadcast_ss(&w[l * wstride + (size_t)k]) : _mm256_setzero_ps();
            lo[l] = w ? _mm256_fmadd_ps(wk, x, lo[l]) : k ? _mm256_add_ps(lo[l], x) : x;
            if (R > 8) {
                const __m128 y = _mm_loadu_ps(p + 8);
                hi[l] = w ? _mm_fmadd_ps(_mm256_castps256_ps128(wk), y, hi[l]) : k ? _mm_add_ps(hi[l], y) : y;
            }
        }
    }
    /* 8x8: lanes (rows) x entries 0..7 */
    __m256 t[8], u[8];
    for (int i = 0; i < 8; i += 2) t[i] = _mm256_unpacklo_ps(lo[i], lo[i + 1]), t[i + 1] = _mm256_unpackhi_ps(lo[i], lo[i + 1]);
    for (int i = 0; i < 8; i += 4) {
        u[i] = _mm256_shuffle_ps(t[i], t[i + 2], 0x44), u[i + 1] = _mm256_shuffle_ps(t[i], t[i + 2], 0xEE);
        u[i + 2] = _mm256_shuffle_ps(t[i + 1], t[i + 3], 0x44), u[i + 3] = _mm256_shuffle_ps(t[i + 1], t[i + 3], 0xEE);
    }
    /* u[j] (rows 0..3) and u[4 + j] (rows 4..7): 128-bit block c holds entry 4c + j */
    for (int j = 0; j < 4; j++) {
        out[j] = _mm256_permute2f128_ps(u[j], u[4 + j], 0x20);
        out[4 + j] = _mm256_permute2f128_ps(u[j], u[4 + j], 0x31);
    }
    if (R > 8) {
        __m256 y[4];
        for (int i = 0; i < 4; i++) y[i] = _mm256_insertf128_ps(_mm256_castps128_ps256(hi[i]), hi[i + 4], 1);
        __m256 a0 = _mm256_unpacklo_ps(y[0], y[1]), a1 = _mm256_unpackhi_ps(y[0], y[1]);
        __m256 a2 = _mm256_unpacklo_ps(y[2], y[3]), a3 = _mm256_unpackhi_ps(y[2], y[3]);
        out[8] = _mm256_shuffle_ps(a0, a2, 0x44), out[9] = _mm256_shuffle_ps(a0, a2, 0xEE);
        out[10] = _mm256_shuffle_ps(a1, a3, 0x44), out[11] = _mm256_shuffle_ps(a1, a3, 0xEE);
    }
}

/* Strided fields (interleaved vertices): out[f][l] = ((const float *)((const char *)p + l *
 * stride))[f] for f < nf <= 4 and lanes l < m; lanes >= m are 0 and read nothing. A lane
 * whose next lane follows at 16 bytes or more reads 16 bytes (the rest of its own record, not
 * past the next one's start), the last lane a masked load of its nf floats alone (nothing past
 * them is touched); lanes g and g + 4 in one register, a 4x4 transpose within the 128-bit
 * halves (the AVX-512 layer says more). */
#define QB_LAYER_LOAD_FIELDS
QB_INLINE void v_load_fields(const float *p, size_t stride, size_t m, int nf, vf *out)
{
    const __m128i fm = _mm_cmpgt_epi32(_mm_set1_epi32(nf), _mm_setr_epi32(0, 1, 2, 3));
    __m256 r[4];
    _Pragma("GCC unroll 4") for (int g = 0; g < 4; g++) {
        __m128 q[2];
        _Pragma("GCC unroll 2") for (int b = 0; b < 2; b++) {
            const size_t l = (size_t)(4 * b + g);
            const float *a = (const float *)((const char *)p + l * stride);
            q[b] = l + 1 < m && stride >= 16 ? _mm_loadu_ps(a) : l < m ? _mm_maskload_ps(a, fm) : _mm_setzero_ps();
        }
        r[g] = _mm256_insertf128_ps(_mm256_castps128_ps256(q[0]), q[1], 1);
    }
    __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
    __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
    out[0] = _mm256_castpd_ps(_mm256_unpacklo_pd(_mm256_castps_pd(t0), _mm256_castps_pd(t2)));
    if (nf > 1) out[1] = _mm256_castpd_ps(_mm256_unpackhi_pd(_mm256_castps_pd(t0), _mm256_castps_pd(t2)));
    if (nf > 2) out[2] = _mm256_castpd_ps(_mm256_unpacklo_pd(_mm256_castps_pd(t1), _mm256_castps_pd(t3)));
    if (nf > 3) out[3] = _mm256_castpd_ps(_mm256_unpackhi_pd(_mm256_castps_pd(t1), _mm256_castps_pd(t3)));
}

/* The inverse of a 3-field load: lane l < m writes its x, y, z to the three floats at
 * (char *)p + l * stride and nothing else (AVX2's masked stores are slow on Zen): a 4x4
 * transpose within the 128-bit halves gives lane l's (x, y, z, z) in one xmm, stored as an
 * 8-byte and a 4-byte store. */
#define QB_LAYER_STORE_XYZ
QB_INLINE void v_store_xyz(float *p, size_t stride, size_t m, vf x, vf y, vf z)
{
    const __m256 t0 = _mm256_unpacklo_ps(x, y), t1 = _mm256_unpackhi_ps(x, y); /* x0 y0 x1 y1, x2 y2 x3 y3 */
    const __m256 t2 = _mm256_unpacklo_ps(z, z), t3 = _mm256_unpackhi_ps(z, z); /* z0 z0 z1 z1, z2 z2 z3 z3 */
    const __m256 r[4] = {_mm256_shuffle_ps(t0, t2, 0x44), _mm256_shuffle_ps(t0, t2, 0xEE),
                         _mm256_shuffle_ps(t1, t3, 0x44), _mm256_shuffle_ps(t1, t3, 0xEE)};
    _Pragma("GCC unroll 8") for (int l = 0; l < 8; l++) {
        if ((size_t)l >= m) break;
        const __m128 v = l < 4 ? _mm256_castps256_ps128(r[l]) : _mm256_extractf128_ps(r[l - 4], 1);
        float *q = (float *)((char *)p + (size_t)l * stride);
        _mm_storel_pi((__m64 *)q, v);
        _mm_store_ss(q + 2, _mm_movehl_ps(v, v));
    }
}

/* Six floats a lane (v_store_xyz2): a 4x4 transpose within the 128-bit halves of the first
 * four gives lane l's floats 0..3 in one xmm (a 16-byte store), an unpack of the last two
 * its floats 4, 5 in one half of an xmm (an 8-byte store): two stores a lane, not four. */
#define QB_LAYER_STORE_XYZ2
QB_INLINE void v_store_xyz2(float *p, size_t stride, size_t m, const vf *a)
{
    const __m256 t0 = _mm256_unpacklo_ps(a[0], a[1]), t1 = _mm256_unpackhi_ps(a[0], a[1]);
    const __m256 t2 = _mm256_unpacklo_ps(a[2], a[3]), t3 = _mm256_unpackhi_ps(a[2], a[3]);
    const __m256 r[4] = {_mm256_shuffle_ps(t0, t2, 0x44), _mm256_shuffle_ps(t0, t2, 0xEE),
                         _mm256_shuffle_ps(t1, t3, 0x44), _mm256_shuffle_ps(t1, t3, 0xEE)};
    const __m256 u[2] = {_mm256_unpacklo_ps(a[4], a[5]), _mm256_unpackhi_ps(a[4], a[5])}; /* lanes 0 1 4 5, 2 3 6 7 */
    _Pragma("GCC unroll 8") for (int l = 0; l < 8; l++) {
        if ((size_t)l >= m) break;
        const __m128 v = l < 4 ? _mm256_castps256_ps128(r[l]) : _mm256_extractf128_ps(r[l - 4], 1);
        const __m128 w = l < 4 ? _mm256_castps256_ps128(u[(l & 3) >> 1]) : _mm256_extractf128_ps(u[(l & 3) >> 1], 1);
        float *q = (float *)((char *)p + (size_t)l * stride);
        _mm_storeu_ps(q, v);
        if (l & 1) _mm_storeh_pi((__m64 *)(q + 4), w);
        else _mm_storel_pi((__m64 *)(q + 4), w);
    }
}

/* QB_W packed 6-float records (a vertex's position and normal, 24 bytes) <-> 6 registers:
 * records 0..3 in the low 128-bit halves, 4..7 in the high ones, each half aos6.h's network;
 * quads come in as a 128-bit load and an insert from memory and go out as 256-bit stores of
 * two quads (nothing outside the 192 bytes touched) */
#define QB_LAYER_LOAD_AOS6
#define QB_LAYER_STORE_AOS6
QB_INLINE void v_load_aos6(const float *p, vf *o)
{
    __m256 q[6];
    for (int i = 0; i < 6; i++) q[i] = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p + 4 * i)), _mm_loadu_ps(p + 24 + 4 * i), 1);
    QB_AOS6_TO_SOA(__m256, _mm256_shuffle_ps, q, o);
}
QB_INLINE void v_store_aos6(float *p, const vf *a)
{
    __m256 q[6];
    QB_SOA_TO_AOS6(__m256, _mm256_shuffle_ps, _mm256_unpacklo_ps, _mm256_unpackhi_ps, a, q);
    for (int i = 0; i < 3; i++) {
        _mm256_storeu_ps(p + 8 * i, _mm256_permute2f128_ps(q[2 * i], q[2 * i + 1], 0x20));
        _mm256_storeu_ps(p + 24 + 8 * i, _mm256_permute2f128_ps(q[2 * i], q[2 * i + 1], 0x31));
    }
}

#endif /* QBATCH_VEC_AVX2_H */
