/* Vector layer, AVX-512 (F, VL, DQ, BW): 16 float lanes, masks in k registers. */
#ifndef QBATCH_VEC_AVX512_H
#define QBATCH_VEC_AVX512_H

#if !(defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512DQ__) && defined(__AVX512BW__) && defined(__FMA__))
#error "vec_avx512.h needs -mavx512f -mavx512vl -mavx512dq -mavx512bw -mfma (src/meson.build passes them to its ISA's build)"
#endif

#include <immintrin.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "aos6.h"
#include "records.h"

#define QB_W 16
typedef __m512 vf;
typedef __mmask16 vm;

#define QB_INLINE static inline __attribute__((always_inline))

QB_INLINE vf v_set1(float a) { return _mm512_set1_ps(a); }
QB_INLINE vf v_load(const float *p) { return _mm512_loadu_ps(p); }
QB_INLINE void v_store(float *p, vf a) { _mm512_storeu_ps(p, a); }
/* Lanes [0, n) from p, the rest zero; n < QB_W. Masked lanes are never touched. */
QB_INLINE vf v_load_n(const float *p, size_t n)
{
    return _mm512_maskz_loadu_ps((__mmask16)((1u << n) - 1u), p);
}
QB_INLINE void v_store_n(float *p, vf a, size_t n)
{
    _mm512_mask_storeu_ps(p, (__mmask16)((1u << n) - 1u), a);
}

/* non-temporal store (p aligned to the vector) and the fence that orders them */
QB_INLINE void v_stream(float *p, vf a) { _mm512_stream_ps(p, a); }
QB_INLINE void v_sfence(void) { _mm_sfence(); }

QB_INLINE vf v_add(vf a, vf b) { return _mm512_add_ps(a, b); }
QB_INLINE vf v_sub(vf a, vf b) { return _mm512_sub_ps(a, b); }
QB_INLINE vf v_mul(vf a, vf b) { return _mm512_mul_ps(a, b); }
QB_INLINE vf v_div(vf a, vf b) { return _mm512_div_ps(a, b); }
QB_INLINE vf v_fma(vf a, vf b, vf c) { return _mm512_fmadd_ps(a, b, c); }  /* a b + c */
QB_INLINE vf v_fms(vf a, vf b, vf c) { return _mm512_fmsub_ps(a, b, c); }  /* a b - c */
QB_INLINE vf v_fnma(vf a, vf b, vf c) { return _mm512_fnmadd_ps(a, b, c); } /* c - a b */
QB_INLINE vf v_sqrt(vf a) { return _mm512_sqrt_ps(a); }
QB_INLINE vf v_min(vf a, vf b) { return _mm512_min_ps(a, b); }
QB_INLINE vf v_max(vf a, vf b) { return _mm512_max_ps(a, b); }
QB_INLINE vf v_round(vf a) { return _mm512_roundscale_ps(a, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC); }
QB_INLINE vf v_and(vf a, vf b) { return _mm512_and_ps(a, b); }
QB_INLINE vf v_xor(vf a, vf b) { return _mm512_xor_ps(a, b); }
QB_INLINE vf v_signmask(void) { return _mm512_castsi512_ps(_mm512_set1_epi32((int)0x80000000u)); }

/* 1/sqrt(a) to about 1 ulp: the 14-bit estimate and one Newton step
 * y' = y (3 - a y^2) / 2, written y + y (1 - a y^2) / 2 to keep the correction small. */
QB_INLINE vf v_rsqrt(vf a)
{
    vf y = _mm512_rsqrt14_ps(a);
    vf e = v_fnma(v_mul(a, y), y, v_set1(1.0f));
    return v_fma(v_mul(y, v_set1(0.5f)), e, y);
}

/* (c, s) <- (cos, sin)(psi + k pi/2) from c = cos psi, s = sin psi, k integer-valued: an odd k
 * swaps them; cos is negated for k = 1, 2 (mod 4), sin for k = 2, 3 (mod 4). */
QB_INLINE void v_quadrant(vf k, vf *c, vf *s)
{
    __m512i ki = _mm512_cvtps_epi32(k), one = _mm512_set1_epi32(1), two = _mm512_set1_epi32(2);
    __mmask16 odd = _mm512_test_epi32_mask(ki, one);
    __mmask16 negc = _mm512_test_epi32_mask(_mm512_add_epi32(ki, one), two);
    __mmask16 negs = _mm512_test_epi32_mask(ki, two);
    vf c1 = _mm512_mask_blend_ps(odd, *c, *s), s1 = _mm512_mask_blend_ps(odd, *s, *c);
    *c = _mm512_mask_xor_ps(c1, negc, c1, v_signmask());
    *s = _mm512_mask_xor_ps(s1, negs, s1, v_signmask());
}

