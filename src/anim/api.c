/*
 * The animation API: argument and input validation (messages name the track and key, joint,
 * or vertex and influence), clip building, the split of work across threads, and the call
 * into the context's animation table (src/anim/anim.h).
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "../context.h"
#include "anim.h"
#include "palette.h"
#include "../opencl/opencl.h"

#ifdef _OPENMP
#include <omp.h>
#endif

/* below this many vertices (instances) per thread a parallel region costs more than it saves */
#define QB_ANIM_PAR_MIN 4096
/* from this many vertices on (72 MB of SoA streams with 4 influences and normals, beyond the
 * last-level cache), skinning prefetches its streams in software; below, the prefetches only
 * cost issue slots (AoS vertices at 100,000: 6.3 -> 7.3 ns a vertex with them) */
#define QB_SKIN_PREFETCH_MIN (1u << 20)
/* from this many vertices on, aligned SoA outputs take streaming stores (24 MB of outputs) */
#define QB_SKIN_STREAM_MIN (1u << 20)

/*
 * The table of the context's backend. QB_BACKEND_OPENCL runs sampling, batched local to model
 * and skinning on the device (src/opencl/anim.c); its single-instance local to model (a serial
 * chain) runs the best CPU table (documented in docs/opencl.md).
 */
static const qb_anim_table *anim_table(const qb_context *ctx)
{
    qb_backend b = ctx->backend == QB_BACKEND_OPENCL ? qb_backend_best() : ctx->backend;
    switch (b) {
#ifdef QB_HAVE_X86_SIMD
    case QB_BACKEND_SSE41: return &qb_anim_table_sse41;
    case QB_BACKEND_AVX2: return &qb_anim_table_avx2;
    case QB_BACKEND_AVX512: return &qb_anim_table_avx512;
#endif
    default: return &qb_anim_table_scalar;
    }
}

#define CTX_CHECK(fn)                                                                        \
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, fn ": ctx is NULL")

/* ---- clips ------------------------------------------------------------------------------- */

