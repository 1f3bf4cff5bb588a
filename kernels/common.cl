/*
 * qbatch OpenCL kernels: the vector layer (the OpenCL C twin of src/simd/vec.h and trig.h)
 * and the loop drivers. src/poly.h is prepended to these sources at build time, so the
 * polynomial coefficients live in one place; the sources are embedded into libqbatch.
 *
 * Each work-item processes QB_W consecutive elements as one vector (QB_W is chosen from the
 * device's CL_DEVICE_PREFERRED_VECTOR_WIDTH_FLOAT and passed with -D). The work-item that
 * holds the last partial vector loads and stores only the elements that exist, and runs the
 * same arithmetic on them, so element i's result does not depend on n, position or alignment.
 *
 * Accuracy does not lean on the device's ULP allowances: no native_* functions, no relaxed
 * maths, contraction off (every FMA is written out, as in the CPU kernels), fma() is correctly
 * rounded by the OpenCL spec, rsqrt() (<= 2 ulp) is refined by a Newton step, and division is
 * either correctly rounded (-cl-fp32-correctly-rounded-divide-sqrt, QB_CR_DIV) or refined, and so
 * is sqrt().
 */
#pragma OPENCL FP_CONTRACT OFF

#ifndef QB_W
#define QB_W 16
#endif

#define QB_CAT2(a, b) a##b
#define QB_CAT(a, b) QB_CAT2(a, b)

#if QB_W == 1
typedef float vf;
typedef int vm;
#define V_LOAD(p) (*(p))
#define V_STORE(p, v) (*(p) = (v))
#define AS_VF(x) as_float(x)
#define AS_VI(x) as_int(x)
#elif QB_W == 2 || QB_W == 4 || QB_W == 8 || QB_W == 16
typedef QB_CAT(float, QB_W) vf;
typedef QB_CAT(int, QB_W) vm;
#if defined(__clang__) && !defined(QB_PORTABLE_VSTORE)
/* A vector type of float alignment: one unaligned store, where some vstoreN implementations
 * split a vector into pieces (PoCL: three stores for a float16). */
typedef vf __attribute__((aligned(4))) vf_unaligned;
#define V_LOAD(p) QB_CAT(vload, QB_W)(0, p)
#define V_STORE(p, v) (*(__global vf_unaligned *)(p) = (v))
#else
#define V_LOAD(p) QB_CAT(vload, QB_W)(0, p)
#define V_STORE(p, v) QB_CAT(vstore, QB_W)(v, 0, p)
#endif
#if defined(__clang__) && defined(__has_builtin)
#if __has_builtin(__builtin_nontemporal_store)
#define QB_HAVE_NT 1
#endif
#endif
#define AS_VF(x) QB_CAT(as_float, QB_W)(x)
#define AS_VI(x) QB_CAT(as_int, QB_W)(x)
#else
#error "QB_W must be 1, 2, 4, 8 or 16"
#endif

/* lane access for the tail and the AoS (de)interleave */
typedef union {
    vf v;
    float s[QB_W];
} vf_lanes;

#define QB_INLINE static inline
/* loops over components: unrolled, or PoCL keeps the arrays of vectors on the stack */
#define QB_UNROLL _Pragma("unroll")

/* A whole-vector store; with nt (a call whose outputs cannot stay in cache) a streaming store
 * where the address is vector-aligned. Only how the bytes travel differs, never their value. */
QB_INLINE void v_store_w(__global float *p, vf v, int nt)
{
#ifdef QB_HAVE_NT
    if (nt && ((ulong)p & (sizeof(vf) - 1)) == 0) {
        __builtin_nontemporal_store(v, (__global vf *)p);
        return;
    }
#endif
    V_STORE(p, v);
}

QB_INLINE vf v_set1(float a) { return (vf)(a); }
QB_INLINE vf v_add(vf a, vf b) { return a + b; }
QB_INLINE vf v_sub(vf a, vf b) { return a - b; }
QB_INLINE vf v_mul(vf a, vf b) { return a * b; }
QB_INLINE vf v_fma(vf a, vf b, vf c) { return fma(a, b, c); }  /* a b + c */
QB_INLINE vf v_fms(vf a, vf b, vf c) { return fma(a, b, -c); } /* a b - c */
QB_INLINE vf v_fnma(vf a, vf b, vf c) { return fma(-a, b, c); } /* c - a b */
QB_INLINE vf v_max(vf a, vf b) { return fmax(a, b); }
QB_INLINE vf v_min(vf a, vf b) { return fmin(a, b); }
QB_INLINE vf v_floor(vf a) { return floor(a); }
/* Nearest integer, ties to even. rint() is a software sequence in some OpenCL libraries (PoCL's
 * is ~15 instructions, and the slerp kernel rounds three times): adding and subtracting
 * 1.5 * 2^23 rounds in the addition itself for |a| < 2^22 (FP_CONTRACT is off, so the two
 * stay two roundings), and larger floats are integers already. */