QB_INLINE vm v_lt(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
QB_INLINE vm v_gt(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
QB_INLINE vm v_eq(vf a, vf b) { return _mm512_cmp_ps_mask(a, b, _CMP_EQ_OQ); }
QB_INLINE vm v_mand(vm a, vm b) { return (vm)(a & b); }
QB_INLINE vm v_mor(vm a, vm b) { return (vm)(a | b); }
QB_INLINE vm v_mnot(vm a) { return (vm)~a; }
/* m ? a : b, lane by lane */
QB_INLINE vf v_sel(vm m, vf a, vf b) { return _mm512_mask_blend_ps(m, b, a); }

/* Deinterleave n <= 16 quaternions (x, y, z, w each) from p into four vectors. */
QB_INLINE void v_load_aos4(const float *p, size_t n, vf *x, vf *y, vf *z, vf *w)
{
    vf r[4];
    for (int j = 0; j < 4; j++) {
        size_t k = n * 4 > (size_t)j * 16 ? n * 4 - (size_t)j * 16 : 0;
        r[j] = k >= 16 ? v_load(p + 16 * j) : v_load_n(p + 16 * j, k);
    }
    /* r[j] holds quaternions 4j..4j+3; gather lane c of each quaternion */
    const __m512i i0 = _mm512_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28, 1, 5, 9, 13, 17, 21, 25, 29);
    const __m512i i1 = _mm512_setr_epi32(2, 6, 10, 14, 18, 22, 26, 30, 3, 7, 11, 15, 19, 23, 27, 31);
    vf a0 = _mm512_permutex2var_ps(r[0], i0, r[1]); /* x0..7 | y0..7 */
    vf a1 = _mm512_permutex2var_ps(r[0], i1, r[1]); /* z0..7 | w0..7 */
    vf b0 = _mm512_permutex2var_ps(r[2], i0, r[3]); /* x8..15 | y8..15 */
    vf b1 = _mm512_permutex2var_ps(r[2], i1, r[3]);
    const __m512i lo = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23);
    const __m512i hi = _mm512_setr_epi32(8, 9, 10, 11, 12, 13, 14, 15, 24, 25, 26, 27, 28, 29, 30, 31);
    *x = _mm512_permutex2var_ps(a0, lo, b0);
    *y = _mm512_permutex2var_ps(a0, hi, b0);
    *z = _mm512_permutex2var_ps(a1, lo, b1);
    *w = _mm512_permutex2var_ps(a1, hi, b1);
}

/* Interleave four vectors back into n <= 16 quaternions at p. */
QB_INLINE void v_store_aos4(float *p, size_t n, vf x, vf y, vf z, vf w)
{
    const __m512i lo = _mm512_setr_epi32(0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23);
    const __m512i hi = _mm512_setr_epi32(8, 24, 9, 25, 10, 26, 11, 27, 12, 28, 13, 29, 14, 30, 15, 31);
    vf xy0 = _mm512_permutex2var_ps(x, lo, y), xy1 = _mm512_permutex2var_ps(x, hi, y);
    vf zw0 = _mm512_permutex2var_ps(z, lo, w), zw1 = _mm512_permutex2var_ps(z, hi, w);
    /* xy0 = x0 y0 x1 y1 .. x7 y7; interleave pairs (64-bit lanes) with zw */
    const __m512i plo = _mm512_setr_epi64(0, 8, 1, 9, 2, 10, 3, 11);
    const __m512i phi = _mm512_setr_epi64(4, 12, 5, 13, 6, 14, 7, 15);
    __m512d r[4];
    r[0] = _mm512_permutex2var_pd(_mm512_castps_pd(xy0), plo, _mm512_castps_pd(zw0));
    r[1] = _mm512_permutex2var_pd(_mm512_castps_pd(xy0), phi, _mm512_castps_pd(zw0));
    r[2] = _mm512_permutex2var_pd(_mm512_castps_pd(xy1), plo, _mm512_castps_pd(zw1));
    r[3] = _mm512_permutex2var_pd(_mm512_castps_pd(xy1), phi, _mm512_castps_pd(zw1));
    for (int j = 0; j < 4; j++) {
        size_t k = n * 4 > (size_t)j * 16 ? n * 4 - (size_t)j * 16 : 0;
        if (k >= 16) v_store(p + 16 * j, _mm512_castpd_ps(r[j]));
        else if (k) v_store_n(p + 16 * j, _mm512_castpd_ps(r[j]), k);
    }
}