qb_status qb_clip_create(qb_context *ctx, const qb_track_desc *tracks, size_t track_count,
                         float duration, qb_clip **out)
{
    CTX_CHECK("qb_clip_create");
    if (!out) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "qb_clip_create: out is NULL");
    *out = NULL;
    if (!tracks || track_count == 0)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "qb_clip_create: %s",
                       tracks ? "track_count is 0" : "tracks is NULL");
    if (!isfinite(duration) || duration < 0)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                       "qb_clip_create: duration %g is negative or not finite", (double)duration);
    size_t keys = 0;
    int has_t = 0, has_s = 0;
    float latest = 0;
    for (size_t j = 0; j < track_count; j++) {
        const qb_track_desc *d = &tracks[j];
        if (d->key_count == 0)
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "qb_clip_create: track %zu has no keys", j);
        if (!d->times || !d->rotations)
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "qb_clip_create: track %zu: %s is NULL", j,
                           d->times ? "rotations" : "times");
        if (d->key_count > QB_ANIM_MAX_KEYS - keys)
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                           "qb_clip_create: more than %u keys in all (track %zu)", QB_ANIM_MAX_KEYS, j);
        keys += d->key_count;
        has_t |= d->translations != NULL;
        has_s |= d->scales != NULL;
        for (size_t k = 0; k < d->key_count; k++) {
            float t = d->times[k];
            if (!isfinite(t))
                return qb_fail(ctx, QB_ERR_INVALID_INPUT, "qb_clip_create: track %zu key %zu: time is not finite", j, k);
            if (k && !(t > d->times[k - 1]))
                return qb_fail(ctx, QB_ERR_INVALID_INPUT,
                               "qb_clip_create: track %zu key %zu: time %.9g is %s the previous key's %.9g",
                               j, k, (double)t, t == d->times[k - 1] ? "equal to" : "before",
                               (double)d->times[k - 1]);
            const float *q = d->rotations + 4 * k;
            double nn = 0;
            for (int c = 0; c < 4; c++) {
                if (!isfinite(q[c]))
                    return qb_fail(ctx, QB_ERR_INVALID_INPUT, "qb_clip_create: track %zu key %zu: rotation is not finite", j, k);
                nn += (double)q[c] * q[c];
            }
            if (!(nn > 1e-30))
                return qb_fail(ctx, QB_ERR_INVALID_INPUT, "qb_clip_create: track %zu key %zu: rotation is a zero quaternion", j, k);
            if (d->translations)
                for (int c = 0; c < 3; c++)
                    if (!isfinite(d->translations[3 * k + c]))
                        return qb_fail(ctx, QB_ERR_INVALID_INPUT, "qb_clip_create: track %zu key %zu: translation is not finite", j, k);
            if (d->scales && !(isfinite(d->scales[k]) && d->scales[k] > 0))
                return qb_fail(ctx, QB_ERR_INVALID_INPUT,
                               "qb_clip_create: track %zu key %zu: scale %g is not finite and positive", j, k,
                               (double)d->scales[k]);
        }
        float last = d->times[d->key_count - 1];
        if (last > latest) latest = last;
    }
    if (duration == 0) duration = latest;
    if (!(duration > 0))
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                       "qb_clip_create: duration 0 and no key after time 0: give the loop period");

    /* one block: key times, records and spline records (padded to 16 keys), then track arrays */
    size_t kp = (keys + 15) / 16 * 16, tp = (track_count + 15) / 16 * 16;
    size_t nkey_arrays = 1 + QB_KEY_RECORD + QB_SPLINE_RECORD;
    qb_clip *c = calloc(1, sizeof *c);
    float *blk = qb_aligned_alloc((nkey_arrays * kp + 4 * tp) * sizeof(float));
    if (!c || !blk) {
        free(c);
        qb_aligned_free(blk);
        return qb_fail(ctx, QB_ERR_OUT_OF_MEMORY, "qb_clip_create: out of memory (%zu keys)", keys);
    }
    float *p = blk;
    c->block = blk;
    c->tracks = track_count, c->keys = keys, c->duration = duration;
    c->has_t = has_t, c->has_s = has_s;
    c->time = p, p += kp;
    c->rec = p, p += QB_KEY_RECORD * kp;
    c->spl = p, p += QB_SPLINE_RECORD * kp;
    c->off = p, p += tp;
    c->last = p, p += tp;
    c->t_lo = p, p += tp;
    c->t_hi = p, p += tp;
    size_t o = 0;
    for (size_t j = 0; j < track_count; j++) {
        const qb_track_desc *d = &tracks[j];
        c->off[j] = (float)o;
        c->last[j] = (float)(d->key_count - 1);
        if (c->last[j] > c->max_last) c->max_last = c->last[j];
        c->t_lo[j] = d->times[0];
        c->t_hi[j] = d->times[d->key_count - 1];
        double prev[4] = {0, 0, 0, 0};
        for (size_t k = 0; k < d->key_count; k++, o++) {
            const float *q = d->rotations + 4 * k;
            double u[4], nn = 0, dot = 0;
            for (int e = 0; e < 4; e++) nn += (double)q[e] * q[e];
            nn = sqrt(nn);
            for (int e = 0; e < 4; e++) u[e] = q[e] / nn, dot += u[e] * prev[e];
            /* pre-flip: each key on the hemisphere of the previous one (as stored) */
            if (k && dot < 0)
                for (int e = 0; e < 4; e++) u[e] = -u[e];
            for (int e = 0; e < 4; e++) prev[e] = u[e], QB_KEY(c, o, e) = (float)u[e];
            c->time[o] = d->times[k];
            for (int e = 0; e < 3; e++) QB_KEY(c, o, 4 + e) = d->translations ? d->translations[3 * k + e] : 0.0f;
            QB_KEY(c, o, 7) = d->scales ? d->scales[k] : 1.0f;
        }
        qb_spline_build(c, o - d->key_count, d->key_count - 1);
    }
    *out = c;
    return QB_OK;
}

void qb_clip_destroy(qb_clip *clip)
{
    if (!clip) return;
    qb_aligned_free(clip->block);
    free(clip);
}

size_t qb_clip_track_count(const qb_clip *clip) { return clip ? clip->tracks : 0; }
float qb_clip_duration(const qb_clip *clip) { return clip ? clip->duration : 0.0f; }
int qb_clip_has_translations(const qb_clip *clip) { return clip ? clip->has_t : 0; }
int qb_clip_has_scales(const qb_clip *clip) { return clip ? clip->has_s : 0; }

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

/* ---- sampling ---------------------------------------------------------------------------- */

static qb_status check_pose_out(qb_context *ctx, const char *fn, const qb_pose_soa *o)
{
    const qb_quat_soa *r = &o->rotation;
    if (!r->x || !r->y || !r->z || !r->w)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: out.rotation has a NULL component", fn);
    if (o->translation.x && (!o->translation.y || !o->translation.z))
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                       "%s: out.translation.x is set but y or z is NULL (all three or none)", fn);
    return QB_OK;
}

