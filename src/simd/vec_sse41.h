/* Vector layer, SSE4.1: 4 float lanes, masks as all-ones lanes, no FMA (v_fma rounds twice). */
#ifndef QBATCH_VEC_SSE41_H
#define QBATCH_VEC_SSE41_H

#if !(defined(__SSE4_1__))
#error "vec_sse41.h needs -msse4.1 (src/meson.build passes them to its ISA's build)"
#endif

#include <smmintrin.h>
#include <stddef.h>
#include <stdint.h>

#include "aos6.h"
#include "records.h"
#include <string.h>

#define QB_W 4
typedef __m128 vf;
typedef __m128 vm;

#define QB_INLINE static inline __attribute__((always_inline))

QB_INLINE vf v_set1(float a) { return _mm_set1_ps(a); }
QB_INLINE vf v_load(const float *p) { return _mm_loadu_ps(p); }
QB_INLINE void v_store(float *p, vf a) { _mm_storeu_ps(p, a); }
/* SSE has no masked load: go through a small buffer, touching only p[0, n). Callers pass
 * n < 4; the clamp states it where gcc without optimisation cannot see it (-Wstringop-overflow
 * at -O0), and the optimiser removes it. */
QB_INLINE vf v_load_n(const float *p, size_t n)
{
    float b[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    memcpy(b, p, (n < 4 ? n : 4) * sizeof(float));
    return _mm_loadu_ps(b);
}
QB_INLINE void v_store_n(float *p, vf a, size_t n)
{
    float b[4];
    _mm_storeu_ps(b, a);
    memcpy(p, b, (n < 4 ? n : 4) * sizeof(float));
}

/* non-temporal store (p aligned to the vector) and the fence that orders them */
QB_INLINE void v_stream(float *p, vf a) { _mm_stream_ps(p, a); }
QB_INLINE void v_sfence(void) { _mm_sfence(); }

QB_INLINE vf v_add(vf a, vf b) { return _mm_add_ps(a, b); }
QB_INLINE vf v_sub(vf a, vf b) { return _mm_sub_ps(a, b); }
QB_INLINE vf v_mul(vf a, vf b) { return _mm_mul_ps(a, b); }
QB_INLINE vf v_div(vf a, vf b) { return _mm_div_ps(a, b); }
QB_INLINE vf v_fma(vf a, vf b, vf c) { return _mm_add_ps(_mm_mul_ps(a, b), c); }
QB_INLINE vf v_fms(vf a, vf b, vf c) { return _mm_sub_ps(_mm_mul_ps(a, b), c); }
QB_INLINE vf v_fnma(vf a, vf b, vf c) { return _mm_sub_ps(c, _mm_mul_ps(a, b)); }
QB_INLINE vf v_sqrt(vf a) { return _mm_sqrt_ps(a); }
QB_INLINE vf v_min(vf a, vf b) { return _mm_min_ps(a, b); }
QB_INLINE vf v_max(vf a, vf b) { return _mm_max_ps(a, b); }
QB_INLINE vf v_round(vf a) { return _mm_round_ps(a, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC); }
QB_INLINE vf v_and(vf a, vf b) { return _mm_and_ps(a, b); }
QB_INLINE vf v_xor(vf a, vf b) { return _mm_xor_ps(a, b); }
QB_INLINE vf v_signmask(void) { return _mm_castsi128_ps(_mm_set1_epi32((int)0x80000000u)); }
/* 1/sqrt(a) to about 1 ulp from the 12-bit estimate and two Newton steps,
 * y' = y + y (1 - a y^2) / 2: a few multiplies and adds instead of
 * sqrt and divide, which cost 5 to 6 times as much in throughput. */
QB_INLINE vf v_rsqrt(vf a)
{
    vf y = _mm_rsqrt_ps(a), h = v_set1(0.5f), one = v_set1(1.0f);
    y = v_fma(v_mul(y, h), v_fnma(v_mul(a, y), y, one), y);
    return v_fma(v_mul(y, h), v_fnma(v_mul(a, y), y, one), y);
}

/* (c, s) <- (cos, sin)(psi + k pi/2) from c = cos psi, s = sin psi, k integer-valued: an odd k
 * swaps them; cos is negated for k = 1, 2 (mod 4), sin for k = 2, 3 (mod 4). */
QB_INLINE void v_quadrant(vf k, vf *c, vf *s)
{
    __m128i ki = _mm_cvtps_epi32(k), one = _mm_set1_epi32(1);
    vf odd = _mm_castsi128_ps(_mm_cmpeq_epi32(_mm_and_si128(ki, one), one));
    vf negc = _mm_castsi128_ps(_mm_slli_epi32(_mm_add_epi32(ki, one), 30));
    vf negs = _mm_castsi128_ps(_mm_slli_epi32(ki, 30));
    vf c1 = _mm_blendv_ps(*c, *s, odd), s1 = _mm_blendv_ps(*s, *c, odd);
    *c = _mm_xor_ps(c1, _mm_and_ps(negc, v_signmask())); /* bit 1 of k+1 -> sign bit */
    *s = _mm_xor_ps(s1, _mm_and_ps(negs, v_signmask()));
}

/* a . b over four components to within ~0.5 ulp of the exact value: float products are exact
 * in double (24 + 24 < 53 bits), so the sum is formed in double and rounded once. (No FMA
 * here for the error-free products of vec_avx2.h.) */
#define QB_LAYER_DOT4_ACCURATE /* vec_common.h's FMA version does not apply here */
QB_INLINE vf v_dot4_accurate(const vf *a, const vf *b)
{
    __m128d lo = _mm_setzero_pd(), hi = _mm_setzero_pd();
    for (int k = 0; k < 4; k++) {
        lo = _mm_add_pd(lo, _mm_mul_pd(_mm_cvtps_pd(a[k]), _mm_cvtps_pd(b[k])));
        hi = _mm_add_pd(hi, _mm_mul_pd(_mm_cvtps_pd(_mm_movehl_ps(a[k], a[k])),
                                       _mm_cvtps_pd(_mm_movehl_ps(b[k], b[k]))));
    }
    return _mm_movelh_ps(_mm_cvtpd_ps(lo), _mm_cvtpd_ps(hi));
}

QB_INLINE vm v_lt(vf a, vf b) { return _mm_cmplt_ps(a, b); }
QB_INLINE vm v_gt(vf a, vf b) { return _mm_cmpgt_ps(a, b); }
QB_INLINE vm v_eq(vf a, vf b) { return _mm_cmpeq_ps(a, b); }
QB_INLINE vm v_mand(vm a, vm b) { return _mm_and_ps(a, b); }
QB_INLINE vm v_mor(vm a, vm b) { return _mm_or_ps(a, b); }
QB_INLINE vm v_mnot(vm a) { return _mm_xor_ps(a, _mm_castsi128_ps(_mm_set1_epi32(-1))); }
QB_INLINE vf v_sel(vm m, vf a, vf b) { return _mm_blendv_ps(b, a, m); }

QB_INLINE vf v_load_k_(const float *p, size_t k) { return k >= QB_W ? v_load(p) : v_load_n(p, k); }
QB_INLINE void v_store_k_(float *p, vf a, size_t k)
{
    if (k >= QB_W) v_store(p, a);
    else if (k) v_store_n(p, a, k);
}
#define QB_AOS_K_(n, s, j) ((n) * (s) > (size_t)(j) * QB_W ? (n) * (s) - (size_t)(j) * QB_W : 0)

QB_INLINE void v_load_aos4(const float *p, size_t n, vf *x, vf *y, vf *z, vf *w)
{
    vf r0 = v_load_k_(p, QB_AOS_K_(n, 4, 0)), r1 = v_load_k_(p + 4, QB_AOS_K_(n, 4, 1));
    vf r2 = v_load_k_(p + 8, QB_AOS_K_(n, 4, 2)), r3 = v_load_k_(p + 12, QB_AOS_K_(n, 4, 3));
    _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
    *x = r0, *y = r1, *z = r2, *w = r3;
}

QB_INLINE void v_store_aos4(float *p, size_t n, vf x, vf y, vf z, vf w)
{
    _MM_TRANSPOSE4_PS(x, y, z, w);
    v_store_k_(p, x, QB_AOS_K_(n, 4, 0));
    v_store_k_(p + 4, y, QB_AOS_K_(n, 4, 1));
    v_store_k_(p + 8, z, QB_AOS_K_(n, 4, 2));
    v_store_k_(p + 12, w, QB_AOS_K_(n, 4, 3));
}

/* |q|^2 of 4 interleaved quaternions by horizontal adds (SSE3), lanes in order */
#define QB_LAYER_NORM2_AOS4
QB_INLINE vf v_norm2_aos4(const float *p)
{
    vf a = v_load(p), b = v_load(p + 4), c = v_load(p + 8), d = v_load(p + 12);
    return _mm_hadd_ps(_mm_hadd_ps(v_mul(a, a), v_mul(b, b)), _mm_hadd_ps(v_mul(c, c), v_mul(d, d)));
}

/* Points: as in vec_avx2.h, two blends per component and one lane involution. */
QB_INLINE void v_load_aos3(const float *p, size_t n, vf *x, vf *y, vf *z)
{
    vf l0 = v_load_k_(p, QB_AOS_K_(n, 3, 0)), l1 = v_load_k_(p + 4, QB_AOS_K_(n, 3, 1));
    vf l2 = v_load_k_(p + 8, QB_AOS_K_(n, 3, 2));
    vf bx = _mm_blend_ps(_mm_blend_ps(l0, l1, 0x4), l2, 0x2);
    vf by = _mm_blend_ps(_mm_blend_ps(l0, l1, 0x9), l2, 0x4);
    vf bz = _mm_blend_ps(_mm_blend_ps(l0, l1, 0x2), l2, 0x9);
    *x = _mm_shuffle_ps(bx, bx, _MM_SHUFFLE(1, 2, 3, 0));
    *y = _mm_shuffle_ps(by, by, _MM_SHUFFLE(2, 3, 0, 1));
    *z = _mm_shuffle_ps(bz, bz, _MM_SHUFFLE(3, 0, 1, 2));
}

QB_INLINE void v_store_aos3(float *p, size_t n, vf x, vf y, vf z)
{
    vf bx = _mm_shuffle_ps(x, x, _MM_SHUFFLE(1, 2, 3, 0));
    vf by = _mm_shuffle_ps(y, y, _MM_SHUFFLE(2, 3, 0, 1));
    vf bz = _mm_shuffle_ps(z, z, _MM_SHUFFLE(3, 0, 1, 2));
    v_store_k_(p, _mm_blend_ps(_mm_blend_ps(bx, by, 0x2), bz, 0x4), QB_AOS_K_(n, 3, 0));
    v_store_k_(p + 4, _mm_blend_ps(_mm_blend_ps(bx, by, 0x9), bz, 0x2), QB_AOS_K_(n, 3, 1));
    v_store_k_(p + 8, _mm_blend_ps(_mm_blend_ps(bx, by, 0x4), bz, 0x9), QB_AOS_K_(n, 3, 2));
}

/* ---- additions for the animation kernels (src/simd/anim/sample.c, skin_lbs.c, skin_dqs.c) ---- */
/* floor, lane by lane */
QB_INLINE vf v_floor(vf a) { return _mm_floor_ps(a); }
/* bit l set where lane l of m is true */
QB_INLINE unsigned v_mask_bits(vm m) { return (unsigned)_mm_movemask_ps(m); }
QB_INLINE int v_all(vm m) { return _mm_movemask_ps(m) == 0xf; }
QB_INLINE int v_any(vm m) { return _mm_movemask_ps(m) != 0; }
/* Lanes [0, n) are base[idx[l]] (idx: exact non-negative integers as floats, < 2^24), the
 * rest 0; n <= QB_W. SSE has no gather: four scalar loads. Masked lanes read nothing. */
QB_INLINE vf v_gather_n(const float *base, vf idx, size_t n)
{
    float ix[4], r[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    _mm_storeu_ps(ix, idx);
    for (size_t k = 0; k < n; k++) r[k] = base[(size_t)ix[k]];
    return _mm_loadu_ps(r);
}

/* off[i] = rstride min(idx[i], maxj), i < len, 4 at a time (the AVX-512 layer says why) */
QB_INLINE void v_rec_map(const void *idx, int idx32, unsigned maxj, size_t rstride, size_t len, uint32_t *off)
{
    const __m128i mx = _mm_set1_epi32((int)maxj), sc = _mm_set1_epi32((int)rstride);
    size_t i = 0;
    for (; i + 4 <= len; i += 4) {
        __m128i v = idx32 ? _mm_loadu_si128((const __m128i *)((const uint32_t *)idx + i))
                          : _mm_cvtepu16_epi32(_mm_loadl_epi64((const __m128i *)((const uint16_t *)idx + i)));
        _mm_storeu_si128((__m128i *)(off + i), _mm_mullo_epi32(_mm_min_epu32(v, mx), sc));
    }
    qb_rec_map_scalar(idx, idx32, maxj, rstride, i, len, off);
}

/* off[l] = rstride min(idx[l], maxj), l < 4, from float indices (exact integers; NaN and
 * negative lanes clamp to maxj): a block's record offsets (clip keys) */
QB_INLINE void v_rec_offsets_v(vf idx, unsigned maxj, size_t rstride, uint32_t *off)
{
    _mm_storeu_si128((__m128i *)off, _mm_mullo_epi32(_mm_min_epu32(_mm_cvttps_epi32(idx), _mm_set1_epi32((int)maxj)), _mm_set1_epi32((int)rstride)));
}

/* Weighted sums of per-lane records (skinning palettes): for lanes l < m,
 *     out[e][l] = sum_{k < K} w[l wstride + k] base[off[l ostride + k] + e],   e < R (8 or 12),
 * (off from v_rec_offsets, weights straight from the vertex stream, strides in elements),
 * lanes >= m are 0; w == NULL: unweighted, the records themselves (no multiply by 1). Each
 * lane's record is blended in registers first (quads of 4 floats), and transposed into lane
 * order once, instead of gathering every entry. Reads base[off + e], e < R, only. */
QB_INLINE void v_blend_records(const float *base, const uint32_t *off, size_t ostride, const float *w, size_t wstride,
                               int K, int R, size_t m, vf *out)
{
    __m128 acc[4][3];
    for (int l = 0; l < 4; l++) {
        for (int q = 0; q < R / 4; q++) acc[l][q] = _mm_setzero_ps();
        if ((size_t)l >= m) continue;
        for (int k = 0; k < K; k++) {
            const float *p = base + off[(size_t)l * ostride + (size_t)k];
            for (int q = 0; q < R / 4; q++) {
                const __m128 x = _mm_loadu_ps(p + 4 * q);
                acc[l][q] = w ? _mm_add_ps(acc[l][q], _mm_mul_ps(_mm_set1_ps(w[l * wstride + (size_t)k]), x)) : k ? _mm_add_ps(acc[l][q], x) : x;
            }
        }
    }
    for (int q = 0; q < R / 4; q++) {
        __m128 a = acc[0][q], b = acc[1][q], c = acc[2][q], d = acc[3][q];
        _MM_TRANSPOSE4_PS(a, b, c, d);
        out[4 * q] = a, out[4 * q + 1] = b, out[4 * q + 2] = c, out[4 * q + 3] = d;
    }
}

/* The inverse of a 3-field load: lane l < m writes its x, y, z to the three floats at
 * (char *)p + l * stride and nothing else (SSE has no masked store): a 4x4 transpose gives
 * lane l's (x, y, z, z) in one register, stored as an 8-byte and a 4-byte store. */
#define QB_LAYER_STORE_XYZ
QB_INLINE void v_store_xyz(float *p, size_t stride, size_t m, vf x, vf y, vf z)
{
    const __m128 t0 = _mm_unpacklo_ps(x, y), t1 = _mm_unpackhi_ps(x, y); /* x0 y0 x1 y1, x2 y2 x3 y3 */
    const __m128 t2 = _mm_unpacklo_ps(z, z), t3 = _mm_unpackhi_ps(z, z); /* z0 z0 z1 z1, z2 z2 z3 z3 */
    const __m128 r[4] = {_mm_shuffle_ps(t0, t2, 0x44), _mm_shuffle_ps(t0, t2, 0xEE), _mm_shuffle_ps(t1, t3, 0x44),
                         _mm_shuffle_ps(t1, t3, 0xEE)};
    _Pragma("GCC unroll 4") for (int l = 0; l < 4; l++) {
        if ((size_t)l >= m) break;
        float *q = (float *)((char *)p + (size_t)l * stride);
        _mm_storel_pi((__m64 *)q, r[l]);
        _mm_store_ss(q + 2, _mm_movehl_ps(r[l], r[l]));
    }
}

/* Six floats a lane (v_store_xyz2): a 4x4 transpose of the first four gives lane l's floats
 * 0..3 (a 16-byte store), an unpack of the last two its floats 4, 5 in one half of a
 * register (an 8-byte store): two stores a lane, not four. */
#define QB_LAYER_STORE_XYZ2
QB_INLINE void v_store_xyz2(float *p, size_t stride, size_t m, const vf *a)
{
    const __m128 t0 = _mm_unpacklo_ps(a[0], a[1]), t1 = _mm_unpackhi_ps(a[0], a[1]);
    const __m128 t2 = _mm_unpacklo_ps(a[2], a[3]), t3 = _mm_unpackhi_ps(a[2], a[3]);
    const __m128 r[4] = {_mm_shuffle_ps(t0, t2, 0x44), _mm_shuffle_ps(t0, t2, 0xEE), _mm_shuffle_ps(t1, t3, 0x44),
                         _mm_shuffle_ps(t1, t3, 0xEE)};
    const __m128 u[2] = {_mm_unpacklo_ps(a[4], a[5]), _mm_unpackhi_ps(a[4], a[5])}; /* lanes 0 1, 2 3 */
    _Pragma("GCC unroll 4") for (int l = 0; l < 4; l++) {
        if ((size_t)l >= m) break;
        float *q = (float *)((char *)p + (size_t)l * stride);
        _mm_storeu_ps(q, r[l]);
        if (l & 1) _mm_storeh_pi((__m64 *)(q + 4), u[l >> 1]);
        else _mm_storel_pi((__m64 *)(q + 4), u[l >> 1]);
    }
}

/* QB_W packed 6-float records (a vertex's position and normal, 24 bytes) -> 6 registers: 6
 * quad loads and aos6.h's network (nothing outside the 96 bytes read). The way back stays
 * vec.h's (v_store_xyz2 of the 4 records: 2 fewer shuffles, the port SSE4.1 runs short of). */
#define QB_LAYER_LOAD_AOS6
QB_INLINE void v_load_aos6(const float *p, vf *o)
{
    __m128 q[6];
    for (int i = 0; i < 6; i++) q[i] = _mm_loadu_ps(p + 4 * i);
    QB_AOS6_TO_SOA(__m128, _mm_shuffle_ps, q, o);
}

#endif /* QBATCH_VEC_SSE41_H */
