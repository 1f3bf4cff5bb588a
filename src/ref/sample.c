/*
 * Reference clip sampling: per lane, the key segment by binary search (the largest key k
 * with time[k] <= t, t wrapped and clamped as in src/anim_jobs.h), the fraction in float (shared with
 * the SIMD kernels, so that every backend interpolates the same two keys by the same
 * fraction), and the interpolation in double, rounded once (the spline's from its float
 * segment records, spline.c).
 */
#include <math.h>

#include "ref.h"

/* component e of keys a0 and a1 interpolated at a, in double, rounded once */
static float lerp_key(const qb_clip *c, size_t a0, size_t a1, float a, int e)
{
    double p0 = QB_KEY(c, a0, e), p1 = QB_KEY(c, a1, e);
    return (float)(p0 + (double)a * (p1 - p0));
}

void qb_ref_anim_sample(const qb_sample_job *j, size_t n)
{
    const qb_clip *c = j->clip;
    for (size_t i = 0; i < n; i++) {
        size_t ti = j->track_stride ? i : 0;
        size_t off = (size_t)j->off[ti], last = (size_t)j->last[ti];
        float t = qb_anim_wrap_time(j->time[j->time_stride ? i : 0], j->loop, j->duration,
                                    j->t_lo[ti], j->t_hi[ti]);
        size_t k0 = qb_anim_find_key(c->time, off, last, t);
        size_t k1 = k0 < last ? k0 + 1 : k0;
        if (j->cursor) j->cursor[i] = (float)k0;
        float a = qb_anim_alpha(t, c->time[off + k0], c->time[off + k1]);
        size_t a0 = off + k0, a1 = off + k1;
        if (j->interp == QB_INTERP_SPLINE) {
            double r[4], tr[3], sc;
            qb_ref_spline_eval(c, a0, a1, a, r, tr, &sc);
            for (int k = 0; k < 4; k++) j->out_r[k][i] = (float)r[k];
            if (j->out_t[0])
                for (int k = 0; k < 3; k++) j->out_t[k][i] = (float)tr[k];
            if (j->out_s) j->out_s[i] = (float)sc;
            continue;
        }
        if (j->interp == QB_INTERP_SLERP) {
            float q0[4], q1[4], out[4];
            for (int k = 0; k < 4; k++) q0[k] = QB_KEY(c, a0, k), q1[k] = QB_KEY(c, a1, k);
            qb_streams s = {{&q0[0], &q0[1], &q0[2], &q0[3], &q1[0], &q1[1], &q1[2], &q1[3], &a},
                            {&out[0], &out[1], &out[2], &out[3]}};
            if (j->accuracy == QB_ACCURACY_FAST) qb_ref_slerp_fast(&s, 1);
            else qb_ref_slerp_high(&s, 1);
            for (int k = 0; k < 4; k++) j->out_r[k][i] = out[k];
        } else {
            /* nlerp: keys are pre-flipped into one hemisphere, so no sign test here */
            double r[4], nn = 0;
            for (int k = 0; k < 4; k++) {
                double p0 = QB_KEY(c, a0, k), p1 = QB_KEY(c, a1, k);
                r[k] = p0 + (double)a * (p1 - p0);
                nn += r[k] * r[k];
            }
            double inv = 1.0 / sqrt(nn);
            for (int k = 0; k < 4; k++) j->out_r[k][i] = (float)(r[k] * inv);
        }
        /* translations and scale (0 0 0 and 1 in the records where the clip has none) */
        if (j->out_t[0])
            for (int k = 0; k < 3; k++) j->out_t[k][i] = lerp_key(c, a0, a1, a, 4 + k);
        if (j->out_s) j->out_s[i] = lerp_key(c, a0, a1, a, 7);
    }
}