/* Deinterleave n <= 16 points (x, y, z each) from p. */
QB_INLINE void v_load_aos3(const float *p, size_t n, vf *x, vf *y, vf *z)
{
    vf r[3];
    for (int j = 0; j < 3; j++) {
        size_t k = n * 3 > (size_t)j * 16 ? n * 3 - (size_t)j * 16 : 0;
        r[j] = k >= 16 ? v_load(p + 16 * j) : v_load_n(p + 16 * j, k);
    }
    /* element e of component c sits at float 3e + c of the 48 */
    const __m512i ix01 = _mm512_setr_epi32(0, 3, 6, 9, 12, 15, 18, 21, 24, 27, 30, 0, 0, 0, 0, 0);
    const __m512i iy01 = _mm512_setr_epi32(1, 4, 7, 10, 13, 16, 19, 22, 25, 28, 31, 0, 0, 0, 0, 0);
    const __m512i iz01 = _mm512_setr_epi32(2, 5, 8, 11, 14, 17, 20, 23, 26, 29, 0, 0, 0, 0, 0, 0);
    vf tx = _mm512_permutex2var_ps(r[0], ix01, r[1]); /* lanes 0..10 valid */
    vf ty = _mm512_permutex2var_ps(r[0], iy01, r[1]); /* lanes 0..10 valid */
    vf tz = _mm512_permutex2var_ps(r[0], iz01, r[1]); /* lanes 0..9 valid */
    const __m512i jx = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 17, 20, 23, 26, 29);
    const __m512i jy = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 18, 21, 24, 27, 30);
    const __m512i jz = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 16, 19, 22, 25, 28, 31);
    *x = _mm512_permutex2var_ps(tx, jx, r[2]);
    *y = _mm512_permutex2var_ps(ty, jy, r[2]);
    *z = _mm512_permutex2var_ps(tz, jz, r[2]);
}

/* Interleave three vectors back into n <= 16 points at p. */
QB_INLINE void v_store_aos3(float *p, size_t n, vf x, vf y, vf z)
{
    /* output float f = 3e + c; r0 covers f 0..15, r1 16..31, r2 32..47 */
    const __m512i a0 = _mm512_setr_epi32(0, 16, 0, 1, 17, 0, 2, 18, 0, 3, 19, 0, 4, 20, 0, 5);
    const __m512i b0 = _mm512_setr_epi32(0, 1, 16, 3, 4, 17, 6, 7, 18, 9, 10, 19, 12, 13, 20, 15);
    const __m512i a1 = _mm512_setr_epi32(21, 0, 6, 22, 0, 7, 23, 0, 8, 24, 0, 9, 25, 0, 10, 26);
    const __m512i b1 = _mm512_setr_epi32(0, 21, 2, 3, 22, 5, 6, 23, 8, 9, 24, 11, 12, 25, 14, 15);
    const __m512i a2 = _mm512_setr_epi32(0, 11, 27, 0, 12, 28, 0, 13, 29, 0, 14, 30, 0, 15, 31, 0);
    const __m512i b2 = _mm512_setr_epi32(26, 1, 2, 27, 4, 5, 28, 7, 8, 29, 10, 11, 30, 13, 14, 31);
    vf r[3];
    r[0] = _mm512_permutex2var_ps(_mm512_permutex2var_ps(x, a0, y), b0, z);
    r[1] = _mm512_permutex2var_ps(_mm512_permutex2var_ps(x, a1, y), b1, z);
    r[2] = _mm512_permutex2var_ps(_mm512_permutex2var_ps(x, a2, y), b2, z);
    for (int j = 0; j < 3; j++) {
        size_t k = n * 3 > (size_t)j * 16 ? n * 3 - (size_t)j * 16 : 0;
        if (k >= 16) v_store(p + 16 * j, r[j]);
        else if (k) v_store_n(p + 16 * j, r[j], k);
    }
}