QB_INLINE vf v_round(vf a)
{
    const vf magic = v_set1(12582912.0f);
    vf r = (a + magic) - magic;
    return select(a, r, fabs(a) < v_set1(4194304.0f));
}
QB_INLINE vf v_and(vf a, vf b) { return AS_VF(AS_VI(a) & AS_VI(b)); }
QB_INLINE vf v_xor(vf a, vf b) { return AS_VF(AS_VI(a) ^ AS_VI(b)); }
QB_INLINE vf v_signmask(void) { return AS_VF((vm)((int)0x80000000)); }

/* 1/sqrt(a) to about 1 ulp: rsqrt (<= 2 ulp by the spec) and one Newton step, written as in
 * the CPU kernels, y + y (1 - a y^2) / 2. */
QB_INLINE vf v_rsqrt(vf a)
{
    vf y = rsqrt(a);
    vf e = v_fnma(v_mul(a, y), y, v_set1(1.0f));
    return v_fma(v_mul(y, v_set1(0.5f)), e, y);
}

#ifdef QB_CR_DIV
QB_INLINE vf v_div(vf a, vf b) { return a / b; } /* built with correctly rounded division */
#else
/* a / b <= 2.5 ulp by the spec; one residual step brings it to about half an ulp */
QB_INLINE vf v_div(vf a, vf b)
{
    vf q = a / b;
    vf r = v_fnma(q, b, a);
    return v_add(q, r / b);
}
#endif

#ifdef QB_CR_DIV
QB_INLINE vf v_sqrt(vf a) { return sqrt(a); } /* correctly rounded, as division */
#else
/* sqrt() <= 3 ulp by the spec: one Heron step on its FMA residual, s + (a - s^2) / (2s),
 * brings it to about half an ulp (a = 0 stays 0) */
QB_INLINE vf v_sqrt(vf a)
{
    vf s = sqrt(a);
    vf r = v_fnma(s, s, a);
    return select(s, v_add(s, v_div(r, v_add(s, s))), s > v_set1(0.0f));
}
#endif

/* masks: a comparison gives -1 (vector) or 1 (scalar) where true, 0 where false */
#define v_lt(a, b) ((a) < (b))
#define v_gt(a, b) ((a) > (b))
#define v_eq(a, b) ((a) == (b))
#define v_mand(a, b) ((a) & (b))
#define v_mor(a, b) ((a) | (b))
#define v_mnot(a) ((a) == 0)
/* m ? a : b, lane by lane */
#define v_sel(m, a, b) select((b), (a), (m))
#if QB_W == 1
#define v_all(m) ((m) != 0)
#define v_any(m) ((m) != 0)
#else
#define v_all(m) all(m)
#define v_any(m) any(m)
#endif



/* ---- turns by quarter turns (trig.h's helpers come from src/simd/trig.h itself) ---- */

/* (c, s) = (cos, sin)(psi + k pi/2) from c = cos psi, s = sin psi, integer-valued k */
QB_INLINE void v_quadrant(vf k, vf *c, vf *s)
{
    vf h = v_round(v_mul(k, v_set1(0.5f)));
    vf r = v_fnma(v_set1(2.0f), h, k);
    vm odd = v_mnot(v_eq(r, v_set1(0.0f)));
    vf c1 = v_sel(odd, v_mul(v_xor(r, v_signmask()), *s), *c);
    vf s1 = v_sel(odd, v_mul(r, *c), *s);
    vf hh = v_mul(h, v_set1(0.5f));
    vm halfturn = v_mnot(v_eq(hh, v_round(hh)));
    vf flip = v_sel(halfturn, v_signmask(), v_set1(0.0f));
    *c = v_xor(c1, flip);
    *s = v_xor(s1, flip);
}


/* ---- loads and stores ---------------------------------------------------------------------- */