static qb_status check_mode(qb_context *ctx, const char *fn, qb_sample_mode m)
{
    if ((unsigned)m.interp > QB_INTERP_SPLINE)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: unknown interpolation %d", fn, (int)m.interp);
    if ((unsigned)m.wrap > QB_WRAP_LOOP)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: unknown wrap mode %d", fn, (int)m.wrap);
    return QB_OK;
}

static void fill_out(qb_sample_job *j, const qb_pose_soa *o, size_t at)
{
    j->out_r[0] = o->rotation.x + at, j->out_r[1] = o->rotation.y + at;
    j->out_r[2] = o->rotation.z + at, j->out_r[3] = o->rotation.w + at;
    for (int k = 0; k < 3; k++) j->out_t[k] = NULL;
    if (o->translation.x)
        j->out_t[0] = o->translation.x + at, j->out_t[1] = o->translation.y + at,
        j->out_t[2] = o->translation.z + at;
    j->out_s = o->scale ? o->scale + at : NULL;
}

qb_status qb_sample_clip(qb_context *ctx, const qb_clip *clip, float time, qb_sample_mode mode,
                         qb_sample_cursor *cursor, qb_pose_soa out)
{
    static const char fn[] = "qb_sample_clip";
    CTX_CHECK("qb_sample_clip");
    qb_status st;
    if (!clip) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: clip is NULL", fn);
    if ((st = check_mode(ctx, fn, mode)) || (st = check_pose_out(ctx, fn, &out))) return st;
    if (cursor && cursor->clip != clip)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: the cursor belongs to another clip", fn);
    if (ctx->check_inputs && !isfinite(time))
        return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: time %g is not finite", fn, (double)time);
    qb_sample_job j = {.clip = clip, .off = clip->off, .last = clip->last, .t_lo = clip->t_lo,
                       .t_hi = clip->t_hi, .track_stride = 1, .time = &time, .time_stride = 0,
                       .loop = mode.wrap == QB_WRAP_LOOP, .duration = clip->duration,
                       .interp = mode.interp, .accuracy = ctx->accuracy,
                       .cursor = cursor ? cursor->pos : NULL};
    fill_out(&j, &out, 0);
    if (ctx->backend == QB_BACKEND_OPENCL) return qb_opencl_sample(ctx, &j, clip->tracks, 1, 0);
    anim_table(ctx)->sample(&j, clip->tracks);
    return QB_OK;
}

/* the largest k <= last with time[off + k] <= t (t within the track's keys) */
static size_t search(const float *time, size_t off, size_t last, float t)
{
    size_t lo = 0, hi = last;
    while (lo < hi) {
        size_t mid = lo + (hi - lo + 1) / 2;
        if (time[off + mid] <= t) lo = mid;
        else hi = mid - 1;
    }
    return lo;
}

#define QB_TRACK_CHUNK 512

qb_status qb_track_sample(qb_context *ctx, const qb_clip *clip, size_t track, const float *times,
                          size_t n, qb_sample_mode mode, qb_pose_soa out)
{
    static const char fn[] = "qb_track_sample";
    CTX_CHECK("qb_track_sample");
    qb_status st;
    if (!clip) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: clip is NULL", fn);
    if (track >= clip->tracks)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: track %zu is out of range (the clip has %zu)",
                       fn, track, clip->tracks);
    if (n == 0) return QB_OK;
    if (!times) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: times is NULL with n = %zu", fn, n);
    if ((st = check_mode(ctx, fn, mode)) || (st = check_pose_out(ctx, fn, &out))) return st;
    if (ctx->check_inputs)
        for (size_t i = 0; i < n; i++)
            if (!isfinite(times[i]))
                return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: times[%zu] = %g is not finite", fn, i,
                               (double)times[i]);
    int loop = mode.wrap == QB_WRAP_LOOP;
    /* lane i samples the track at times[i] */
    qb_sample_job j = {.clip = clip, .off = clip->off + track, .last = clip->last + track,
                       .t_lo = clip->t_lo + track, .t_hi = clip->t_hi + track, .track_stride = 0,
                       .time = times, .time_stride = 1, .loop = loop, .duration = clip->duration,
                       .interp = mode.interp, .accuracy = ctx->accuracy, .cursor = NULL};
    if (ctx->backend == QB_BACKEND_OPENCL) {
        /* one launch, a binary search a lane (the hints below only save CPU time) */
        fill_out(&j, &out, 0);
        return qb_opencl_sample(ctx, &j, n, 1, 0);
    }
    const qb_anim_table *tab = anim_table(ctx);
    size_t off = (size_t)clip->off[track], last = (size_t)clip->last[track];
    float lo = clip->t_lo[track], hi = clip->t_hi[track];
    /* Sorted fast path: the segments are found here by a walk that continues from the previous
     * time while times increase (a binary search otherwise) and handed to the kernel as cursor
     * hints, which it verifies; the result never depends on the hints. */
    float hint[QB_TRACK_CHUNK];
    size_t k = 0;
    float prev = -INFINITY;
    for (size_t at = 0; at < n; at += QB_TRACK_CHUNK) {
        size_t m = n - at < QB_TRACK_CHUNK ? n - at : QB_TRACK_CHUNK;
        for (size_t i = 0; i < m; i++) {
            float t = qb_anim_wrap_time(times[at + i], loop, clip->duration, lo, hi);
            if (!(t >= prev)) k = search(clip->time, off, last, t);
            else
                while (k < last && clip->time[off + k + 1] <= t) k++;
            prev = t == t ? t : -INFINITY;
            hint[i] = (float)k;
        }
        j.time = times + at, j.cursor = hint;
        fill_out(&j, &out, at);
        tab->sample(&j, m);
    }
    return QB_OK;
}

