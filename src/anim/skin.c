/*
 * Skinning, LBS and DQS, of SoA or interleaved vertices: the API checks the description
 * (one table of pointers, one of strides, one of per-vertex fields, then each influence),
 * picks the streaming options from the batch's size, then the context's executor runs the
 * job (src/backend.h).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "checks.h"

/* From this many vertices on (72 MB of SoA streams with 4 influences and normals, beyond the
 * last-level cache), skinning prefetches its streams in software; below, the prefetches only
 * cost issue slots (docs/skinning.md). */
#define QB_SKIN_PREFETCH_MIN (1u << 20)
/* From this many vertices on, aligned SoA outputs take streaming stores (24 MB of outputs). */
#define QB_SKIN_STREAM_MIN (1u << 20)

static void vertex_name(char *buf, size_t len, size_t v, const void *arg)
{
    (void)arg;
    snprintf(buf, len, "vertex %zu", v);
}

/* each vertex's influences: joints in range, weights finite, non-negative, summing to 1 */
static qb_status check_influences(qb_context *ctx, const char *fn, const qb_skin_desc *d, size_t J)
{
    size_t k = (size_t)d->influences;
    for (size_t v = 0; v < d->vertex_count; v++) {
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
    }
    return QB_OK;
}

static qb_status check_skin(qb_context *ctx, const char *fn, const float *palette, size_t J,
                            const qb_skin_desc *d, qb_skin_job *j)
{
    if (!d) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: desc is NULL", fn);
    size_t n = d->vertex_count;
    if (d->influences < 1 || d->influences > 8)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: influences = %d is not in 1..8", fn, d->influences);
    if (n == 0) return QB_OK;
    qb_status st;
    int has_n = d->normals.x != NULL;
    const qb_required req[] = {
        {palette, "palette"},
        {d->joints, "joints"},
        {d->weights, "weights"},
        {d->positions.x, "positions.x"},
        {d->positions.y, "positions.y"},
        {d->positions.z, "positions.z"},
        {d->out_positions.x, "out_positions.x"},
        {d->out_positions.y, "out_positions.y"},
        {d->out_positions.z, "out_positions.z"},
    };
    /* normals: none (normals.x NULL) or all of them */
    const qb_required req_n[] = {{d->normals.y, "normals.y"},         {d->normals.z, "normals.z"},
                                 {d->out_normals.x, "out_normals.x"}, {d->out_normals.y, "out_normals.y"},
                                 {d->out_normals.z, "out_normals.z"}};
    if ((st = qb_check_required(ctx, fn, req, sizeof req / sizeof req[0])) ||
        (has_n && (st = qb_check_required(ctx, fn, req_n, sizeof req_n / sizeof req_n[0]))))
        return st;
    if (J == 0) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: joint_count is 0", fn);
    if (J > 65536) return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: joint_count %zu > 65536", fn, J);
    size_t k = (size_t)d->influences;
    if (d->joint_stride < 2 * k && n > 1)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: joint_stride %zu < 2 x %zu influences", fn, d->joint_stride, k);
    if (d->weight_stride < 4 * k && n > 1)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: weight_stride %zu < 4 x %zu influences", fn, d->weight_stride, k);
    const struct {
        size_t stride;
        const char *name;
        int used, may_be_0;
    } strides[] = {{d->positions.stride, "positions", 1, 0},
                   {d->out_positions.stride, "out_positions", 1, 0},
                   {d->normals.stride, "normals", has_n, 0},
                   {d->out_normals.stride, "out_normals", has_n, 0},
                   {d->weight_stride, "weight", 1, 1}};
    for (size_t s = 0; s < sizeof strides / sizeof strides[0]; s++)
        if (strides[s].used && (strides[s].stride % 4 || (!strides[s].may_be_0 && strides[s].stride == 0)))
            return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: %s stride %zu is not a positive multiple of 4", fn,
                           strides[s].name, strides[s].stride);
    if (d->joint_stride % 2)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: joint_stride %zu is odd", fn, d->joint_stride);
    if (n > SIZE_MAX / 256)
        return qb_fail(ctx, QB_ERR_INVALID_ARGUMENT, "%s: vertex_count %zu is too large", fn, n);
    if (ctx->check_inputs) {
        const qb_field f[] = {
            {"position", QB_FIELD_FINITE, 3, {d->positions.x, d->positions.y, d->positions.z}, d->positions.stride},
            {"normal", QB_FIELD_FINITE, 3, {d->normals.x, d->normals.y, d->normals.z}, d->normals.stride},
        };
        if ((st = check_influences(ctx, fn, d, J)) || (st = qb_check_fields(ctx, fn, f, 2, n, vertex_name, NULL)))
            return st;
    }
    *j = (qb_skin_job){.palette = palette, .joints = J, .k = d->influences, .jidx = d->joints,
                       .jstride = d->joint_stride, .w = d->weights, .wstride = d->weight_stride,
                       .p = {d->positions.x, d->positions.y, d->positions.z},
                       .pstride = d->positions.stride,
                       .op = {d->out_positions.x, d->out_positions.y, d->out_positions.z},
                       .opstride = d->out_positions.stride};
    /* batches of several MB stream from DRAM, where the hardware prefetchers alone do not
     * keep a thread's dozen streams ahead (docs/skinning.md) */
    j->prefetch = n >= QB_SKIN_PREFETCH_MIN;
    /* outputs of more than QB_SKIN_STREAM_MIN vertices cannot stay in cache: streaming stores
     * spare their read for ownership (a third of the write traffic), where every output is
     * an aligned SoA stream; a block's stores then land 64-byte aligned */
    const void *out3[] = {d->out_positions.x, d->out_positions.y, d->out_positions.z};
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
        /* a position and its normal side by side in each output vertex (ozz's 24-byte
         * vertices, most engines' layouts): the kernels store the six floats together */
        const qb_attr3_out *op = &d->out_positions, *on = &d->out_normals;
        j->pn_out = op->stride == on->stride && op->stride >= 6 * sizeof(float) && op->y == op->x + 1 &&
                    op->z == op->x + 2 && on->x == op->x + 3 && on->y == op->x + 4 && on->z == op->x + 5;
        j->pn_out += j->pn_out && op->stride == 6 * sizeof(float);
        const qb_attr3 *ip = &d->positions, *in = &d->normals;
        j->pn_in = ip->stride == 6 * sizeof(float) && in->stride == ip->stride && ip->y == ip->x + 1 &&
                   ip->z == ip->x + 2 && in->x == ip->x + 3 && in->y == ip->x + 4 && in->z == ip->x + 5;
    }
    return QB_OK;
}

