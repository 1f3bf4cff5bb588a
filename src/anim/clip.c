/*
 * Clips: qb_clip_create checks the tracks (one row a key field), then lays every key out as
 * src/anim_jobs.h's clip describes (normalised, each key on the hemisphere of the one
 * before, the spline records of src/anim/spline.c built from them).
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
    int has_t = 0, has_s = 0;
    float latest = 0;
    for (size_t j = 0; j < track_count; j++) {
        const qb_track_desc *d = &tracks[j];
        if (d->key_count == 0)
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: track %zu has no keys", fn, j);
        if (!d->times || !d->rotations)
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: track %zu: %s is NULL", fn, j,
                           d->times ? "rotations" : "times");
        if (d->key_count > QB_ANIM_MAX_KEYS - keys)
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: more than %u keys in all (track %zu)", fn,
                           QB_ANIM_MAX_KEYS, j);
        keys += d->key_count;
        has_t |= d->translations != NULL;
        has_s |= d->scales != NULL;
        const float *r = d->rotations, *t = d->translations;
        const qb_field keyf[] = {
            {"time", QB_FIELD_INCREASING, 1, {d->times}, sizeof(float)},
            {"rotation", QB_FIELD_NONZERO_QUAT, 4, {r, r + 1, r + 2, r + 3}, 4 * sizeof(float)},
            {"translation", QB_FIELD_FINITE, 3, {t, t ? t + 1 : NULL, t ? t + 2 : NULL}, 3 * sizeof(float)},
            {"scale", QB_FIELD_POSITIVE, 1, {d->scales}, sizeof(float)},
        };
        if ((st = qb_check_fields(ctx, fn, keyf, 4, d->key_count, key_name, &j))) return st;
        float last = d->times[d->key_count - 1];
        if (last > latest) latest = last;
    }
    if (duration == 0) duration = latest;
    if (!(duration > 0))
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT,
                       "%s: duration 0 and no key after time 0: give the loop period", fn);

    /* one block: key times, records and spline records (padded to 16 keys), then track arrays */
    size_t kp = (keys + 15) / 16 * 16, tp = (track_count + 15) / 16 * 16;
    size_t nkey_arrays = 1 + QB_KEY_RECORD + QB_SPLINE_RECORD;
    qb_clip *c = calloc(1, sizeof *c);
    float *blk = qb_aligned_alloc((nkey_arrays * kp + 4 * tp) * sizeof(float));
    if (!c || !blk) {
        free(c);
        qb_aligned_free(blk);
        return qb_fail(ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory (%zu keys)", fn, keys);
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