/* the checks the crowd entry points share: size, mode, outputs, finite times */
static qb_status check_crowd(qb_context *ctx, const char *fn, size_t tracks, const float *times, size_t instances,
                             qb_sample_mode mode, const qb_pose_soa *out)
{
    qb_status st;
    if (instances > SIZE_MAX / 64 / tracks)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %zu instances is too many", fn, instances);
    if ((st = check_mode(ctx, fn, mode)) || (st = check_pose_out(ctx, fn, out))) return st;
    if (ctx->check_inputs)
        for (size_t i = 0; i < instances; i++)
            if (!isfinite(times[i]))
                return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: times[%zu] = %g is not finite", fn, i,
                               (double)times[i]);
    return QB_OK;
}

/* instances [i0, i0 + n) of a crowd of `stride` instances playing one clip at times[0..n):
 * per track, lanes = instances (the track's data broadcast, one time per lane), into element
 * (track j, instance i) at j * stride + i */
static qb_status sample_instance_run(qb_context *ctx, const qb_clip *clip, const float *times, size_t i0, size_t n,
                                     size_t stride, qb_sample_mode mode, const qb_pose_soa *out)
{
    const qb_anim_table *tab = anim_table(ctx);
    for (size_t j = 0; j < clip->tracks; j++) {
        qb_sample_job jb = {.clip = clip, .off = clip->off + j, .last = clip->last + j,
                            .t_lo = clip->t_lo + j, .t_hi = clip->t_hi + j, .track_stride = 0,
                            .time = times, .time_stride = 1, .loop = mode.wrap == QB_WRAP_LOOP,
                            .duration = clip->duration, .interp = mode.interp,
                            .accuracy = ctx->accuracy, .cursor = NULL};
        fill_out(&jb, out, j * stride + i0);
        /* OpenCL: every track at once, lanes (instance, track) on a two-dimensional grid */
        if (ctx->backend == QB_BACKEND_OPENCL) return qb_opencl_sample(ctx, &jb, n, clip->tracks, stride);
        tab->sample(&jb, n);
    }
    return QB_OK;
}

qb_status qb_sample_clip_instances(qb_context *ctx, const qb_clip *clip, const float *times,
                                   size_t instances, qb_sample_mode mode, qb_pose_soa out)
{
    static const char fn[] = "qb_sample_clip_instances";
    CTX_CHECK("qb_sample_clip_instances");
    qb_status st;
    if (!clip) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: clip is NULL", fn);
    if (instances == 0) return QB_OK;
    if (!times) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: times is NULL", fn);
    if ((st = check_crowd(ctx, fn, clip->tracks, times, instances, mode, &out))) return st;
    return sample_instance_run(ctx, clip, times, 0, instances, instances, mode, &out);
}