/* Lanes [0, m) from p, the rest zero; m < QB_W. Nothing past p[m - 1] is touched. */
QB_INLINE vf v_load_n(__global const float *p, int m)
{
    vf_lanes u;
    u.v = v_set1(0.0f);
    #pragma unroll
    for (int j = 0; j < QB_W; j++)
        if (j < m) u.s[j] = p[j];
    return u.v;
}
QB_INLINE void v_store_n(__global float *p, vf a, int m)
{
    vf_lanes u;
    u.v = a;
    #pragma unroll
    for (int j = 0; j < QB_W; j++)
        if (j < m) p[j] = u.s[j];
}

#if QB_W == 16
/* whole vectors of 16 elements: four (or three) vload16 and swizzles */
QB_INLINE void v_load_aos4_16(__global const float *p, vf *o)
{
    float16 r0 = vload16(0, p), r1 = vload16(1, p), r2 = vload16(2, p), r3 = vload16(3, p);
    o[0] = (float16)(r0.s048c, r1.s048c, r2.s048c, r3.s048c);
    o[1] = (float16)(r0.s159d, r1.s159d, r2.s159d, r3.s159d);
    o[2] = (float16)(r0.s26ae, r1.s26ae, r2.s26ae, r3.s26ae);
    o[3] = (float16)(r0.s37bf, r1.s37bf, r2.s37bf, r3.s37bf);
}
QB_INLINE void v_load_aos3_16(__global const float *p, vf *o)
{
    float16 r0 = vload16(0, p), r1 = vload16(1, p), r2 = vload16(2, p);
    o[0] = (float16)(r0.s0369, r0.scf, r1.s258b, r1.se, r2.s147a, r2.sd);
    o[1] = (float16)(r0.s147a, r0.sd, r1.s0369, r1.scf, r2.s258b, r2.se);
    o[2] = (float16)(r0.s258b, r0.se, r1.s147a, r1.sd, r2.s0369, r2.scf);
}
#define QB_Q4(i) x.s##i, y.s##i, z.s##i, w.s##i
QB_INLINE void v_store_aos4_16(__global float *p, const vf *v, int nt)
{
    float16 x = v[0], y = v[1], z = v[2], w = v[3];
    v_store_w(p + 0, (float16)(QB_Q4(0), QB_Q4(1), QB_Q4(2), QB_Q4(3)), nt);
    v_store_w(p + 16, (float16)(QB_Q4(4), QB_Q4(5), QB_Q4(6), QB_Q4(7)), nt);
    v_store_w(p + 32, (float16)(QB_Q4(8), QB_Q4(9), QB_Q4(a), QB_Q4(b)), nt);
    v_store_w(p + 48, (float16)(QB_Q4(c), QB_Q4(d), QB_Q4(e), QB_Q4(f)), nt);
}
#define QB_P3(i) x.s##i, y.s##i, z.s##i
QB_INLINE void v_store_aos3_16(__global float *p, const vf *v, int nt)
{
    float16 x = v[0], y = v[1], z = v[2];
    v_store_w(p + 0, (float16)(QB_P3(0), QB_P3(1), QB_P3(2), QB_P3(3), QB_P3(4), x.s5), nt);
    v_store_w(p + 16, (float16)(y.s5, z.s5, QB_P3(6), QB_P3(7), QB_P3(8), QB_P3(9), x.sa, y.sa), nt);
    v_store_w(p + 32, (float16)(z.sa, QB_P3(b), QB_P3(c), QB_P3(d), QB_P3(e), QB_P3(f)), nt);
}
#endif

/* Deinterleave m <= QB_W elements of `comps` floats each (4: quaternions, 3: points). */
QB_INLINE void v_load_aos(__global const float *p, int m, int comps, vf *out)
{
#if QB_W == 16
    if (m == QB_W) {
        if (comps == 4) v_load_aos4_16(p, out);
        else v_load_aos3_16(p, out);
        return;
    }
#endif
    vf_lanes u[4];
    #pragma unroll
    for (int c = 0; c < 4; c++) u[c].v = v_set1(0.0f);
    if (m == QB_W) {
        #pragma unroll
        for (int j = 0; j < QB_W; j++)
            #pragma unroll
            for (int c = 0; c < comps; c++) u[c].s[j] = p[comps * j + c];
    } else {
        #pragma unroll
        for (int j = 0; j < QB_W; j++)
            if (j < m)
                #pragma unroll
                for (int c = 0; c < comps; c++) u[c].s[j] = p[comps * j + c];
    }
    #pragma unroll
    for (int c = 0; c < comps; c++) out[c] = u[c].v;
}
QB_INLINE void v_store_aos(__global float *p, int m, int comps, const vf *in, int nt)
{
#if QB_W == 16
    if (m == QB_W) {
        if (comps == 4) v_store_aos4_16(p, in, nt);
        else v_store_aos3_16(p, in, nt);
        return;
    }
#endif
    vf_lanes u[4];
    #pragma unroll
    for (int c = 0; c < comps; c++) u[c].v = in[c];
    if (m == QB_W) {
        #pragma unroll
        for (int j = 0; j < QB_W; j++)
            #pragma unroll
            for (int c = 0; c < comps; c++) p[comps * j + c] = u[c].s[j];
    } else {
        #pragma unroll
        for (int j = 0; j < QB_W; j++)
            if (j < m)
                #pragma unroll
                for (int c = 0; c < comps; c++) p[comps * j + c] = u[c].s[j];
    }
}