/* ---- additions for the animation kernels (src/simd/anim/sample.c, skin_lbs.c, skin_dqs.c) ---- */
/* floor, lane by lane */
QB_INLINE vf v_floor(vf a) { return _mm512_roundscale_ps(a, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC); }
/* bit l set where lane l of m is true */
QB_INLINE unsigned v_mask_bits(vm m) { return (unsigned)m; }
QB_INLINE int v_all(vm m) { return m == 0xffff; }
QB_INLINE int v_any(vm m) { return m != 0; }
/* Lanes [0, n) are base[idx[l]] (idx: exact non-negative integers as floats, < 2^24), the
 * rest 0; n <= QB_W. vgatherdps with a k mask: masked lanes read nothing. */
QB_INLINE vf v_gather_n(const float *base, vf idx, size_t n)
{
    __m512i i = _mm512_cvttps_epi32(idx);
    if (n >= QB_W) return _mm512_i32gather_ps(i, base, 4);
    return _mm512_mask_i32gather_ps(_mm512_setzero_ps(), (__mmask16)((1u << n) - 1u), i, base, 4);
}

/* off[i] = rstride min(idx[i], maxj), i < len: packed record indices (SoA skinning streams)
 * zero-extended, clamped and scaled 16 at a time, for v_rec_offsets (vec.h). The skinning
 * loops fill one table for a chunk of vertices ahead of its blocks: the scalar zero-extend,
 * compare, cmov and multiply per record that it replaces are four integer ops, and they
 * bounded the blend loop (docs/skinning.md). */
QB_INLINE void v_rec_map(const void *idx, int idx32, unsigned maxj, size_t rstride, size_t len, uint32_t *off)
{
    const __m512i mx = _mm512_set1_epi32((int)maxj), sc = _mm512_set1_epi32((int)rstride);
    for (size_t i = 0; i < len; i += 16) {
        const __mmask16 lm = len - i >= 16 ? (__mmask16)0xFFFF : (__mmask16)((1u << (len - i)) - 1u);
        __m512i v = idx32 ? _mm512_maskz_loadu_epi32(lm, (const uint32_t *)idx + i)
                          : _mm512_cvtepu16_epi32(_mm256_maskz_loadu_epi16(lm, (const uint16_t *)idx + i));
        _mm512_mask_storeu_epi32(off + i, lm, _mm512_mullo_epi32(_mm512_min_epu32(v, mx), sc));
    }
}

/* off[l] = rstride min(idx[l], maxj), l < 16, from float indices (exact integers; NaN and
 * negative lanes clamp to maxj): a block's record offsets (clip keys) */
QB_INLINE void v_rec_offsets_v(vf idx, unsigned maxj, size_t rstride, uint32_t *off)
{
    _mm512_storeu_si512((void *)off, _mm512_mullo_epi32(_mm512_min_epu32(_mm512_cvttps_epi32(idx), _mm512_set1_epi32((int)maxj)), _mm512_set1_epi32((int)rstride)));
}

/* Weighted sums of per-lane records (skinning palettes): for lanes l < m,
 *     out[e][l] = sum_{k < K} w[l wstride + k] base[off[l ostride + k] + e],   e < R (8 or 12),
 * (off from v_rec_offsets, weights straight from the vertex stream, strides in elements),
 * lanes >= m are 0; w == NULL: unweighted, the records themselves (K == 1: loads and the
 * transpose, no multiply-add by 1). Each lane's record is blended in one zmm first (a masked
 * load of R floats: nothing past the record is read), then the 16 records are transposed into
 * lane order once (a 16x16 transpose, 4 shuffles a lane), instead of gathering every entry. */