static qb_status skin(qb_context *ctx, const char *fn, int dqs, const float *palette, size_t J,
                      const qb_skin_desc *desc)
{
    if (!ctx) return qb_fail(NULL, QB_ERR_INVALID_ARGUMENT, "%s: ctx is NULL", fn);
    qb_skin_job j;
    qb_status st = check_skin(ctx, fn, palette, J, desc, &j);
    if (st != QB_OK || desc->vertex_count == 0) return st;
    if (dqs) {
        j.pal_stride = 8;
        return ctx->exec->skin(ctx, 1, &j, desc->vertex_count);
    }
    /* LBS on large batches: a copy of the palette with 16-float (64-byte) records, so that
     * each joint's 3x4 matrix is one aligned load inside a cache line (48-byte records
     * straddle lines); the copy costs J x 64 bytes. Without memory, the caller's palette. */
    j.pal_stride = 12;
    float *padded = NULL;
    if (desc->vertex_count >= 16 * J && (padded = qb_aligned_alloc(J * 16 * sizeof(float)))) {
        for (size_t i = 0; i < J; i++) {
            memcpy(padded + 16 * i, palette + 12 * i, 12 * sizeof(float));
            memset(padded + 16 * i + 12, 0, 4 * sizeof(float));
        }
        j.palette = padded, j.pal_stride = 16;
    }
    st = ctx->exec->skin(ctx, 0, &j, desc->vertex_count);
    qb_aligned_free(padded);
    return st;
}

qb_status qb_skin_lbs(qb_context *ctx, const float *palette, size_t joint_count, const qb_skin_desc *desc)
{
    return skin(ctx, "qb_skin_lbs", 0, palette, joint_count, desc);
}

qb_status qb_skin_dqs(qb_context *ctx, const float *palette, size_t joint_count, const qb_skin_desc *desc)
{
    return skin(ctx, "qb_skin_dqs", 1, palette, joint_count, desc);
}