/* ---- loop drivers ---------------------------------------------------------------------------- */

/* Every kernel has the same signature: up to 9 input and 9 output streams (unused ones are
 * NULL) and the element count. Work-item g holds elements [g QB_W, g QB_W + QB_W). */
#define QB_ARGS                                                                                \
    __global const float *i0, __global const float *i1, __global const float *i2,             \
        __global const float *i3, __global const float *i4, __global const float *i5,         \
        __global const float *i6, __global const float *i7, __global const float *i8,         \
        __global float *o0, __global float *o1, __global float *o2, __global float *o3,       \
        __global float *o4, __global float *o5, __global float *o6, __global float *o7,       \
        __global float *o8, const ulong n, const int nt

#define QB_PROLOGUE                                                                            \
    __global const float *ip[9] = {i0, i1, i2, i3, i4, i5, i6, i7, i8};                       \
    __global float *op[9] = {o0, o1, o2, o3, o4, o5, o6, o7, o8};                             \
    const ulong base = (ulong)get_global_id(0) * QB_W;                                        \
    if (base >= n) return;                                                                     \
    const int m = n - base >= QB_W ? QB_W : (int)(n - base);

/* All streams SoA (stride 1). */
#define QB_SOA_KERNEL(name, NIN, NOUT, body)                                                   \
    __kernel void name(QB_ARGS)                                                                \
    {                                                                                          \
        QB_PROLOGUE                                                                            \
        vf in[NIN], out[NOUT];                                                                 \
        if (m == QB_W) {                                                                       \
            _Pragma("unroll") for (int k = 0; k < NIN; k++) in[k] = V_LOAD(ip[k] + base);                        \
        } else {                                                                               \
            _Pragma("unroll") for (int k = 0; k < NIN; k++) in[k] = v_load_n(ip[k] + base, m);                   \
        }                                                                                      \
        body(in, out);                                                                         \
        if (m == QB_W) {                                                                       \
            _Pragma("unroll") for (int k = 0; k < NOUT; k++) v_store_w(op[k] + base, out[k], nt);                      \
        } else {                                                                               \
            _Pragma("unroll") for (int k = 0; k < NOUT; k++) v_store_n(op[k] + base, out[k], m);                 \
        }                                                                                      \
    }

/* AoS interpolation: q0 (stride 4), q1 (stride 4), t (stride 1) -> out (stride 4). */
#define QB_AOS_QQT_KERNEL(name, body)                                                          \
    __kernel void name(QB_ARGS)                                                                \
    {                                                                                          \
        QB_PROLOGUE                                                                            \
        vf in[9], out[4];                                                                      \
        v_load_aos(ip[0] + 4 * base, m, 4, in);                                                \
        v_load_aos(ip[1] + 4 * base, m, 4, in + 4);                                            \
        in[8] = m == QB_W ? V_LOAD(ip[2] + base) : v_load_n(ip[2] + base, m);                  \
        body(in, out);                                                                         \
        v_store_aos(op[0] + 4 * base, m, 4, out, nt);                                              \
    }

/* AoS rotation: q (stride 4), p (stride 3) -> out (stride 3). */
#define QB_AOS_QP_KERNEL(name, body)                                                           \
    __kernel void name(QB_ARGS)                                                                \
    {                                                                                          \
        QB_PROLOGUE                                                                            \
        vf in[7], out[3];                                                                      \
        v_load_aos(ip[0] + 4 * base, m, 4, in);                                                \
        v_load_aos(ip[1] + 3 * base, m, 3, in + 4);                                            \
        body(in, out);                                                                         \
        v_store_aos(op[0] + 3 * base, m, 3, out, nt);                                              \
    }