QB_INLINE void v_blend_records(const float *base, const uint32_t *off, size_t ostride, const float *w, size_t wstride,
                               int K, int R, size_t m, vf *out)
{
    if (R == 8) {
        /* 8-float records (dual quaternions): two lanes a register, lane l in the low half and
         * lane l + 8 in the high half, so each half is AVX2's 8x8 transpose and the 16 lanes
         * take 40 shuffles instead of the 56 of a 16x16 transpose */
        __m512 r2[8], t[8], u[8];
        for (int l = 0; l < 8; l++) {
            __m256 lo = _mm256_setzero_ps(), hi = _mm256_setzero_ps();
            for (int h = 0; h < 2; h++) {
                size_t L = (size_t)l + 8u * (size_t)h;
                if (L >= m) continue;
                __m256 acc = _mm256_setzero_ps();
                for (int k = 0; k < K; k++) {
                    const __m256 x = _mm256_loadu_ps(base + off[L * ostride + (size_t)k]);
                    acc = w ? _mm256_fmadd_ps(_mm256_set1_ps(w[L * wstride + (size_t)k]), x, acc) : k ? _mm256_add_ps(acc, x) : x;
                }
                if (h) hi = acc;
                else lo = acc;
            }
            r2[l] = _mm512_insertf32x8(_mm512_castps256_ps512(lo), hi, 1);
        }
        for (int i = 0; i < 8; i += 2) t[i] = _mm512_unpacklo_ps(r2[i], r2[i + 1]), t[i + 1] = _mm512_unpackhi_ps(r2[i], r2[i + 1]);
        for (int i = 0; i < 8; i += 4) {
            u[i] = _mm512_shuffle_ps(t[i], t[i + 2], 0x44), u[i + 1] = _mm512_shuffle_ps(t[i], t[i + 2], 0xEE);
            u[i + 2] = _mm512_shuffle_ps(t[i + 1], t[i + 3], 0x44), u[i + 3] = _mm512_shuffle_ps(t[i + 1], t[i + 3], 0xEE);
        }
        /* u[i + j], block q: entry 4 (q % 2) + j of rows i..i+3 of half q / 2; entry j is
         * [u_j.0, u_4j.0, u_j.2, u_4j.2] and entry 4 + j the odd blocks: one two-source
         * permute each (two block shuffles each before) */
        const __m512i ev = _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 8, 9, 10, 11, 24, 25, 26, 27);
        const __m512i od = _mm512_setr_epi32(4, 5, 6, 7, 20, 21, 22, 23, 12, 13, 14, 15, 28, 29, 30, 31);
        for (int j = 0; j < 4; j++) {
            out[j] = _mm512_permutex2var_ps(u[j], ev, u[4 + j]);
            out[4 + j] = _mm512_permutex2var_ps(u[j], od, u[4 + j]);
        }
        return;
    }
    __m512 r[16], a[16], b[16];
    const __mmask16 rm = (__mmask16)((1u << R) - 1u);
    /* up to 4 weights a lane: one masked 128-bit load, broadcast to every block, each weight
     * then spread by an in-lane permute (a shuffle) where a broadcast load a record would add
     * to the loads that bound this loop (docs/skinning.md) */
    const int wreg = w && K <= 4;
    _Pragma("GCC unroll 16") for (int l = 0; l < 16; l++) {
        r[l] = _mm512_setzero_ps();
        if ((size_t)l >= m) continue;
        __m512 wv = _mm512_setzero_ps();
        if (wreg) wv = _mm512_broadcast_f32x4(_mm_maskz_loadu_ps((__mmask8)((1u << K) - 1u), w + (size_t)l * wstride));
        for (int k = 0; k < K; k++) {
            /* two offsets a load where they pair up (the loads, not the FMAs, bound this loop) */
            uint32_t o;
            if ((K & 1) == 0 && ostride == (size_t)K) {
                uint64_t pair;
                memcpy(&pair, off + (size_t)l * ostride + (size_t)(k & ~1), sizeof pair);
                o = (uint32_t)(k & 1 ? pair >> 32 : pair);
            } else {
                o = off[(size_t)l * ostride + (size_t)k];
            }
            const __m512 x = _mm512_maskz_loadu_ps(rm, base + o);
            if (wreg) {
                const __m512 wk = k == 0 ? _mm512_permute_ps(wv, 0x00) : k == 1 ? _mm512_permute_ps(wv, 0x55)
                                : k == 2 ? _mm512_permute_ps(wv, 0xAA) : _mm512_permute_ps(wv, 0xFF);
                r[l] = _mm512_fmadd_ps(wk, x, r[l]);
            } else {
                r[l] = w ? _mm512_fmadd_ps(_mm512_set1_ps(w[l * wstride + (size_t)k]), x, r[l]) : k ? _mm512_add_ps(r[l], x) : x;
            }
        }
    }
    for (int i = 0; i < 16; i += 2) a[i] = _mm512_unpacklo_ps(r[i], r[i + 1]), a[i + 1] = _mm512_unpackhi_ps(r[i], r[i + 1]);
    for (int i = 0; i < 16; i += 4) {
        b[i] = _mm512_castpd_ps(_mm512_unpacklo_pd(_mm512_castps_pd(a[i]), _mm512_castps_pd(a[i + 2])));
        b[i + 1] = _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(a[i]), _mm512_castps_pd(a[i + 2])));
        b[i + 2] = _mm512_castpd_ps(_mm512_unpacklo_pd(_mm512_castps_pd(a[i + 1]), _mm512_castps_pd(a[i + 3])));
        b[i + 3] = _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(a[i + 1]), _mm512_castps_pd(a[i + 3])));
    }
    /* b[4i + j], 128-bit block c: entry 4c + j of rows 4i..4i+3 */
    for (int j = 0; j < 4; j++) {
        __m512 s0 = _mm512_shuffle_f32x4(b[j], b[4 + j], 0x88), s1 = _mm512_shuffle_f32x4(b[8 + j], b[12 + j], 0x88);
        __m512 s2 = _mm512_shuffle_f32x4(b[j], b[4 + j], 0xDD), s3 = _mm512_shuffle_f32x4(b[8 + j], b[12 + j], 0xDD);
        out[j] = _mm512_shuffle_f32x4(s0, s1, 0x88);     /* blocks 0 */
        out[4 + j] = _mm512_shuffle_f32x4(s2, s3, 0x88); /* blocks 1 */
        if (R > 8) out[8 + j] = _mm512_shuffle_f32x4(s0, s1, 0xDD); /* blocks 2 */
    }
}

