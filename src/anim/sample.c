/*
 * Sampling: one clip at one time (lanes = tracks), one track at many times, and crowds
 * (lanes = instances, one clip or one clip an instance). The API checks, then the context's
 * executor runs the job (src/backend.h). The "3" entry points sample per-axis scales as the
 * translations of the clip's companion clip (src/anim_jobs.h), through the same executor.
 */
#include <math.h>
#include <stdio.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "checks.h"

qb_status qb_sample_cursor_create(const qb_clip *clip, qb_sample_cursor **out)
{
    if (!out) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "qb_sample_cursor_create: out is NULL");
    *out = NULL;
    if (!clip) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "qb_sample_cursor_create: clip is NULL");
    qb_sample_cursor *c = calloc(1, sizeof *c);
    float *pos = qb_aligned_alloc((clip->tracks + 16) * sizeof(float));
    if (!c || !pos) {
        free(c);
        qb_aligned_free(pos);
        return qb_fail(NULL, QB_ERR_OUT_OF_MEMORY, "qb_sample_cursor_create: out of memory");
    }
    memset(pos, 0, (clip->tracks + 16) * sizeof(float));
    c->clip = clip, c->pos = pos;
    *out = c;
    return QB_OK;
}

void qb_sample_cursor_destroy(qb_sample_cursor *cursor)
{
    if (!cursor) return;
    qb_aligned_free(cursor->pos);
    free(cursor);
}

static qb_status check_mode(qb_context *ctx, const char *fn, qb_sample_mode m)
{
    if ((unsigned)m.interp > QB_INTERP_SPLINE)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: unknown interpolation %d", fn, (int)m.interp);
    if ((unsigned)m.wrap > QB_WRAP_LOOP)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: unknown wrap mode %d", fn, (int)m.wrap);
    return QB_OK;
}

/* the mode, the output pose (rotation required; translation all three or none) */
static inline __attribute__((always_inline)) qb_status check_out(qb_context *ctx, const char *fn, qb_sample_mode m, const qb_pose_soa *o)
{
    qb_status st;
    if ((st = check_mode(ctx, fn, m))) return st;
    const qb_required req[] = {{o->rotation.x, "out.rotation.x"}, {o->rotation.y, "out.rotation.y"},
                               {o->rotation.z, "out.rotation.z"}, {o->rotation.w, "out.rotation.w"}};
    if ((st = qb_check_required(ctx, fn, req, 4))) return st;
    if (o->translation.x && (!o->translation.y || !o->translation.z))
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                       "%s: out.translation.x is set but y or z is NULL (all three or none)", fn);
    return QB_OK;
}

/* the mode and the arrays of a "3" output pose (qb_check_pose3_arrays) */
static qb_status check_out3(qb_context *ctx, const char *fn, qb_sample_mode m, const qb_pose3_soa *o)
{
    qb_status st;
    if ((st = check_mode(ctx, fn, m))) return st;
    qb_const_pose3_soa c = {{o->rotation.x, o->rotation.y, o->rotation.z, o->rotation.w},
                            {o->translation.x, o->translation.y, o->translation.z},
                            {o->scale.x, o->scale.y, o->scale.z}};
    return qb_check_pose3_arrays(ctx, fn, "out", c);
}

/* A clip with per-axis scales has no uniform scale to give: the uniform entry points refuse
 * it when asked for scales (which = "the clip" or "clips[i]"). */
static qb_status refuse_scales3(qb_context *ctx, const char *fn, const char *which)
{
    return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                   "%s: %s has per-axis scales (scales3): sample it with qb_sample_clip3 or "
                   "qb_sample_clip_instances3, or pass out.scale = NULL",
                   fn, which);
}

/* a job on `track` (lanes = instances or times: track arrays broadcast) or, with track
 * SIZE_MAX, on every track (lanes = tracks) */
