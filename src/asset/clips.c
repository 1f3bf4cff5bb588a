/*
 * The file's animations as clips: one track per joint. assimp gives each animated node three
 * channels (position, rotation, scale), each with keys at its own times in ticks; a qbatch
 * track has one key time for all three. The track's keys are the union of the channel key
 * times, each channel evaluated there as the file's curve: lerp of positions and scales,
 * slerp (the shorter way) of rotations, clamped to the channel's first and last key. A
 * key inserted on a slerp or lerp segment leaves the piecewise curve as it was, so
 * QB_INTERP_SLERP sampling of the track is the file's own curve (nlerp and the spline then
 * run through the same keys, as they would in an engine that resampled the clip).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../error.h"
#include "asset.h"

/* the channel value at tick t: the keys are (time, value) pairs in ticks, non-decreasing */
static size_t bracket(const double *kt, size_t n, double t)
{
    size_t lo = 0, hi = n - 1; /* largest i with kt[i] <= t, given kt[0] <= t */
    while (lo < hi) {
        size_t mid = lo + (hi - lo + 1) / 2;
        if (kt[mid] <= t) lo = mid;
        else hi = mid - 1;
    }
    return lo;
}

/* slerp of unit quaternions, the shorter way (Shoemake 1985) */
static void slerp(const double *a, const double *b0, double u, double *o)
{
    double b[4] = {b0[0], b0[1], b0[2], b0[3]};
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    if (d < 0) {
        d = -d;
        for (int e = 0; e < 4; e++) b[e] = -b[e];
    }
    double ka = 1 - u, kb = u;
    if (d < 1 - 1e-12) {
        double th = acos(d), s = sin(th);
        ka = sin((1 - u) * th) / s, kb = sin(u * th) / s;
    }
    double n = 0;
    for (int e = 0; e < 4; e++) o[e] = ka * a[e] + kb * b[e], n += o[e] * o[e];
    n = sqrt(n);
    for (int e = 0; e < 4; e++) o[e] /= n;
}

typedef struct {
    size_t n;
    double *t;   /* [n] ticks */
    double *v;   /* [n * width] */
    int width;   /* 3 (vectors) or 4 (quaternions) */
} channel;

