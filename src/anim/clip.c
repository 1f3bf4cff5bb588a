/*
 * Clips: qb_clip_create checks the tracks (one row a key field), then lays every key out as
 * src/anim_jobs.h's clip describes (normalised, each key on the hemisphere of the one
 * before, the spline records of src/anim/spline.c built from them); a clip with per-axis
 * scales gets its companion clip of those scales (src/anim_jobs.h) built the same way.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "checks.h"
#include "spline.h"

static void key_name(char *buf, size_t len, size_t k, const void *track)
{
    snprintf(buf, len, "track %zu key %zu", *(const size_t *)track, k);
}

/* What a clip's key records hold: the tracks' own keys, or, for the companion clip of
 * per-axis scales (src/anim_jobs.h), identity rotations and each key's per-axis scales as
 * its translation ((s, s, s) for a track of uniform scales, (1, 1, 1) for one without). */
enum { KEYS_OWN, KEYS_SCALES3 };

static void fill_track(qb_clip *c, const qb_track_desc *d, size_t o, int what)
{
    double prev[4] = {0, 0, 0, 0};
    for (size_t k = 0; k < d->key_count; k++, o++) {
        c->time[o] = d->times[k];
        if (what == KEYS_SCALES3) {
            for (int e = 0; e < 4; e++) QB_KEY(c, o, e) = e == 3 ? 1.0f : 0.0f;
            for (int e = 0; e < 3; e++)
                QB_KEY(c, o, 4 + e) = d->scales3 ? d->scales3[3 * k + e] : d->scales ? d->scales[k] : 1.0f;
            QB_KEY(c, o, 7) = 1.0f;
            continue;
        }
        const float *q = d->rotations + 4 * k;
        double u[4], nn = 0, dot = 0;
        for (int e = 0; e < 4; e++) nn += (double)q[e] * q[e];
        nn = sqrt(nn);
        for (int e = 0; e < 4; e++) u[e] = q[e] / nn, dot += u[e] * prev[e];
        /* pre-flip: each key on the hemisphere of the previous one (as stored) */
        if (k && dot < 0)
            for (int e = 0; e < 4; e++) u[e] = -u[e];
        for (int e = 0; e < 4; e++) prev[e] = u[e], QB_KEY(c, o, e) = (float)u[e];
        for (int e = 0; e < 3; e++) QB_KEY(c, o, 4 + e) = d->translations ? d->translations[3 * k + e] : 0.0f;
        QB_KEY(c, o, 7) = d->scales ? d->scales[k] : 1.0f;
    }
}

/* One block: key times, records and spline records (padded to 16 keys), then the track
 * arrays; filled from the checked tracks. NULL when out of memory. */
static qb_clip *layout(const qb_track_desc *tracks, size_t track_count, size_t keys, float duration, int has_t,
                       int has_s, int what)
{
    size_t kp = (keys + 15) / 16 * 16, tp = (track_count + 15) / 16 * 16;
    size_t nkey_arrays = 1 + QB_KEY_RECORD + QB_SPLINE_RECORD;
    qb_clip *c = calloc(1, sizeof *c);
    float *blk = qb_aligned_alloc((nkey_arrays * kp + 4 * tp) * sizeof(float));
    if (!c || !blk) {
        free(c);
        qb_aligned_free(blk);
        return NULL;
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
        fill_track(c, d, o, what);
        qb_spline_build(c, o, d->key_count - 1);
        o += d->key_count;
    }
    return c;
}

qb_status qb_clip_create(qb_context *ctx, const qb_track_desc *tracks, size_t track_count,
                         float duration, qb_clip **out)
{
    static const char fn[] = "qb_clip_create";
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "%s: ctx is NULL", fn);
    if (!out) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: out is NULL", fn);
    *out = NULL;
    qb_status st;
    const qb_required req[] = {{tracks, "tracks"}};
    if ((st = qb_check_required(ctx, fn, req, 1))) return st;
    if (track_count == 0) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: track_count is 0", fn);
    if (!isfinite(duration) || duration < 0)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: duration %g is negative or not finite", fn,
                       (double)duration);
    size_t keys = 0;
    int has_t = 0, has_s = 0, has_s3 = 0;
    float latest = 0;
    for (size_t j = 0; j < track_count; j++) {
        const qb_track_desc *d = &tracks[j];
        if (d->key_count == 0)
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: track %zu has no keys", fn, j);
        if (!d->times || !d->rotations)
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: track %zu: %s is NULL", fn, j,
                           d->times ? "rotations" : "times");
        if (d->scales && d->scales3)
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                           "%s: track %zu: scales and scales3 are both set (uniform or per-axis, not both)", fn, j);
        if (d->key_count > QB_ANIM_MAX_KEYS - keys)
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: more than %u keys in all (track %zu)", fn,
                           QB_ANIM_MAX_KEYS, j);
        keys += d->key_count;
        has_t |= d->translations != NULL;
        has_s |= d->scales != NULL;
        has_s3 |= d->scales3 != NULL;
        const float *r = d->rotations, *t = d->translations, *s3 = d->scales3;
        const qb_field keyf[] = {
            {"time", QB_FIELD_INCREASING, 1, {d->times}, sizeof(float)},
            {"rotation", QB_FIELD_NONZERO_QUAT, 4, {r, r + 1, r + 2, r + 3}, 4 * sizeof(float)},
            {"translation", QB_FIELD_FINITE, 3, {t, t ? t + 1 : NULL, t ? t + 2 : NULL}, 3 * sizeof(float)},
            {"scale", QB_FIELD_POSITIVE, 1, {d->scales}, sizeof(float)},
            {"scales3", QB_FIELD_POSITIVE, 3, {s3, s3 ? s3 + 1 : NULL, s3 ? s3 + 2 : NULL}, 3 * sizeof(float)},
        };
        if ((st = qb_check_fields(ctx, fn, keyf, 5, d->key_count, key_name, &j))) return st;
        float last = d->times[d->key_count - 1];
        if (last > latest) latest = last;
    }
    if (duration == 0) duration = latest;
    if (!(duration > 0))
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                       "%s: duration 0 and no key after time 0: give the loop period", fn);

    qb_clip *c = layout(tracks, track_count, keys, duration, has_t, has_s, KEYS_OWN);
    /* The companion copies every track's key times, counts and offsets from the same
     * descriptions, so a time finds the same segment index in both clips: a cursor's
     * per-track segments (relative to the track's first key) serve either clip. */
    if (c && has_s3 && !(c->s3 = layout(tracks, track_count, keys, duration, 1, 0, KEYS_SCALES3))) {
        qb_clip_destroy(c);
        c = NULL;
    }
    if (!c) return qb_fail(ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory (%zu keys)", fn, keys);
    *out = c;
    return QB_OK;
}

void qb_clip_destroy(qb_clip *clip)
{
    if (!clip) return;
    qb_clip_destroy(clip->s3);
    qb_aligned_free(clip->block);
    free(clip);
}

size_t qb_clip_track_count(const qb_clip *clip) { return clip ? clip->tracks : 0; }
float qb_clip_duration(const qb_clip *clip) { return clip ? clip->duration : 0.0f; }
int qb_clip_has_translations(const qb_clip *clip) { return clip ? clip->has_t : 0; }
int qb_clip_has_scales(const qb_clip *clip) { return clip ? clip->has_s : 0; }
int qb_clip_has_scales3(const qb_clip *clip) { return clip ? clip->s3 != NULL : 0; }