/* A 4x4 transpose within each 128-bit block of four registers: element g of block b of out[c]
 * is element c of block b of in[g]. Its own inverse. */
QB_INLINE void v_transpose4_blocks(const __m512 *in, __m512 *out)
{
    __m512 t0 = _mm512_unpacklo_ps(in[0], in[1]), t1 = _mm512_unpackhi_ps(in[0], in[1]);
    __m512 t2 = _mm512_unpacklo_ps(in[2], in[3]), t3 = _mm512_unpackhi_ps(in[2], in[3]);
    out[0] = _mm512_castpd_ps(_mm512_unpacklo_pd(_mm512_castps_pd(t0), _mm512_castps_pd(t2)));
    out[1] = _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(t0), _mm512_castps_pd(t2)));
    out[2] = _mm512_castpd_ps(_mm512_unpacklo_pd(_mm512_castps_pd(t1), _mm512_castps_pd(t3)));
    out[3] = _mm512_castpd_ps(_mm512_unpackhi_pd(_mm512_castps_pd(t1), _mm512_castps_pd(t3)));
}

/* Strided fields (interleaved vertices): out[f][l] = ((const float *)((const char *)p + l *
 * stride))[f] for f < nf <= 4 and lanes l < m; lanes >= m are 0 and read nothing. Each lane is
 * one masked load of its nf floats (nothing past them is touched); lanes g, g + 4, g + 8,
 * g + 12 share a register, one lane a 128-bit block, and a 4x4 transpose within the blocks
 * puts the fields in lane order (block b, element g: lane 4b + g). 16 loads and 20 shuffles
 * for what took nf gathers (about 14 cycles each on Zen 5). */
#define QB_LAYER_LOAD_FIELDS
QB_INLINE void v_load_fields(const float *p, size_t stride, size_t m, int nf, vf *out)
{
    const __mmask8 fm = (__mmask8)((1u << nf) - 1u);
    __m512 r[4];
    _Pragma("GCC unroll 4") for (int g = 0; g < 4; g++) {
        __m128 q[4];
        _Pragma("GCC unroll 4") for (int b = 0; b < 4; b++) {
            const size_t l = (size_t)(4 * b + g);
            q[b] = _mm_maskz_loadu_ps(l < m ? fm : 0, l < m ? (const float *)((const char *)p + l * stride) : p);
        }
        __m512 a = _mm512_insertf32x4(_mm512_castps128_ps512(q[0]), q[1], 1);
        a = _mm512_insertf32x4(a, q[2], 2);
        r[g] = _mm512_insertf32x4(a, q[3], 3);
    }
    __m512 t[4];
    v_transpose4_blocks(r, t);
    for (int f = 0; f < nf; f++) out[f] = t[f];
}

/* The inverse: lane l < m writes its x, y, z to the three floats at (char *)p + l * stride
 * (masked 3-float stores: the rest of each vertex is left as it was). */