static inline __attribute__((always_inline)) qb_sample_job make_job(const qb_context *ctx, const qb_clip *c, size_t track, const float *time,
                              int time_stride, qb_sample_mode m, const qb_pose_soa *o, size_t at)
{
    size_t t0 = track == SIZE_MAX ? 0 : track;
    qb_sample_job j = {.clip = c, .off = c->off + t0, .last = c->last + t0, .t_lo = c->t_lo + t0,
                       .t_hi = c->t_hi + t0, .track_stride = track == SIZE_MAX, .time = time,
                       .time_stride = time_stride, .loop = m.wrap == QB_WRAP_LOOP,
                       .duration = c->duration, .interp = m.interp, .accuracy = ctx->accuracy};
    j.out_r[0] = o->rotation.x + at, j.out_r[1] = o->rotation.y + at;
    j.out_r[2] = o->rotation.z + at, j.out_r[3] = o->rotation.w + at;
    if (o->translation.x)
        j.out_t[0] = o->translation.x + at, j.out_t[1] = o->translation.y + at,
        j.out_t[2] = o->translation.z + at;
    j.out_s = o->scale ? o->scale + at : NULL;
    return j;
}

qb_status qb_sample_clip(qb_context *ctx, const qb_clip *clip, float time, qb_sample_mode mode,
                         qb_sample_cursor *cursor, qb_pose_soa out)
{
    static const char fn[] = "qb_sample_clip";
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "%s: ctx is NULL", fn);
    qb_status st;
    const qb_required req[] = {{clip, "clip"}};
    if ((st = qb_check_required(ctx, fn, req, 1)) || (st = check_out(ctx, fn, mode, &out))) return st;
    if (cursor && cursor->clip != clip)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: the cursor belongs to another clip", fn);
    if (clip->s3 && out.scale) return refuse_scales3(ctx, fn, "the clip");
    if (ctx->check_inputs && !isfinite(time))
        return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: time %g is not finite", fn, (double)time);
    qb_sample_job j = make_job(ctx, clip, SIZE_MAX, &time, 0, mode, &out, 0);
    j.cursor = cursor ? cursor->pos : NULL;
    return ctx->exec->sample(ctx, &j, clip->tracks, 1, 0);
}

qb_status qb_track_sample(qb_context *ctx, const qb_clip *clip, size_t track, const float *times,
                          size_t n, qb_sample_mode mode, qb_pose_soa out)
{
    static const char fn[] = "qb_track_sample";
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "%s: ctx is NULL", fn);
    qb_status st;
    const qb_required req[] = {{clip, "clip"}};
    if ((st = qb_check_required(ctx, fn, req, 1))) return st;
    if (track >= clip->tracks)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: track %zu is out of range (the clip has %zu)",
                       fn, track, clip->tracks);
    if (n == 0) return QB_OK;
    if (!times) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: times is NULL with n = %zu", fn, n);
    if ((st = check_out(ctx, fn, mode, &out))) return st;
    if (clip->s3 && out.scale) return refuse_scales3(ctx, fn, "the clip");
    if (ctx->check_inputs && (st = qb_check_times(ctx, fn, times, n))) return st;
    qb_sample_job j = make_job(ctx, clip, track, times, 1, mode, &out, 0);
    return ctx->exec->sample_track(ctx, &j, n);
}

/* the checks the crowd entry points share: size, mode, outputs (out, or out3 for the "3"
 * entry point), finite times */
static qb_status check_crowd(qb_context *ctx, const char *fn, size_t tracks, const float *times, size_t instances,
                             qb_sample_mode mode, const qb_pose_soa *out, const qb_pose3_soa *out3)
{
    qb_status st;
    size_t TI; /* the product's overflow and bound without a division (slow) */
    if (__builtin_mul_overflow(instances, tracks, &TI) || TI > SIZE_MAX / 64)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %zu instances is too many", fn, instances);
    if ((st = out ? check_out(ctx, fn, mode, out) : check_out3(ctx, fn, mode, out3))) return st;
    if (ctx->check_inputs && (st = qb_check_times(ctx, fn, times, instances))) return st;
    return QB_OK;
}

/* the arguments of a one-clip crowd: ctx, clip, then (for instances > 0) times and the
 * crowd checks */