qb_status qb_sample_clips_instances(qb_context *ctx, const qb_clip *const *clips, const float *times,
                                    size_t instances, qb_sample_mode mode, qb_pose_soa out)
{
    static const char fn[] = "qb_sample_clips_instances";
    CTX_CHECK("qb_sample_clips_instances");
    qb_status st;
    if (instances == 0) return QB_OK;
    if (!clips || !times) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: clips or times is NULL", fn);
    for (size_t i = 0; i < instances; i++)
        if (!clips[i] || clips[i]->tracks != clips[0]->tracks)
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                           clips[i] ? "%s: clips[%zu] has %zu tracks, clips[0] %zu (one skeleton)"
                                    : "%s: clips[%zu] is NULL",
                           fn, i, clips[i] ? clips[i]->tracks : 0, clips[0] ? clips[0]->tracks : 0);
    if ((st = check_crowd(ctx, fn, clips[0]->tracks, times, instances, mode, &out))) return st;
    /* runs of one clip share the lanes */
    for (size_t i0 = 0, i1; i0 < instances; i0 = i1) {
        for (i1 = i0 + 1; i1 < instances && clips[i1] == clips[i0]; i1++) {
        }
        if ((st = sample_instance_run(ctx, clips[i0], times + i0, i0, i1 - i0, instances, mode, &out)) != QB_OK)
            return st;
    }
    return QB_OK;
}

/* ---- local to model ---------------------------------------------------------------------- */

static void l2m_cpu(const qb_context *ctx, const qb_l2m_job *jb, size_t N);

static qb_status l2m_common(qb_context *ctx, const char *fn, const int16_t *parents, size_t J,
                            size_t N, qb_const_pose_soa local, qb_pose_soa model)
{
    CTX_CHECK("qb_local_to_model");
    if (J == 0 || N == 0) return QB_OK;
    if (!parents) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: parents is NULL", fn);
    if (J > 32768)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %zu joints (int16 parents allow 32768)", fn, J);
    if (N > SIZE_MAX / 64 / J)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %zu joints x %zu instances is too large", fn, J, N);
    const float *in[] = {local.rotation.x, local.rotation.y, local.rotation.z, local.rotation.w,
                         local.translation.x, local.translation.y, local.translation.z};
    float *o[] = {model.rotation.x, model.rotation.y, model.rotation.z, model.rotation.w,
                  model.translation.x, model.translation.y, model.translation.z};
    static const char *const names[] = {"rotation.x", "rotation.y", "rotation.z", "rotation.w",
                                        "translation.x", "translation.y", "translation.z"};
    for (int k = 0; k < 7; k++) {
        if (!in[k]) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: local.%s is NULL", fn, names[k]);
        if (!o[k]) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: model.%s is NULL", fn, names[k]);
    }
    if (local.scale && !model.scale)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: local.scale is set but model.scale is NULL", fn);
    for (size_t j = 0; j < J; j++)
        if (parents[j] < -1 || parents[j] >= (int)j)
            return qb_fail(ctx, QB_ERR_INVALID_INPUT,
                           "%s: joint %zu: parent %d is not in [-1, %zu) (parents must come first)",
                           fn, j, parents[j], j);
    if (ctx->check_inputs) {
        float tol = ctx->unit_tolerance > 0 ? ctx->unit_tolerance : 1e-3f;
        for (size_t e = 0; e < J * N; e++) {
            double nn = 0;
            int fin = 1;
            for (int k = 0; k < 7; k++) fin &= isfinite(in[k][e]) != 0;
            for (int k = 0; k < 4; k++) nn += (double)in[k][e] * in[k][e];
            if (local.scale) fin &= isfinite(local.scale[e]) != 0;
            if (!fin || fabs(sqrt(nn) - 1.0) > tol)
                return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: joint %zu instance %zu: %s", fn, e / N,
                               e % N, fin ? "rotation is not a unit quaternion" : "a value is not finite");
        }
    }
    qb_l2m_job jb = {.parents = parents, .joints = J, .stride = N, .ls = local.scale, .ms = model.scale};
    for (int k = 0; k < 4; k++) jb.lr[k] = in[k], jb.mr[k] = o[k];
    for (int k = 0; k < 3; k++) jb.lt[k] = in[4 + k], jb.mt[k] = o[4 + k];
    if (!jb.ls) jb.ms = NULL; /* unit scales in, unit scales out: written below */
    if (ctx->backend == QB_BACKEND_OPENCL && N > 1) {
        /* batches on the device; one instance is a serial chain, which stays on the CPU */
        qb_status st = qb_opencl_l2m(ctx, &jb, N);
        if (st != QB_OK) return st;
    } else {
        l2m_cpu(ctx, &jb, N);
    }
    if (!local.scale && model.scale)
        for (size_t e = 0; e < J * N; e++) model.scale[e] = 1.0f;
    return QB_OK;
}