#define QB_LAYER_STORE_XYZ
QB_INLINE void v_store_xyz(float *p, size_t stride, size_t m, vf x, vf y, vf z)
{
    const __m512 in[4] = {x, y, z, _mm512_setzero_ps()};
    __m512 r[4];
    v_transpose4_blocks(in, r);
    _Pragma("GCC unroll 4") for (int g = 0; g < 4; g++) {
        const __m128 q[4] = {_mm512_castps512_ps128(r[g]), _mm512_extractf32x4_ps(r[g], 1),
                             _mm512_extractf32x4_ps(r[g], 2), _mm512_extractf32x4_ps(r[g], 3)};
        _Pragma("GCC unroll 4") for (int b = 0; b < 4; b++) {
            const size_t l = (size_t)(4 * b + g);
            /* the empty asm keeps the extract in a register: fused into a masked
             * vextractf32x4 to memory, Zen 5 faults on the masked-off float past the end */
            __m128 e = q[b];
            __asm__("" : "+v"(e));
            if (l < m) _mm_mask_storeu_ps((float *)((char *)p + l * stride), 0x7, e);
        }
    }
}

/* QB_W packed 6-float records (a vertex's position and normal, 24 bytes) <-> 6 registers:
 * the 96 floats are 6 zmm loads L0..L5, 24 quads; quad i of 4-record group g is quad 6 g + i.
 * Lane blends and 4-lane shuffles put quad i of every group into q_i (group g in 128-bit lane
 * g), then each lane is aos6.h's network; the way back is the inverse, 6 zmm stores (nothing
 * outside the 384 bytes touched). */
#define QB_LAYER_LOAD_AOS6
#define QB_LAYER_STORE_AOS6
QB_INLINE void v_load_aos6(const float *p, vf *o)
{
    __m512 L[6];
    for (int i = 0; i < 6; i++) L[i] = _mm512_loadu_ps(p + 16 * i);
    const __mmask16 hi = 0xFF00; /* 128-bit lanes 2, 3 from the second source */
    const __m512 m01 = _mm512_mask_blend_ps(hi, L[0], L[1]), m34 = _mm512_mask_blend_ps(hi, L[3], L[4]);
    const __m512 n02 = _mm512_mask_blend_ps(hi, L[2], L[0]), n35 = _mm512_mask_blend_ps(hi, L[5], L[3]);
    const __m512 p12 = _mm512_mask_blend_ps(hi, L[1], L[2]), p45 = _mm512_mask_blend_ps(hi, L[4], L[5]);
    const __m512 q[6] = {_mm512_shuffle_f32x4(m01, m34, 0x88), _mm512_shuffle_f32x4(m01, m34, 0xDD),
                         _mm512_shuffle_f32x4(n02, n35, 0x22), _mm512_shuffle_f32x4(n02, n35, 0x77),
                         _mm512_shuffle_f32x4(p12, p45, 0x88), _mm512_shuffle_f32x4(p12, p45, 0xDD)};
    QB_AOS6_TO_SOA(__m512, _mm512_shuffle_ps, q, o);
}
QB_INLINE void v_store_aos6(float *p, const vf *a)
{
    __m512 q[6];
    QB_SOA_TO_AOS6(__m512, _mm512_shuffle_ps, _mm512_unpacklo_ps, _mm512_unpackhi_ps, a, q);
    const __m512 a01 = _mm512_shuffle_f32x4(q[0], q[1], 0x88), a23 = _mm512_shuffle_f32x4(q[2], q[3], 0x88);
    const __m512 b23 = _mm512_shuffle_f32x4(q[2], q[3], 0xDD), b45 = _mm512_shuffle_f32x4(q[4], q[5], 0xDD);
    const __m512 c45 = _mm512_shuffle_f32x4(q[4], q[5], 0x88), c01 = _mm512_shuffle_f32x4(q[0], q[1], 0xDD);
    _mm512_storeu_ps(p, _mm512_shuffle_f32x4(a01, a23, 0x88));
    _mm512_storeu_ps(p + 16, _mm512_shuffle_f32x4(c45, c01, 0x88));
    _mm512_storeu_ps(p + 32, _mm512_shuffle_f32x4(b23, b45, 0x88));
    _mm512_storeu_ps(p + 48, _mm512_shuffle_f32x4(a01, a23, 0xDD));
    _mm512_storeu_ps(p + 64, _mm512_shuffle_f32x4(c45, c01, 0xDD));
    _mm512_storeu_ps(p + 80, _mm512_shuffle_f32x4(b23, b45, 0xDD));
}

#endif /* QBATCH_VEC_AVX512_H */