static void eval(const channel *c, double t, const double *rest, double *o)
{
    if (c->n == 0) {
        memcpy(o, rest, (size_t)c->width * sizeof *o);
        return;
    }
    if (t <= c->t[0] || c->n == 1) {
        memcpy(o, c->v, (size_t)c->width * sizeof *o);
        return;
    }
    size_t i = bracket(c->t, c->n, t);
    const double *a = c->v + (size_t)c->width * i;
    if (i == c->n - 1 || c->t[i + 1] <= c->t[i]) {
        memcpy(o, a, (size_t)c->width * sizeof *o);
        return;
    }
    const double *b = a + c->width;
    double u = (t - c->t[i]) / (c->t[i + 1] - c->t[i]);
    if (c->width == 4) slerp(a, b, u, o);
    else
        for (int e = 0; e < 3; e++) o[e] = a[e] + u * (b[e] - a[e]);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* One animation; a channel's keys are checked as they are read. tr (tracks) holds one
 * buffer per joint, freed by the caller. */
static qb_status build_one(qb_asset_build *b, unsigned ai, const struct aiAnimation *an)
{
    qb_asset_store *s = b->store;
    const size_t J = b->joint_count;
    const double tps = an->mTicksPerSecond > 0 ? an->mTicksPerSecond : 25.0;
    qb_status st = QB_OK;
    qb_track_desc *tracks = calloc(J, sizeof *tracks);
    float **bufs = calloc(J, sizeof *bufs);
    const struct aiNodeAnim **chan = calloc(J, sizeof *chan);
    size_t *keys = qb_asset_grab(s, 3 * J * sizeof *keys);
    if (!tracks || !bufs || !chan || !keys) {
        st = qb_fail(b->ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", b->path);
        goto done;
    }
    for (unsigned c = 0; c < an->mNumChannels; c++) {
        const struct aiNodeAnim *ch = an->mChannels[c];
        int at = qb_asset_node_named(b, &ch->mNodeName);
        if (at < 0 || b->node_joint[at] < 0) {
            if (qb_asset_refuse(s, "animation %u '%s': channel of '%s', which names no node, left out",
                                ai, an->mName.data, ch->mNodeName.data))
                st = qb_fail(b->ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", b->path);
            continue;
        }
        int j = b->node_joint[at];
        if (!chan[j]) chan[j] = ch;
    }
    if (st) goto done;
    if (an->mNumMeshChannels || an->mNumMorphMeshChannels)
        if (qb_asset_refuse(s, "animation %u '%s': %u mesh and %u morph channels left out (vertex "
                            "animation is not supported)", ai, an->mName.data, an->mNumMeshChannels,
                            an->mNumMorphMeshChannels)) {
            st = qb_fail(b->ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", b->path);
            goto done;
        }
    /* first pass: every channel's keys in double, checked; the per-axis question per clip */
    channel *cs = calloc(3 * J, sizeof *cs);
    if (!cs) {
        st = qb_fail(b->ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", b->path);
        goto done;
    }
    int per_axis = 0, any_scale = 0;
    float latest = 0;
    static const char *const what[3] = {"position", "rotation", "scale"};
    for (size_t j = 0; j < J; j++)
        for (int c = 0; c < 3; c++) cs[3 * j + c].width = c == 1 ? 4 : 3;
    for (size_t j = 0; j < J && !st; j++) {
        const struct aiNodeAnim *ch = chan[j];
        if (!ch) continue;
        const unsigned n[3] = {ch->mNumPositionKeys, ch->mNumRotationKeys, ch->mNumScalingKeys};
        for (int c = 0; c < 3 && !st; c++) {
            channel *k = &cs[3 * j + c];
            k->n = n[c];
            keys[3 * j + c] = n[c];
            if (!n[c]) continue;
            k->t = malloc(n[c] * sizeof *k->t);
            k->v = malloc(n[c] * (size_t)k->width * sizeof *k->v);
            if (!k->t || !k->v) {
                st = qb_fail(b->ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", b->path);
                break;
            }
            for (unsigned i = 0; i < n[c]; i++) {
                double t, *v = k->v + (size_t)k->width * i;
                if (c == 1) {
                    const struct aiQuatKey *q = &ch->mRotationKeys[i];
                    t = q->mTime;
                    v[0] = q->mValue.x, v[1] = q->mValue.y, v[2] = q->mValue.z, v[3] = q->mValue.w;
                } else {
                    const struct aiVectorKey *q = c == 0 ? &ch->mPositionKeys[i] : &ch->mScalingKeys[i];
                    t = q->mTime;
                    v[0] = q->mValue.x, v[1] = q->mValue.y, v[2] = q->mValue.z;
                }
                int bad = !isfinite(t) || (i > 0 && t < k->t[i - 1]);
                double norm = 0;
                for (int e = 0; e < k->width; e++) {
                    bad |= !isfinite(v[e]);
                    norm += v[e] * v[e];
                    if (c == 2) bad |= !(v[e] > 0);
                }
                if (c == 1 && !(norm > 1e-20)) bad = 1;
                if (bad) {
                    st = qb_fail(b->ctx, QB_ERR_INVALID_INPUT,
                                 "%s: animation %u '%s', joint '%s': %s key %u (tick %g) is %s", b->path,
                                 ai, an->mName.data, ch->mNodeName.data, what[c], i, t,
                                 !isfinite(t) || (i > 0 && t < k->t[i - 1])
                                     ? "out of time order or not finite"
                                     : c == 2 ? "not a positive finite scale"
                                              : "not finite (or a zero rotation)");
                    break;
                }
                if (c == 1) {
                    norm = sqrt(norm);
                    for (int e = 0; e < 4; e++) v[e] /= norm;
                }
                if (c == 2) {
                    double big = fmax(v[0], fmax(v[1], v[2]));
                    if (fabs(v[0] - v[1]) > 1e-6 * big || fabs(v[0] - v[2]) > 1e-6 * big) per_axis = 1;
                    if (fabs(v[0] - 1) > 1e-7 || fabs(v[1] - 1) > 1e-7 || fabs(v[2] - 1) > 1e-7) any_scale = 1;
                }
                k->t[i] = t;
            }
        }
    }
    /* a rest scale that is not 1 must be carried too, per axis when the rest pose is */
    const qb_const_pose3_soa *rest = &s->pub.rest;
    for (size_t j = 0; j < J; j++) {
        float sx = rest->scale.x[j], sy = rest->scale.y[j], sz = rest->scale.z[j];
        if (sx != 1 || sy != 1 || sz != 1) any_scale = 1;
        float big = fmaxf(sx, fmaxf(sy, sz));
        if (fabsf(sx - sy) > 1e-6f * big || fabsf(sx - sz) > 1e-6f * big) per_axis = 1;
    }
    if (per_axis) s->pub.rest_uniform = 0;
    /* second pass: each track's keys at the union of its channels' times */
    double *ticks = NULL;
    size_t ticks_cap = 0;
    for (size_t j = 0; j < J && !st; j++) {
        channel *k = &cs[3 * j];
        size_t n = k[0].n + k[1].n + k[2].n;
        if (n == 0) n = 1;
        if (n > ticks_cap) {
            double *p = realloc(ticks, n * sizeof *p);
            if (!p) {
                st = qb_fail(b->ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", b->path);
                break;
            }
            ticks = p, ticks_cap = n;
        }
        size_t m = 0;
        for (int c = 0; c < 3; c++)
            for (size_t i = 0; i < k[c].n; i++) ticks[m++] = k[c].t[i];
        if (m == 0) ticks[m++] = 0;
        qsort(ticks, m, sizeof *ticks, cmp_double);
        /* one key a distinct time in seconds (qb_clip_create wants increasing times) */
        float *buf = malloc(m * (1 + 4 + 3 + 3) * sizeof *buf);
        if (!buf) {
            st = qb_fail(b->ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", b->path);
            break;
        }
        bufs[j] = buf;
        float *tm = buf, *rq = buf + m, *tr = rq + 4 * m, *sc = tr + 3 * m;
        const double rq0[4] = {rest->rotation.x[j], rest->rotation.y[j], rest->rotation.z[j],
                               rest->rotation.w[j]};
        const double rt0[3] = {rest->translation.x[j], rest->translation.y[j], rest->translation.z[j]};
        const double rs0[3] = {rest->scale.x[j], rest->scale.y[j], rest->scale.z[j]};
        size_t out = 0;
        for (size_t i = 0; i < m; i++) {
            float sec = (float)(ticks[i] / tps);
            if (out > 0 && sec <= tm[out - 1]) continue;
            double q[4], t[3], sv[3];
            eval(&k[0], ticks[i], rt0, t);
            eval(&k[1], ticks[i], rq0, q);
            eval(&k[2], ticks[i], rs0, sv);
            tm[out] = sec;
            for (int e = 0; e < 4; e++) rq[4 * out + e] = (float)q[e];
            for (int e = 0; e < 3; e++) tr[3 * out + e] = (float)t[e];
            if (per_axis)
                for (int e = 0; e < 3; e++) sc[3 * out + e] = (float)sv[e];
            else sc[out] = (float)sv[0];
            out++;
        }
        if (tm[out - 1] > latest) latest = tm[out - 1];
        tracks[j] = (qb_track_desc){.key_count = out, .times = tm, .rotations = rq,
                                    .translations = tr,
                                    .scales = any_scale && !per_axis ? sc : NULL,
                                    .scales3 = any_scale && per_axis ? sc : NULL};
    }
    free(ticks);
    for (size_t i = 0; i < 3 * J; i++) free(cs[i].t), free(cs[i].v);
    free(cs);
    if (st) goto done;
    /* the file's duration; a clip whose keys all lie at 0 lasts one tick */
    double dur = an->mDuration / tps;
    if (!(dur > 0) || !isfinite(dur)) dur = latest;
    if (!(dur > 0)) dur = 1.0 / tps;
    qb_clip *clip = NULL;
    if ((st = qb_clip_create(b->ctx, tracks, J, (float)dur, &clip))) {
        char why[512];
        snprintf(why, sizeof why, "%s", qb_context_last_error(b->ctx));
        st = qb_fail(b->ctx, st, "%s: animation %u '%s': %s", b->path, ai, an->mName.data, why);
        goto done;
    }
    s->clips[s->clip_count++] = clip;
    qb_asset_clip *out = (qb_asset_clip *)&s->pub.clips[s->pub.clip_count++];
    out->name = qb_asset_copy_name(s, &an->mName);
    out->duration = (float)dur;
    out->ticks_per_second = tps;
    out->clip = clip;
    out->keys = keys;
    if (!out->name) st = qb_fail(b->ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", b->path);
done:
    if (bufs)
        for (size_t j = 0; j < J; j++) free(bufs[j]);
    free(bufs);
    free(tracks);
    free(chan);
    return st;
}

qb_status qb_asset_build_clips(qb_asset_build *b)
{
    qb_asset_store *s = b->store;
    const struct aiScene *sc = b->scene;
    if (sc->mNumAnimations == 0) return QB_OK;
    if (b->joint_count == 0) {
        if (qb_asset_refuse(s, "%u animations left out: no node they animate is in the scene",
                            sc->mNumAnimations))
            return qb_fail(b->ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", b->path);
        return QB_OK;
    }
    s->clips = qb_asset_grab(s, sc->mNumAnimations * sizeof *s->clips);
    s->pub.clips = qb_asset_grab(s, sc->mNumAnimations * sizeof *s->pub.clips);
    if (!s->clips || !s->pub.clips) return qb_fail(b->ctx, QB_ERR_OUT_OF_MEMORY, "%s: out of memory", b->path);
    for (unsigned a = 0; a < sc->mNumAnimations; a++) {
        qb_status st = build_one(b, a, sc->mAnimations[a]);
        if (st) return st;
    }
    return QB_OK;
}