/* the context's CPU table over N instances, split across threads in blocks of 16 */
static void l2m_cpu(const qb_context *ctx, const qb_l2m_job *jb, size_t N)
{
    const qb_anim_table *tab = anim_table(ctx);
    int nt = ctx->threads;
    if (nt > 1 && N / (size_t)nt < QB_ANIM_PAR_MIN / 16) nt = 1;
#ifdef _OPENMP
    if (nt > 1) {
#pragma omp parallel num_threads(nt)
        {
            size_t t = (size_t)omp_get_thread_num(), T = (size_t)omp_get_num_threads();
            size_t chunk = ((N + T - 1) / T + 15) / 16 * 16;
            size_t b = t * chunk, e = b + chunk < N ? b + chunk : N;
            if (b < e) tab->l2m(jb, b, e);
        }
    } else
#endif
        tab->l2m(jb, 0, N);
}

qb_status qb_local_to_model(qb_context *ctx, const int16_t *parents, size_t joint_count,
                            qb_const_pose_soa local, qb_pose_soa model)
{
    return l2m_common(ctx, "qb_local_to_model", parents, joint_count, 1, local, model);
}

qb_status qb_local_to_model_batch(qb_context *ctx, const int16_t *parents, size_t joint_count,
                                  size_t instances, qb_const_pose_soa local, qb_pose_soa model)
{
    return l2m_common(ctx, "qb_local_to_model_batch", parents, joint_count, instances, local, model);
}

/* ---- palettes ---------------------------------------------------------------------------- */

static qb_status check_pose_in(qb_context *ctx, const char *fn, const char *what,
                               const qb_const_pose_soa *p, size_t n)
{
    const float *c[] = {p->rotation.x, p->rotation.y, p->rotation.z, p->rotation.w,
                        p->translation.x, p->translation.y, p->translation.z};
    for (int k = 0; k < 7; k++)
        if (!c[k]) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %s has a NULL component", fn, what);
    if (!ctx->check_inputs) return QB_OK;
    float tol = ctx->unit_tolerance > 0 ? ctx->unit_tolerance : 1e-3f;
    for (size_t j = 0; j < n; j++) {
        double nn = 0;
        int fin = !p->scale || isfinite(p->scale[j]);
        for (int k = 0; k < 7; k++) fin &= isfinite(c[k][j]) != 0;
        for (int k = 0; k < 4; k++) nn += (double)c[k][j] * c[k][j];
        if (!fin || fabs(sqrt(nn) - 1.0) > tol)
            return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: %s joint %zu: %s", fn, what, j,
                           fin ? "rotation is not a unit quaternion" : "a value is not finite");
    }
    return QB_OK;
}

qb_status qb_palette_matrices(qb_context *ctx, qb_const_pose_soa model, qb_const_pose_soa inverse_bind,
                              size_t joint_count, float *out)
{
    static const char fn[] = "qb_palette_matrices";
    CTX_CHECK("qb_palette_matrices");
    if (joint_count == 0) return QB_OK;
    qb_status st;
    if (!out) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: out is NULL", fn);
    if ((st = check_pose_in(ctx, fn, "model", &model, joint_count)) ||
        (st = check_pose_in(ctx, fn, "inverse_bind", &inverse_bind, joint_count)))
        return st;
    qb_anim_palette_matrices(model, inverse_bind, joint_count, out);
    return QB_OK;
}

qb_status qb_palette_dual_quats(qb_context *ctx, qb_const_pose_soa model, qb_const_pose_soa inverse_bind,
                                size_t joint_count, float *out)
{
    static const char fn[] = "qb_palette_dual_quats";
    CTX_CHECK("qb_palette_dual_quats");
    if (joint_count == 0) return QB_OK;
    qb_status st;
    if (!out) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: out is NULL", fn);
    if ((st = check_pose_in(ctx, fn, "model", &model, joint_count)) ||
        (st = check_pose_in(ctx, fn, "inverse_bind", &inverse_bind, joint_count)))
        return st;
    /* checked up front so that nothing is written on failure */
    for (size_t j = 0; j < joint_count; j++) {
        double s = (model.scale ? model.scale[j] : 1.0) * (inverse_bind.scale ? inverse_bind.scale[j] : 1.0);
        if (!(fabs(s - 1.0) <= 1e-3))
            return qb_fail(ctx, QB_ERR_INVALID_INPUT,
                           "%s: joint %zu: composed scale %g is not 1 (dual quaternions are rigid)", fn, j, s);
    }
    qb_anim_palette_dual_quats(model, inverse_bind, joint_count, out);
    return QB_OK;
}