static qb_status crowd_args(qb_context *ctx, const char *fn, const qb_clip *clip, const float *times,
                            size_t instances, qb_sample_mode mode, const qb_pose_soa *out,
                            const qb_pose3_soa *out3)
{
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "%s: ctx is NULL", fn);
    qb_status st;
    const qb_required req[] = {{clip, "clip"}};
    if ((st = qb_check_required(ctx, fn, req, 1)) || instances == 0) return st;
    const qb_required req_t[] = {{times, "times"}};
    if ((st = qb_check_required(ctx, fn, req_t, 1))) return st;
    return check_crowd(ctx, fn, clip->tracks, times, instances, mode, out, out3);
}

/* instances [i0, i0 + n) of a crowd of `stride` instances playing one clip at times[0..n):
 * lanes = instances, every track, into element (track j, instance i) at j * stride + i */
static qb_status sample_instances(qb_context *ctx, const qb_clip *clip, const float *times, size_t i0, size_t n,
                                  size_t stride, qb_sample_mode mode, const qb_pose_soa *out)
{
    if (n == 1 && stride == 1) {
        /* a crowd of one: its joints fill the lanes, as qb_sample_clip's do (the same bits),
         * where the crowd's form would use one lane of each block */
        qb_sample_job j = make_job(ctx, clip, SIZE_MAX, times + i0, 0, mode, out, 0);
        return ctx->exec->sample(ctx, &j, clip->tracks, 1, 0);
    }
    qb_sample_job j = make_job(ctx, clip, 0, times, 1, mode, out, i0);
    return ctx->exec->sample(ctx, &j, n, clip->tracks, stride);
}

qb_status qb_sample_clip_instances(qb_context *ctx, const qb_clip *clip, const float *times,
                                   size_t instances, qb_sample_mode mode, qb_pose_soa out)
{
    static const char fn[] = "qb_sample_clip_instances";
    qb_status st;
    if ((st = crowd_args(ctx, fn, clip, times, instances, mode, &out, NULL)) || instances == 0) return st;
    if (clip->s3 && out.scale) return refuse_scales3(ctx, fn, "the clip");
    return sample_instances(ctx, clip, times, 0, instances, instances, mode, &out);
}

qb_status qb_sample_clips_instances(qb_context *ctx, const qb_clip *const *clips, const float *times,
                                    size_t instances, qb_sample_mode mode, qb_pose_soa out)
{
    static const char fn[] = "qb_sample_clips_instances";
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "%s: ctx is NULL", fn);
    qb_status st;
    if (instances == 0) return QB_OK;
    const qb_required req[] = {{clips, "clips"}, {times, "times"}};
    if ((st = qb_check_required(ctx, fn, req, 2))) return st;
    for (size_t i = 0; i < instances; i++)
        if (!clips[i] || clips[i]->tracks != clips[0]->tracks)
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                           clips[i] ? "%s: clips[%zu] has %zu tracks, clips[0] %zu (one skeleton)"
                                    : "%s: clips[%zu] is NULL",
                           fn, i, clips[i] ? clips[i]->tracks : 0, clips[0] ? clips[0]->tracks : 0);
    if ((st = check_crowd(ctx, fn, clips[0]->tracks, times, instances, mode, &out, NULL))) return st;
    for (size_t i = 0; out.scale && i < instances; i++)
        if (clips[i]->s3) {
            char which[48];
            snprintf(which, sizeof which, "clips[%zu]", i);
            return refuse_scales3(ctx, fn, which);
        }
    /* runs of one clip share the lanes */
    for (size_t i0 = 0, i1; i0 < instances; i0 = i1) {
        for (i1 = i0 + 1; i1 < instances && clips[i1] == clips[i0]; i1++) {
        }
        if ((st = sample_instances(ctx, clips[i0], times + i0, i0, i1 - i0, instances, mode, &out)) != QB_OK)
            return st;
    }
    return QB_OK;
}

/* ---- per-axis scales ---------------------------------------------------------------------- */

/* The clip's own sampling for a "3" output: rotations and translations as the uniform entry
 * points give them, and the uniform scale into scale.x where the clip has one. */
static qb_pose_soa own_out(const qb_clip *clip, const qb_pose3_soa *o)
{
    return (qb_pose_soa){o->rotation, o->translation, !clip->s3 && clip->has_s ? o->scale.x : NULL};
}

