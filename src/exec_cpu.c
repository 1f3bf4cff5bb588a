/*
 * The CPU executor: the context's kernel tables (src/ops.h, src/anim_jobs.h) over
 * qb_parallel_for. Each job is cut into element ranges; a range's kernel call sees the job
 * with its arrays offset to the range's start, so a kernel never knows the split.
 */
#include <math.h>

#include "context.h"
#include "parallel.h"

/* the fewest elements a thread takes, per kind of work (a core element, a sampled lane, a
 * skinned vertex, or an instance of a whole skeleton) */
#define GRAIN_OP 8192
#define GRAIN_SAMPLE 4096
#define GRAIN_SKIN 4096
#define GRAIN_L2M 256
#define GRAIN_BLEND 2048 /* elements (lanes x rows) */

/* ---- core operations ---------------------------------------------------------------------- */

typedef struct {
    qb_kernel f;
    const qb_op_desc *d;
    const qb_streams *s;
} op_range;

static void run_range(void *arg, size_t b, size_t e)
{
    const op_range *a = arg;
    qb_streams part;
    for (int k = 0; k < a->d->n_in; k++) part.in[k] = a->s->in[k] + b * a->d->in_stride[k];
    for (int k = 0; k < a->d->n_out; k++) part.out[k] = a->s->out[k] + b * a->d->out_stride[k];
    a->f(&part, e - b);
}

static qb_status cpu_run(qb_context *ctx, qb_op op, const qb_streams *s, size_t n)
{
    op_range a = {ctx->table->fn[op][ctx->accuracy], &qb_op_descs[op], s};
    int nt = qb_parallel_threads(ctx->threads, n, GRAIN_OP);
    if (nt == 1) a.f(s, n); /* the streams as given */
    else qb_parallel_run(nt, n, run_range, &a);
    return QB_OK;
}

/* ---- sampling ----------------------------------------------------------------------------- */

/* the job's lanes from b on, with track k added and outputs at k * ostride */
static qb_sample_job sample_part(const qb_sample_job *j, size_t b, size_t k, size_t ostride)
{
    qb_sample_job p = *j;
    size_t tb = (j->track_stride ? b : 0) + k, ob = b + k * ostride;
    p.off += tb, p.last += tb, p.t_lo += tb, p.t_hi += tb;
    if (j->time_stride) p.time += b;
    if (j->cursor) p.cursor += b;
    for (int c = 0; c < 4; c++) p.out_r[c] += ob;
    if (j->out_t[0])
        for (int c = 0; c < 3; c++) p.out_t[c] += ob;
    if (j->out_s) p.out_s += ob;
    return p;
}

typedef struct {
    const qb_context *ctx;
    const qb_sample_job *j;
    size_t n2, ostride;
} sample_range_arg;

static void sample_range(void *arg, size_t b, size_t e)
{
    const sample_range_arg *a = arg;
    for (size_t k = 0; k < a->n2; k++) {
        qb_sample_job p = sample_part(a->j, b, k, a->ostride);
        a->ctx->anim->sample(&p, e - b);
    }
}

static qb_status cpu_sample(qb_context *ctx, const qb_sample_job *j, size_t n, size_t n2, size_t ostride)
{
    if (n2 == 1 && qb_parallel_threads(ctx->threads, n, GRAIN_SAMPLE) == 1) {
        ctx->anim->sample(j, n); /* a clip at one time: the job as it is */
        return QB_OK;
    }
    sample_range_arg a = {ctx, j, n2, ostride};
    qb_parallel_for(ctx->threads, n, GRAIN_SAMPLE, sample_range, &a);
    return QB_OK;
}

/* One track at many times. The key segments are found here by a walk that continues from
 * the previous time while times increase (a binary search otherwise) and handed to the
 * kernel as cursor hints, which it verifies: the result never depends on the hints. */
#define HINT_CHUNK 512

static void track_range(void *arg, size_t b, size_t e)
{
    const sample_range_arg *a = arg;
    const qb_sample_job *j = a->j;
    const qb_clip *c = j->clip;
    size_t off = (size_t)j->off[0], last = (size_t)j->last[0], k = 0;
    float lo = j->t_lo[0], hi = j->t_hi[0], prev = -INFINITY;
    float hint[HINT_CHUNK];
    for (size_t at = b; at < e; at += HINT_CHUNK) {
        size_t m = e - at < HINT_CHUNK ? e - at : HINT_CHUNK;
        for (size_t i = 0; i < m; i++) {
            float t = qb_anim_wrap_time(j->time[at + i], j->loop, j->duration, lo, hi);
            if (!(t >= prev)) k = qb_anim_find_key(c->time, off, last, t);
            else
                while (k < last && c->time[off + k + 1] <= t) k++;
            prev = t == t ? t : -INFINITY;
            hint[i] = (float)k;
        }
        qb_sample_job p = sample_part(j, at, 0, 0);
        p.cursor = hint;
        a->ctx->anim->sample(&p, m);
    }
}

static qb_status cpu_sample_track(qb_context *ctx, const qb_sample_job *j, size_t n)
{
    sample_range_arg a = {ctx, j, 1, 0};
    qb_parallel_for(ctx->threads, n, GRAIN_SAMPLE, track_range, &a);
    return QB_OK;
}

/* ---- local to model and skinning ---------------------------------------------------------- */

typedef struct {
    const qb_context *ctx;
    const void *job;
    int dqs;
} job_range;

static void l2m_range(void *arg, size_t b, size_t e)
{
    const job_range *a = arg;
    a->ctx->anim->l2m(a->job, b, e);
}

static qb_status cpu_l2m(qb_context *ctx, const qb_l2m_job *j, size_t N)
{
    job_range a = {ctx, j, 0};
    qb_parallel_for(ctx->threads, N, GRAIN_L2M, l2m_range, &a);
    return QB_OK;
}

static void skin_range(void *arg, size_t b, size_t e)
{
    const job_range *a = arg;
    (a->dqs ? a->ctx->anim->skin_dqs : a->ctx->anim->skin_lbs)(a->job, b, e);
}

static qb_status cpu_skin(qb_context *ctx, int dqs, const qb_skin_job *j, size_t n)
{
    job_range a = {ctx, j, dqs};
    qb_parallel_for(ctx->threads, n, GRAIN_SKIN, skin_range, &a);
    return QB_OK;
}

/* ---- blending ---------------------------------------------------------------------------- */

/* threads split the lanes (joints of one character, instances of a crowd); each range runs
 * every row */
static void blend_range(void *arg, size_t b, size_t e)
{
    const job_range *a = arg;
    const qb_blend_job *j = a->job;
    a->ctx->anim->blend(j, 0, j->rows, b, e);
}

static qb_status cpu_blend(qb_context *ctx, const qb_blend_job *j)
{
    job_range a = {ctx, j, 0};
    size_t grain = j->rows == 1 ? GRAIN_BLEND : GRAIN_BLEND / j->rows; /* one character: no division */
    qb_parallel_for(ctx->threads, j->lanes, grain < QB_PAR_ALIGN ? QB_PAR_ALIGN : grain, blend_range, &a);
    return QB_OK;
}

const qb_exec qb_exec_cpu = {
    .run = cpu_run,
    .sample = cpu_sample,
    .sample_track = cpu_sample_track,
    .l2m = cpu_l2m,
    .skin = cpu_skin,
    .blend = cpu_blend,
};