/* ---- skinning ---------------------------------------------------------------------------- */

static qb_status check_skin(qb_context *ctx, const char *fn, const float *palette, size_t J,
                            const qb_skin_desc *d, qb_skin_job *j)
{
    if (!d) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: desc is NULL", fn);
    size_t n = d->vertex_count;
    if (d->influences < 1 || d->influences > 8)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: influences = %d is not in 1..8", fn, d->influences);
    if (n == 0) return QB_OK;
    if (!palette || J == 0)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %s", fn, palette ? "joint_count is 0" : "palette is NULL");
    if (J > 65536) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: joint_count %zu > 65536", fn, J);
    if (!d->joints || !d->weights)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %s is NULL", fn, d->joints ? "weights" : "joints");
    const void *in3[] = {d->positions.x, d->positions.y, d->positions.z};
    void *out3[] = {d->out_positions.x, d->out_positions.y, d->out_positions.z};
    for (int c = 0; c < 3; c++)
        if (!in3[c] || !out3[c])
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %s has a NULL component", fn,
                           in3[c] ? "out_positions" : "positions");
    int has_n = d->normals.x != NULL;
    if (has_n && (!d->normals.y || !d->normals.z || !d->out_normals.x || !d->out_normals.y || !d->out_normals.z))
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: normals or out_normals has a NULL component", fn);
    size_t k = (size_t)d->influences;
    if (d->joint_stride < 2 * k && n > 1)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: joint_stride %zu < 2 x %zu influences", fn, d->joint_stride, k);
    if (d->weight_stride < 4 * k && n > 1)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: weight_stride %zu < 4 x %zu influences", fn, d->weight_stride, k);
    size_t strides[] = {d->positions.stride, d->out_positions.stride, d->normals.stride,
                        d->out_normals.stride, d->weight_stride};
    static const char *const sn[] = {"positions", "out_positions", "normals", "out_normals", "weight"};
    for (int s = 0; s < 5; s++) {
        if (s >= 2 && s < 4 && !has_n) continue;
        if (strides[s] % 4 || (s < 4 && strides[s] == 0))
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %s stride %zu is not a positive multiple of 4", fn, sn[s], strides[s]);
    }
    if (d->joint_stride % 2)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: joint_stride %zu is odd", fn, d->joint_stride);
    if (n > SIZE_MAX / 256)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: vertex_count %zu is too large", fn, n);
    if (ctx->check_inputs) {
        for (size_t v = 0; v < n; v++) {
            const uint16_t *ix = (const uint16_t *)((const char *)d->joints + v * d->joint_stride);
            const float *w = (const float *)((const char *)d->weights + v * d->weight_stride);
            double sum = 0;
            for (size_t i = 0; i < k; i++) {
                if (ix[i] >= J)
                    return qb_fail(ctx, QB_ERR_INVALID_INPUT,
                                   "%s: vertex %zu influence %zu: joint %u >= joint_count %zu", fn, v, i,
                                   (unsigned)ix[i], J);
                if (!isfinite(w[i]) || w[i] < 0)
                    return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: vertex %zu influence %zu: weight %g is %s",
                                   fn, v, i, (double)w[i], isfinite(w[i]) ? "negative" : "not finite");
                sum += w[i];
            }
            if (fabs(sum - 1.0) > 1e-3)
                return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: vertex %zu: weights sum to %.7g, not 1 (within 1e-3)",
                               fn, v, sum);
            for (int c = 0; c < 3; c++) {
                float p = *(const float *)((const char *)in3[c] + v * d->positions.stride);
                if (!isfinite(p))
                    return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: vertex %zu: position is not finite", fn, v);
            }
            if (has_n) {
                const float *nc[] = {d->normals.x, d->normals.y, d->normals.z};
                for (int c = 0; c < 3; c++)
                    if (!isfinite(*(const float *)((const char *)nc[c] + v * d->normals.stride)))
                        return qb_fail(ctx, QB_ERR_INVALID_INPUT, "%s: vertex %zu: normal is not finite", fn, v);
            }
        }
    }
    *j = (qb_skin_job){.palette = palette, .joints = J, .k = d->influences, .jidx = d->joints,
                       .jstride = d->joint_stride, .w = d->weights, .wstride = d->weight_stride,
                       .p = {d->positions.x, d->positions.y, d->positions.z},
                       .pstride = d->positions.stride,
                       .op = {d->out_positions.x, d->out_positions.y, d->out_positions.z},
                       .opstride = d->out_positions.stride};
    /* batches of several MB stream from DRAM, where the hardware prefetchers alone left a
     * thread at ~17 GB/s with its dozen streams (docs/skinning.md) */
    j->prefetch = n >= QB_SKIN_PREFETCH_MIN;
    /* outputs of more than QB_SKIN_STREAM_MIN vertices cannot stay in cache: streaming stores
     * spare their read for ownership (a third of the write traffic), where every output is
     * an aligned SoA stream; a block's stores then land 64-byte aligned */
    int aligned = d->out_positions.stride == 4;
    for (int c = 0; c < 3; c++) aligned &= ((uintptr_t)out3[c] & 63) == 0;
    if (has_n) {
        const void *on3[] = {d->out_normals.x, d->out_normals.y, d->out_normals.z};
        aligned &= d->out_normals.stride == 4;
        for (int c = 0; c < 3; c++) aligned &= ((uintptr_t)on3[c] & 63) == 0;
    }
    j->stream = aligned && n >= QB_SKIN_STREAM_MIN;
    if (has_n) {
        j->nrm[0] = d->normals.x, j->nrm[1] = d->normals.y, j->nrm[2] = d->normals.z;
        j->nstride = d->normals.stride;
        j->on[0] = d->out_normals.x, j->on[1] = d->out_normals.y, j->on[2] = d->out_normals.z;
        j->onstride = d->out_normals.stride;
    }
    return QB_OK;
}