/* The companion's sampling: its translations are the per-axis scales. Its rotations are all
 * the identity; out.rotation serves as their scratch, since the clip's own sampling, run
 * after it, overwrites them. Every backend lerps translations the same way after an nlerp as
 * after a slerp, so the companion takes nlerp whatever the mode (identity keys need no
 * slerp); QB_INTERP_SPLINE keeps the Hermite. */
static qb_pose_soa scales_out(const qb_pose3_soa *o)
{
    return (qb_pose_soa){o->rotation, {o->scale.x, o->scale.y, o->scale.z}, NULL};
}

static qb_sample_mode scales_mode(qb_sample_mode m)
{
    return (qb_sample_mode){m.interp == QB_INTERP_SPLINE ? QB_INTERP_SPLINE : QB_INTERP_NLERP, m.wrap};
}

/* n scales after the clip's own sampling: (s, s, s) from scale.x, or (1, 1, 1) */
static void finish_scales(const qb_clip *clip, const qb_pose3_soa *o, size_t n)
{
    if (!o->scale.x || clip->s3) return;
    if (clip->has_s) {
        memcpy(o->scale.y, o->scale.x, n * sizeof(float));
        memcpy(o->scale.z, o->scale.x, n * sizeof(float));
        return;
    }
    for (size_t e = 0; e < n; e++) o->scale.x[e] = o->scale.y[e] = o->scale.z[e] = 1.0f;
}

qb_status qb_sample_clip3(qb_context *ctx, const qb_clip *clip, float time, qb_sample_mode mode,
                          qb_sample_cursor *cursor, qb_pose3_soa out)
{
    static const char fn[] = "qb_sample_clip3";
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "%s: ctx is NULL", fn);
    qb_status st;
    const qb_required req[] = {{clip, "clip"}};
    if ((st = qb_check_required(ctx, fn, req, 1)) || (st = check_out3(ctx, fn, mode, &out))) return st;
    if (cursor && cursor->clip != clip)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: the cursor belongs to another clip", fn);
    if (ctx->check_inputs && !isfinite(time))
        return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: time %g is not finite", fn, (double)time);
    /* the companion shares the clip's cursor: its key times are the clip's (clip.c), so both
     * find, and leave in the cursor, the same segments */
    if (clip->s3 && out.scale.x) {
        qb_pose_soa sc = scales_out(&out);
        qb_sample_job j = make_job(ctx, clip->s3, SIZE_MAX, &time, 0, scales_mode(mode), &sc, 0);
        j.cursor = cursor ? cursor->pos : NULL;
        if ((st = ctx->exec->sample(ctx, &j, clip->tracks, 1, 0)) != QB_OK) return st;
    }
    qb_pose_soa own = own_out(clip, &out);
    qb_sample_job j = make_job(ctx, clip, SIZE_MAX, &time, 0, mode, &own, 0);
    j.cursor = cursor ? cursor->pos : NULL;
    if ((st = ctx->exec->sample(ctx, &j, clip->tracks, 1, 0)) != QB_OK) return st;
    finish_scales(clip, &out, clip->tracks);
    return QB_OK;
}

qb_status qb_sample_clip_instances3(qb_context *ctx, const qb_clip *clip, const float *times,
                                    size_t instances, qb_sample_mode mode, qb_pose3_soa out)
{
    static const char fn[] = "qb_sample_clip_instances3";
    qb_status st;
    if ((st = crowd_args(ctx, fn, clip, times, instances, mode, NULL, &out)) || instances == 0) return st;
    if (clip->s3 && out.scale.x) {
        qb_pose_soa sc = scales_out(&out);
        if ((st = sample_instances(ctx, clip->s3, times, 0, instances, instances, scales_mode(mode), &sc)) != QB_OK)
            return st;
    }
    qb_pose_soa own = own_out(clip, &out);
    if ((st = sample_instances(ctx, clip, times, 0, instances, instances, mode, &own)) != QB_OK) return st;
    finish_scales(clip, &out, clip->tracks * instances);
    return QB_OK;
}
