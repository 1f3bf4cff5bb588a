/*
 * SIMD clip sampling, written once against vec.h and compiled per ISA. Lanes are tracks (a
 * whole clip at one time) or times (one track at many times), see qb_sample_job.
 *
 * Per lane: the time is wrapped and clamped exactly as qb_anim_wrap_time does (same
 * operations, each rounded once), the key segment is the largest k with time[k] <= t, found
 *   - from the cursor when it is given: the cursor's segment, or the next one, verified
 *     against the key times (forward playback at 60 Hz rarely moves more than one key);
 *   - otherwise (or where the cursor misses) by a branchless binary search over the lanes:
 *     pos += s where time[off + min(pos + s, last)] <= t, for s = P, P/2, ..., 1 with P the
 *     largest power of two <= the clip's longest track; the min() makes steps past a track's
 *     end land on its last key, which is the answer whenever they are taken.
 * The fraction is (t - t0) / (t1 - t0) as in src/anim_jobs.h, the two keys are read as records (one
 * load a key and lane, then a transpose; key indices are exact floats), and the rotation is
 * nlerp'd here, evaluated as the spline (spline_block), or handed, through a small scratch
 * buffer, to this ISA's slerp kernel (src/simd/slerp.c).
 */
#include "../../anim_jobs.h"
#include "../../ops.h"
#include "sample.h"
#include "../vec.h"

void QB_FN(slerp_high)(const qb_streams *s, size_t n);
void QB_FN(slerp_fast)(const qb_streams *s, size_t n);

#define QB_SAMPLE_CHUNK 256

QB_INLINE vf ld_s(const float *p, int stride, size_t i, size_t m)
{
    if (!stride) return v_set1(p[0]);
    return m == QB_W ? v_load(p + i) : v_load_n(p + i, m);
}

QB_INLINE void st_n(float *p, size_t i, size_t m, vf a)
{
    if (m == QB_W) v_store(p + i, a);
    else v_store_n(p + i, a, m);
}

/* the binary search of the header comment, all lanes */
QB_INLINE vf bsearch_lanes(const float *time, vf off, vf last, vf t, float P, size_t m)
{
    vf pos = v_set1(0.0f);
    for (float s = P; s >= 1.0f; s *= 0.5f) {
        vf cand = v_min(v_add(pos, v_set1(s)), last);
        vf tc = v_gather_n(time, v_add(off, cand), m);
        pos = v_sel(v_le_(tc, t), cand, pos);
    }
    return pos;
}

/* QB_INTERP_SPLINE for lanes [i, i + m): src/simd/anim/sample.h's evaluation, stored */
QB_INLINE void spline_block(const qb_sample_job *j, size_t i, size_t m, vf u, const vf *k0, const vf *k1,
                            const vf *A, const vf *B)
{
    const qb_clip *c = j->clip;
    vf r[4], t[3], sc;
    sample_spline(u, k0, k1, A, B, c->has_t, c->has_s, r, t, &sc);
    for (int e = 0; e < 4; e++) st_n(j->out_r[e], i, m, r[e]);
    if (j->out_t[0])
        for (int e = 0; e < 3; e++) st_n(j->out_t[e], i, m, t[e]);
    if (j->out_s) st_n(j->out_s, i, m, sc);
}