static void run_skin(const qb_context *ctx, void (*f)(const qb_skin_job *, size_t, size_t),
                     const qb_skin_job *j, size_t n)
{
    int nt = ctx->threads;
    if (nt > 1 && n / (size_t)nt < QB_ANIM_PAR_MIN) nt = (int)(n / QB_ANIM_PAR_MIN) > 1 ? (int)(n / QB_ANIM_PAR_MIN) : 1;
#ifdef _OPENMP
    if (nt > 1) {
#pragma omp parallel num_threads(nt)
        {
            size_t t = (size_t)omp_get_thread_num(), T = (size_t)omp_get_num_threads();
            size_t chunk = ((n + T - 1) / T + 63) / 64 * 64;
            size_t b = t * chunk, e = b + chunk < n ? b + chunk : n;
            if (b < e) f(j, b, e);
        }
        return;
    }
#endif
    f(j, 0, n);
}

qb_status qb_skin_lbs(qb_context *ctx, const float *palette, size_t joint_count, const qb_skin_desc *desc)
{
    CTX_CHECK("qb_skin_lbs");
    qb_skin_job j;
    qb_status st = check_skin(ctx, "qb_skin_lbs", palette, joint_count, desc, &j);
    if (st != QB_OK || desc->vertex_count == 0) return st;
    /* Large batches: a copy of the palette with 16-float (64-byte) records, so that each
     * joint's 3x4 matrix is one aligned load inside a cache line (48-byte records straddle
     * lines); the copy costs J x 64 bytes. Without memory, the caller's palette is used. */
    j.pal_stride = 12;
    float *padded = NULL;
    if (desc->vertex_count >= 16 * joint_count && (padded = qb_aligned_alloc(joint_count * 16 * sizeof(float)))) {
        for (size_t i = 0; i < joint_count; i++) {
            memcpy(padded + 16 * i, palette + 12 * i, 12 * sizeof(float));
            memset(padded + 16 * i + 12, 0, 4 * sizeof(float));
        }
        j.palette = padded, j.pal_stride = 16;
    }
    if (ctx->backend == QB_BACKEND_OPENCL) st = qb_opencl_skin(ctx, 0, &j, desc->vertex_count);
    else run_skin(ctx, anim_table(ctx)->skin_lbs, &j, desc->vertex_count);
    qb_aligned_free(padded);
    return st;
}

qb_status qb_skin_dqs(qb_context *ctx, const float *palette, size_t joint_count, const qb_skin_desc *desc)
{
    CTX_CHECK("qb_skin_dqs");
    qb_skin_job j;
    qb_status st = check_skin(ctx, "qb_skin_dqs", palette, joint_count, desc, &j);
    if (st != QB_OK || desc->vertex_count == 0) return st;
    j.pal_stride = 8;
    if (ctx->backend == QB_BACKEND_OPENCL) return qb_opencl_skin(ctx, 1, &j, desc->vertex_count);
    run_skin(ctx, anim_table(ctx)->skin_dqs, &j, desc->vertex_count);
    return QB_OK;
}
