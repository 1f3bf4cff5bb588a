/*
 * Clip sampling on OpenCL: one lane a work-item, in the animation program (QB_W = 1). A lane
 * is (i, j), i < n on the first dimension, j on the second: it samples track
 * tbase + i track_stride + j at time times[i time_stride] into element i + j ostride of the
 * outputs. qb_sample_clip is (tracks, 1), qb_track_sample (times, 1), a crowd (instances,
 * tracks). The search follows src/simd/anim/sample.c (the cursor's segment or the next, verified,
 * else the branchless binary search from P), the maths after it is src/simd/anim/sample.h and
 * src/simd/slerp.h, the CPU kernels' own.
 * Clip arrays are byte offsets co into the clip's buffer: time, rec, spl, off, last, t_lo, t_hi.
 * Outputs: rotation x y z w, translation x y z, scale, byte offsets oo; has_out bit 0
 * translations, bit 1 scales (the clip's own: cflags bit 0 has_t, bit 1 has_s).
 */
#define QB_CLIP(k) ((global const float *)(cb + co.s##k))
/* the host's constants (src/anim_jobs.h, include/qbatch; src/opencl/anim.c asserts them) */
#define QB_KEY_RECORD 8
#define QB_SPLINE_RECORD 24
#define QB_CL_INTERP_SLERP 1
#define QB_CL_INTERP_SPLINE 2
#define QB_CL_ACCURACY_FAST 1

kernel void qb_sample(global const char *cb, ulong8 co, uint tbase, int track_stride, ulong n,
                      global const float *times, int time_stride, int loop, float duration, int interp,
                      int accuracy, float P, uint maxk, int cflags, global float *cursor, global char *o0,
                      global char *o1, global char *o2, global char *o3, global char *o4, global char *o5,
                      global char *o6, global char *o7, ulong8 oo, ulong ostride, int has_out)
{
    size_t i = get_global_id(0), jj = get_global_id(1);
    if (i >= n) return;
    global const float *T = QB_CLIP(0), *REC = QB_CLIP(1), *SPL = QB_CLIP(2);
    size_t tr = tbase + i * (size_t)track_stride + jj;
    vf off = QB_CLIP(3)[tr], last = QB_CLIP(4)[tr];
    vf t = sample_wrap(times[i * (size_t)time_stride], QB_CLIP(5)[tr], QB_CLIP(6)[tr], loop, duration);

    vf pos = 0.0f;
    int found = 0;
    if (cursor) {
        pos = v_max(v_min(cursor[i], last), 0.0f);
        vf t0 = T[(size_t)(off + pos)], n1 = v_min(pos + 1.0f, last), t1 = T[(size_t)(off + n1)];
        if (t1 <= t && pos < last) pos = n1, t0 = t1; /* one step forward */
        n1 = v_min(pos + 1.0f, last);
        t1 = T[(size_t)(off + n1)];
        found = t0 <= t && (pos == last || t1 > t);
    }
    if (!found) {
        pos = 0.0f;
        for (float s = P; s >= 1.0f; s *= 0.5f) {
            vf cand = v_min(pos + s, last);
            if (T[(size_t)(off + cand)] <= t) pos = cand;
        }
    }
    if (cursor) cursor[i] = pos;
    uint k0i = min((uint)(off + pos), maxk), k1i = min((uint)(off + v_min(pos + 1.0f, last)), maxk);
    vf t0 = T[k0i], t1 = T[k1i];
    vf a = t1 > t0 ? v_div(t - t0, t1 - t0) : 0.0f;

    vf k0[8], k1[8], r[4], tt[3], sc;
    QB_UNROLL for (int e = 0; e < 8; e++) k0[e] = REC[(size_t)k0i * QB_KEY_RECORD + e], k1[e] = REC[(size_t)k1i * QB_KEY_RECORD + e];
    int has_t = cflags & 1, has_s = (cflags >> 1) & 1;
    if (interp == QB_CL_INTERP_SPLINE) {
        vf A[12], B[12];
        QB_UNROLL for (int e = 0; e < 12; e++)
            A[e] = SPL[(size_t)k0i * QB_SPLINE_RECORD + e], B[e] = SPL[(size_t)k0i * QB_SPLINE_RECORD + 12 + e];
        sample_spline(a, k0, k1, A, B, has_t, has_s, r, tt, &sc);
    } else {
        if (interp == QB_CL_INTERP_SLERP) {
            vf in[9];
            QB_UNROLL for (int e = 0; e < 4; e++) in[e] = k0[e], in[4 + e] = k1[e];
            in[8] = a;
            if (accuracy == QB_CL_ACCURACY_FAST) slerp_fast_body(in, r);
            else slerp_high_body(in, r);
        } else {
            sample_nlerp(a, k0, k1, r);
        }
        QB_UNROLL for (int e = 0; e < 3; e++) tt[e] = has_t ? sample_lerp(a, k0[4 + e], k1[4 + e]) : 0.0f;
        sc = has_s ? sample_lerp(a, k0[7], k1[7]) : 1.0f;
    }
    size_t e = i + jj * ostride;
#define QB_SOUT(k) ((global float *)(o##k + oo.s##k))[e]
    QB_SOUT(0) = r[0], QB_SOUT(1) = r[1], QB_SOUT(2) = r[2], QB_SOUT(3) = r[3];
    if (has_out & 1) QB_SOUT(4) = tt[0], QB_SOUT(5) = tt[1], QB_SOUT(6) = tt[2];
    if (has_out & 2) QB_SOUT(7) = sc;
#undef QB_SOUT
}