QB_INLINE void sample_block(const qb_sample_job *j, size_t i, size_t m, float P, float *const *scr,
                            size_t si)
{
    const qb_clip *c = j->clip;
    vf zero = v_set1(0.0f), one = v_set1(1.0f);
    vf off = ld_s(j->off, j->track_stride, i, m), last = ld_s(j->last, j->track_stride, i, m);
    vf lo = ld_s(j->t_lo, j->track_stride, i, m), hi = ld_s(j->t_hi, j->track_stride, i, m);
    vf t = ld_s(j->time, j->time_stride, i, m);
    t = sample_wrap(t, lo, hi, j->loop, j->duration);
    unsigned lanes = m >= 32 ? ~0u : (1u << m) - 1u;

    vf pos, ct0 = zero, ct1 = zero;
    int have_t = 0; /* the cursor path already holds the segment's key times */
    if (j->cursor) {
        pos = v_max(v_min(ld_s(j->cursor, 1, i, m), last), zero);
        vf t0 = v_gather_n(c->time, v_add(off, pos), m);
        vf n1 = v_min(v_add(pos, one), last);
        vf t1 = v_gather_n(c->time, v_add(off, n1), m);
        /* one step forward where the next key is already passed */
        vm fwd = v_mand(v_le_(t1, t), v_lt(pos, last));
        pos = v_sel(fwd, n1, pos);
        t0 = v_sel(fwd, t1, t0);
        n1 = v_min(v_add(pos, one), last);
        t1 = v_gather_n(c->time, v_add(off, n1), m);
        vm ok = v_mand(v_le_(t0, t), v_mor(v_eq(pos, last), v_gt(t1, t)));
        if ((v_mask_bits(ok) & lanes) != lanes) pos = v_sel(ok, pos, bsearch_lanes(c->time, off, last, t, P, m));
        else ct0 = t0, ct1 = t1, have_t = 1;
    } else {
        pos = bsearch_lanes(c->time, off, last, t, P, m);
    }
    if (j->cursor) st_n(j->cursor, i, m, pos);

    vf i0 = v_add(off, pos), i1 = v_add(off, v_min(v_add(pos, one), last));
    vf t0 = have_t ? ct0 : v_gather_n(c->time, i0, m), t1 = have_t ? ct1 : v_gather_n(c->time, i1, m);
    vf a = v_sel(v_gt(t1, t0), v_div(v_sub(t, t0), v_sub(t1, t0)), zero);

    /* the two keys, each one record load a lane, transposed into lane order (v_blend_records
     * unweighted), instead of gathering each component: a 16-lane gather
     * costs about 14 cycles on Zen 5, and a key has 8 components */
    uint32_t r0[QB_W], r1[QB_W], rs[QB_W];
    const unsigned maxk = (unsigned)(c->keys - 1); /* clamped: no index reads outside the records */
    v_rec_offsets_v(i0, maxk, QB_KEY_RECORD, r0), v_rec_offsets_v(i1, maxk, QB_KEY_RECORD, r1);
    vf k0[QB_KEY_RECORD], k1[QB_KEY_RECORD];
    v_blend_records(c->rec, r0, 1, NULL, 0, 1, QB_KEY_RECORD, m, k0);
    v_blend_records(c->rec, r1, 1, NULL, 0, 1, QB_KEY_RECORD, m, k1);
    const vf *q0 = k0, *q1 = k1;
    if (j->interp == QB_INTERP_SPLINE) {
        vf A[12], B[12]; /* i0's segment record */
        v_rec_offsets_v(i0, maxk, QB_SPLINE_RECORD, rs);
        v_blend_records(c->spl, rs, 1, NULL, 0, 1, 12, m, A);
        v_blend_records(c->spl + 12, rs, 1, NULL, 0, 1, 12, m, B);
        spline_block(j, i, m, a, k0, k1, A, B);
        return;
    }
    if (scr) {
        for (int k = 0; k < 4; k++) st_n(scr[k], si, m, q0[k]), st_n(scr[4 + k], si, m, q1[k]);
        st_n(scr[8], si, m, a);
    } else {
        /* nlerp: keys are pre-flipped into one hemisphere at build time */
        vf r[4];
        sample_nlerp(a, q0, q1, r);
        for (int k = 0; k < 4; k++) st_n(j->out_r[k], i, m, r[k]);
    }
    /* translations and scale: records hold 0 0 0 1 where a clip has none */
    if (j->out_t[0])
        for (int k = 0; k < 3; k++) st_n(j->out_t[k], i, m, c->has_t ? sample_lerp(a, k0[4 + k], k1[4 + k]) : zero);
    if (j->out_s) st_n(j->out_s, i, m, c->has_s ? sample_lerp(a, k0[7], k1[7]) : one);
}

void QB_FN(anim_sample)(const qb_sample_job *j, size_t n)
{
    float P = 0.0f;
    if (j->clip->max_last >= 1.0f) {
        P = 1.0f;
        while (P * 2.0f <= j->clip->max_last) P *= 2.0f;
    }
    if (j->interp != QB_INTERP_SLERP) {
        size_t i = 0;
        for (; i + QB_W <= n; i += QB_W) sample_block(j, i, QB_W, P, NULL, 0);
        if (i < n) sample_block(j, i, n - i, P, NULL, 0);
        return;
    }
    /* slerp: keys and fractions through an L1-sized scratch into the slerp kernel */
    float buf[9][QB_SAMPLE_CHUNK] __attribute__((aligned(64)));
    float *scr[9];
    for (int k = 0; k < 9; k++) scr[k] = buf[k];
    for (size_t at = 0; at < n; at += QB_SAMPLE_CHUNK) {
        size_t cn = n - at < QB_SAMPLE_CHUNK ? n - at : QB_SAMPLE_CHUNK, i = 0;
        for (; i + QB_W <= cn; i += QB_W) sample_block(j, at + i, QB_W, P, scr, i);
        if (i < cn) sample_block(j, at + i, cn - i, P, scr, i);
        qb_streams s;
        for (int k = 0; k < 9; k++) s.in[k] = scr[k];
        for (int k = 0; k < 4; k++) s.out[k] = j->out_r[k] + at;
        if (j->accuracy == QB_ACCURACY_FAST) QB_FN(slerp_fast)(&s, cn);
        else QB_FN(slerp_high)(&s, cn);
    }
}
