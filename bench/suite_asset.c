/*
 * `qbatch-bench --suite skinning --asset FILE [--instances N]`: the per-frame pipeline of a
 * real character (qbatch_asset.h): sample every joint (qb_sample_clip_instances3), local to
 * model (qb_local_to_model_affine_batch), the palette of every mesh
 * (qb_palette_matrices_affine) and LBS / DQS of every mesh, per backend; one thread and all
 * cores; one instance and a crowd of N at different times. Prints ns per joint, ns per
 * vertex, character-frames per second and the largest difference from the scalar backend;
 * then the two measurements behind the asset layer's choices: influences padded to the
 * mesh's most against vertices partitioned by influence count, and the real mesh's LBS
 * against synthetic data of the same size and influence count.
 */
#include <math.h>
#include <stdint.h>
#include <regex.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench.h"
#include "qbatch/qbatch_anim.h"
#include "qbatch/qbatch_asset.h"

#ifdef _OPENMP
#include <omp.h>
#else
static int omp_get_max_threads(void) { return 1; }
static int omp_get_thread_num(void) { return 0; }
#endif


static void *zalloc(size_t bytes)
{
    void *p = qb_aligned_alloc(bytes ? bytes : 64);
    if (!p) {
        fprintf(stderr, "qbatch-bench: out of memory\n");
        exit(3);
    }
    memset(p, 0, bytes ? bytes : 64);
    return p;
}

/* One worker's buffers: the poses and matrices of its instances, and one palette and one
 * skinned output per mesh and instance. */
typedef struct {
    qb_context *ctx;
    size_t n;           /* instances */
    float *times;       /* [n] */
    float *pose;        /* [10 J n] */
    qb_pose3_soa p;
    float *model;       /* [n J 12] */
    float **pal, **dq;  /* [mesh]: [12 P n], [8 P n] */
    float **out;        /* [mesh]: [6 V n] positions then normals, SoA per instance */
    double t_sample, t_l2m, t_pal, t_lbs, t_dqs;
} worker;

typedef struct {
    const qb_asset *a;
    const qb_asset_clip *clip;
    int rigid; /* DQS can run: every palette is rigid */
} scene;

static void worker_init(worker *w, const scene *s, qb_backend be, int threads, size_t n, size_t first,
                        size_t total)
{
    const qb_asset *a = s->a;
    const size_t J = a->joint_count;
    memset(w, 0, sizeof *w);
    qb_options o = {.backend = be, .threads = threads};
    if (qb_context_create(&o, &w->ctx)) w->ctx = NULL;
    w->n = n;
    w->times = zalloc(n * sizeof(float));
    for (size_t i = 0; i < n; i++) w->times[i] = s->clip->duration * ((float)(first + i) + 0.5f) / (float)total;
    const size_t m = J * n;
    w->pose = zalloc(10 * m * sizeof(float));
    float *b = w->pose;
    w->p = (qb_pose3_soa){{b, b + m, b + 2 * m, b + 3 * m}, {b + 4 * m, b + 5 * m, b + 6 * m},
                          {b + 7 * m, b + 8 * m, b + 9 * m}};
    w->model = zalloc(12 * m * sizeof(float));
    w->pal = zalloc(a->mesh_count * sizeof *w->pal);
    w->dq = zalloc(a->mesh_count * sizeof *w->dq);
    w->out = zalloc(a->mesh_count * sizeof *w->out);
    for (size_t k = 0; k < a->mesh_count; k++) {
        w->pal[k] = zalloc(12 * a->meshes[k].palette_count * n * sizeof(float));
        w->dq[k] = zalloc(8 * a->meshes[k].palette_count * n * sizeof(float));
        w->out[k] = zalloc(6 * a->meshes[k].vertex_count * n * sizeof(float));
    }
}

static void worker_free(worker *w, const scene *s)
{
    for (size_t k = 0; k < s->a->mesh_count; k++) free(w->pal[k]), free(w->dq[k]), free(w->out[k]);
    free(w->pal), free(w->dq), free(w->out), free(w->times), free(w->pose), free(w->model);
    qb_context_destroy(w->ctx);
}

/* LBS or DQS of one mesh, one call a part (qb_asset_part); outputs: positions then normals,
 * SoA over the mesh's vertices */
static qb_status skin_mesh(qb_context *ctx, const qb_asset_mesh *me, const float *palette, int dqs, float *o)
{
    const size_t n = me->vertex_count;
    for (size_t i = 0; i < me->part_count; i++) {
        const qb_asset_part *p = &me->parts[i];
        const size_t f = p->first, k = (size_t)p->influences;
        const float *nx = me->normals.x;
        qb_skin_desc d = {
            .vertex_count = p->count, .influences = p->influences,
            .joints = p->joints, .joint_stride = 2 * k, .weights = p->weights, .weight_stride = 4 * k,
            .positions = {me->positions.x + f, me->positions.y + f, me->positions.z + f, 4},
            .normals = {nx ? nx + f : NULL, nx ? me->normals.y + f : NULL, nx ? me->normals.z + f : NULL, 4},
            .out_positions = {o + f, o + n + f, o + 2 * n + f, 4},
            .out_normals = {o + 3 * n + f, o + 4 * n + f, o + 5 * n + f, 4}};
        qb_status st = dqs ? qb_skin_dqs(ctx, palette, me->palette_count, &d)
                           : qb_skin_lbs(ctx, palette, me->palette_count, &d);
        if (st) return st;
    }
    return QB_OK;
}

/* One frame of the worker's instances; stage times are added when `timed` > 0. Returns
 * non-zero on a failure (printed unless `timed` < 0: a probe). */
static int frame(worker *w, const scene *s, int dqs, int timed)
{
    const qb_asset *a = s->a;
    const size_t J = a->joint_count, n = w->n;
    qb_sample_mode mode = {QB_INTERP_SLERP, QB_WRAP_LOOP};
    double t0 = timer_now();
    if (qb_sample_clip_instances3(w->ctx, s->clip->clip, w->times, n, mode, w->p)) goto fail;
    double t1 = timer_now();
    qb_const_pose3_soa l = {{w->p.rotation.x, w->p.rotation.y, w->p.rotation.z, w->p.rotation.w},
                            {w->p.translation.x, w->p.translation.y, w->p.translation.z},
                            {w->p.scale.x, w->p.scale.y, w->p.scale.z}};
    if (qb_local_to_model_affine_batch(w->ctx, a->parents, J, n, l, w->model)) goto fail;
    double t2 = timer_now(), tp = 0, ts = 0;
    for (size_t i = 0; i < n; i++)
        for (size_t k = 0; k < a->mesh_count; k++) {
            const qb_asset_mesh *me = &a->meshes[k];
            const size_t P = me->palette_count;
            double u0 = timer_now();
            float *pal = w->pal[k] + 12 * P * i, *dq = w->dq[k] + 8 * P * i;
            if (qb_palette_matrices_affine(w->ctx, w->model + 12 * J * i, J, me->joint_remap, me->inverse_bind, P, pal))
                goto fail;
            if (dqs && qb_palette_dual_quats_from_matrices(w->ctx, pal, P, dq)) goto fail;
            double u1 = timer_now();
            if (skin_mesh(w->ctx, me, dqs ? dq : pal, dqs, w->out[k] + 6 * me->vertex_count * i)) goto fail;
            tp += u1 - u0, ts += timer_now() - u1;
        }
    if (timed > 0 && dqs) w->t_dqs += ts;
    else if (timed > 0) w->t_sample += t1 - t0, w->t_l2m += t2 - t1, w->t_pal += tp, w->t_lbs += ts;
    return 0;
fail:
    if (timed >= 0) fprintf(stderr, "qbatch-bench: %s\n", qb_context_last_error(w->ctx));
    return 1;
}

typedef struct {
    double sample, l2m, pal, lbs, dqs; /* ns per joint, joint, palette entry, vertex, vertex */
    double fps;                        /* character-frames per second, LBS pipeline */
    double diff;                       /* largest |position - scalar's| over every output */
    int ok;
} row;

static double max_diff(const scene *s, worker *w, worker *ref, size_t nw)
{
    double d = 0;
    for (size_t t = 0; t < nw; t++)
        for (size_t k = 0; k < s->a->mesh_count; k++) {
            size_t V = s->a->meshes[k].vertex_count;
            for (size_t i = 0; i < w[t].n; i++)
                for (size_t e = 0; e < 3 * V; e++) {
                    double x = fabs((double)w[t].out[k][6 * V * i + e] - ref[t].out[k][6 * V * i + e]);
                    if (x > d || isnan(x)) d = x;
                }
        }
    return d;
}

/* workers and library threads for `total` instances on `threads` cores: a crowd splits its
 * instances over workers of one thread each (an engine's job system); one instance runs on
 * one worker whose calls the library splits over the cores */
static size_t workers_of(size_t total, int threads, int *lib_threads)
{
    *lib_threads = total == 1 ? threads : 1;
    return total == 1 ? 1 : (size_t)threads < total ? (size_t)threads : total;
}

/* the workers of `total` instances on `threads` cores (*nw of them), or NULL when a context
 * cannot be made */
static worker *workers_new(const scene *s, qb_backend be, size_t total, int threads, size_t *nw)
{
    int lib;
    *nw = workers_of(total, threads, &lib);
    worker *w = zalloc(*nw * sizeof *w);
    for (size_t t = 0; t < *nw; t++) {
        size_t first = total * t / *nw, last = total * (t + 1) / *nw;
        worker_init(&w[t], s, be, lib, last - first, first, total);
        if (!w[t].ctx) {
            for (size_t u = 0; u <= t; u++) worker_free(&w[u], s);
            free(w);
            return NULL;
        }
    }
    return w;
}

/* samples taken again because another core was busy, and kept busy after their retries, over
 * the suite's rows (timer.c) */
static int redone_all, kept_all;

static void count_busy(const bench_row *br)
{
    redone_all += br->samples_redone, kept_all += br->busy_kept;
}

/* one frame of every worker, the workers side by side on their threads: timer.c's call */
typedef struct {
    const scene *s;
    worker *w;
    size_t nw;
    int dqs;
    long frames; /* the calls made, warm-up and retaken samples included */
} frames_arg;

static int frames_call(void *p, size_t n)
{
    (void)n;
    frames_arg *f = p;
    int bad = 0;
#pragma omp parallel for num_threads((int)f->nw) schedule(static, 1) reduction(| : bad)
    for (long t = 0; t < (long)f->nw; t++) bad |= frame(&f->w[t], f->s, f->dqs, 1);
    f->frames++;
    return bad;
}

/* runs the pipeline on `threads` cores over `total` instances through timer.c's timer_measure
 * (warm batches, calls a sample filling min_time with its floor, busy samples redone): frames a
 * second from the median sample; the stage times are means over every frame it ran */
static row measure(const scene *s, qb_backend be, size_t total, int threads, int reps, double min_time, worker *ref)
{
    row r = {0};
    const qb_asset *a = s->a;
    size_t nw;
    worker *w = workers_new(s, be, total, threads, &nw);
    if (!w) return r;
    int bad = 0;
    long frames[2] = {0, 0};
    for (int dqs = 0; dqs <= s->rigid && !bad; dqs++) {
        frames_arg fa = {s, w, nw, dqs, 0};
        bench_row br = {.backend = (int)be, .threads = threads};
        bad = timer_measure(frames_call, &fa, 1, min_time, reps, 0, &br) != 0;
        count_busy(&br);
        frames[dqs] = fa.frames;
        if (!dqs && !bad) {
            r.fps = (double)total / br.med_s;
            if (ref) r.diff = max_diff(s, w, ref, nw);
        }
    }
    if (bad) goto out;
    /* stage times: the sum over workers, per unit (one thread's view of the work) */
    double ts = 0, tl = 0, tp = 0, tb = 0, td = 0;
    for (size_t t = 0; t < nw; t++) ts += w[t].t_sample, tl += w[t].t_l2m, tp += w[t].t_pal, tb += w[t].t_lbs, td += w[t].t_dqs;
    size_t V = 0, P = 0;
    for (size_t k = 0; k < a->mesh_count; k++) V += a->meshes[k].vertex_count, P += a->meshes[k].palette_count;
    const double fl = (double)frames[0] * (double)total, fd = (double)frames[1] * (double)total;
    const double jf = fl * (double)a->joint_count;
    r.sample = ts / jf * 1e9;
    r.l2m = tl / jf * 1e9;
    r.pal = tp / (fl * (double)P) * 1e9;
    r.lbs = tb / (fl * (double)V) * 1e9;
    r.dqs = s->rigid ? td / (fd * (double)V) * 1e9 : NAN;
    r.ok = 1;
out:
    for (size_t t = 0; t < nw; t++) worker_free(&w[t], s);
    free(w);
    return r;
}

/* the scalar outputs of `total` instances on `threads` workers, kept as the reference */
static worker *reference(const scene *s, size_t total, int threads)
{
    size_t nw;
    worker *w = workers_new(s, QB_BACKEND_SCALAR, total, threads, &nw);
    for (size_t t = 0; w && t < nw; t++) frame(&w[t], s, 0, 0);
    return w;
}

/* one LBS of a mesh: timer.c's call */
typedef struct {
    qb_context *ctx;
    const qb_asset_mesh *me;
    const float *pal;
    float *out;
} lbs_arg;

static int lbs_call(void *p, size_t n)
{
    (void)n;
    const lbs_arg *a = p;
    return skin_mesh(a->ctx, a->me, a->pal, 0, a->out) != QB_OK;
}

/* ns per vertex of LBS of one mesh (timer_measure's median): partitioned by influence count as
 * loaded (one call a part), or every vertex padded with zero weights to the mesh's most (one
 * call) */
static double lbs_layout(const qb_asset_mesh *me, qb_backend be, const float *pal, int padded, int reps,
                         double min_time)
{
    qb_options o = {.backend = be, .threads = 1};
    qb_context *ctx;
    if (qb_context_create(&o, &ctx)) return NAN;
    const size_t V = me->vertex_count, K = (size_t)me->influences;
    float *out = zalloc(6 * V * sizeof(float));
    qb_asset_mesh pm = *me;
    qb_asset_part one;
    float *w = NULL;
    uint16_t *j = NULL;
    if (padded && me->part_count > 1) {
        w = zalloc(V * K * sizeof(float));
        j = zalloc(V * K * sizeof(uint16_t));
        for (size_t i = 0; i < me->part_count; i++) {
            const qb_asset_part *p = &me->parts[i];
            for (size_t v = 0; v < p->count; v++)
                for (int e = 0; e < p->influences; e++) {
                    w[(p->first + v) * K + (size_t)e] = p->weights[v * (size_t)p->influences + (size_t)e];
                    j[(p->first + v) * K + (size_t)e] = p->joints[v * (size_t)p->influences + (size_t)e];
                }
        }
        one = (qb_asset_part){0, V, (int)K, j, w};
        pm.part_count = 1, pm.parts = &one;
    }
    lbs_arg la = {ctx, &pm, pal, out};
    bench_row br = {.backend = (int)be, .threads = 1};
    double med = timer_measure(lbs_call, &la, 1, min_time, reps, 0, &br) ? NAN : br.med_s / (double)V * 1e9;
    count_busy(&br);
    free(out), free(w), free(j);
    qb_context_destroy(ctx);
    return med;
}

/* ns per vertex of LBS on synthetic data: V vertices, K influences each (random joints and
 * weights), P palette entries, as the synthetic skinning suite makes them */
static double lbs_synthetic(size_t V, int K, size_t P, qb_backend be, const float *pal, int reps, double min_time)
{
    uint64_t x = 88172645463325252ull;
#define RND() (x ^= x << 13, x ^= x >> 7, x ^= x << 17, (double)(x >> 11) / 9007199254740992.0)
    float *pos = zalloc(6 * V * sizeof(float)), *w = zalloc(V * (size_t)K * sizeof(float));
    uint16_t *j = zalloc(V * (size_t)K * sizeof(uint16_t));
    for (size_t v = 0; v < 6 * V; v++) pos[v] = (float)RND();
    for (size_t v = 0; v < V; v++) {
        double sum = 0;
        for (int i = 0; i < K; i++) sum += w[v * (size_t)K + (size_t)i] = (float)(RND() + 0.01);
        for (int i = 0; i < K; i++) {
            w[v * (size_t)K + (size_t)i] = (float)(w[v * (size_t)K + (size_t)i] / sum);
            j[v * (size_t)K + (size_t)i] = (uint16_t)(RND() * (double)P);
        }
    }
#undef RND
    qb_asset_part one = {0, V, K, j, w};
    qb_asset_mesh me = {.vertex_count = V, .influences = K, .part_count = 1, .parts = &one,
                        .positions = {pos, pos + V, pos + 2 * V}, .normals = {pos + 3 * V, pos + 4 * V, pos + 5 * V},
                        .palette_count = P};
    double r = lbs_layout(&me, be, pal, 0, reps, min_time);
    free(pos), free(w), free(j);
    return r;
}

/* the row is selected: --benchmark_filter's regex matches its name */
static int want(const regex_t *re, const char *name) { return !re || regexec(re, name, 0, NULL, 0) == 0; }

int bench_asset_suite(const bench_config *c)
{
    const char *path = c->asset_path;
    const size_t instances = c->instances ? c->instances : 16;
    const int reps = c->repeat_given ? c->repeat : 31;
    const double min_time = c->min_time;
    regex_t re_, *re = NULL;
    if (c->filter && regcomp(&re_, c->filter, REG_EXTENDED | REG_NOSUB) == 0) re = &re_;
    qb_context *ctx;
    if (qb_context_create(NULL, &ctx)) return 3;
    qb_asset *a;
    if (qb_asset_load(ctx, path, QB_ASSET_NEED_ANIMATION | QB_ASSET_NEED_MESH, &a)) {
        fprintf(stderr, "qbatch-bench: %s\n", qb_context_last_error(ctx));
        qb_context_destroy(ctx);
        return 2;
    }
    scene s = {.a = a, .clip = &a->clips[0], .rigid = 1};
    size_t V = 0, P = 0, maxP = 1;
    for (size_t k = 0; k < a->mesh_count; k++) {
        V += a->meshes[k].vertex_count, P += a->meshes[k].palette_count;
        if (a->meshes[k].palette_count > maxP) maxP = a->meshes[k].palette_count;
    }
    /* DQS runs when every palette of the clip's middle frame is rigid */
    {
        worker w;
        worker_init(&w, &s, QB_BACKEND_SCALAR, 1, 1, 0, 1);
        if (!w.ctx || frame(&w, &s, 1, -1)) s.rigid = 0;
        worker_free(&w, &s);
    }
    const int cores = omp_get_max_threads();
    qb_backend bes[] = {QB_BACKEND_SCALAR, QB_BACKEND_SSE41, QB_BACKEND_AVX2, QB_BACKEND_AVX512, QB_BACKEND_OPENCL};
    size_t counts[2] = {1, instances};
    int thr[BENCH_MAX_THREADS] = {1, cores}, nth = cores > 1 ? 2 : 1;
    if (c->n_threads) { /* --threads: those counts (all: every core) */
        nth = c->n_threads;
        for (int t = 0; t < nth; t++) thr[t] = c->threads[t] == QB_THREADS_ALL ? cores : c->threads[t];
    }
    /* the rows selected, counted before anything is printed or timed */
    int selected = 0;
    for (int ci = 0; ci < 2; ci++)
        for (int ti = 0; ti < nth; ti++)
            for (size_t b = 0; b < sizeof bes / sizeof bes[0]; b++) {
                char name[160];
                snprintf(name, sizeof name, "pipeline/%s/instances:%zu/threads:%d", qb_backend_name(bes[b]),
                         counts[ci], thr[ti]);
                selected += suite_backend_picked(c, bes[b]) && want(re, name) && !(bes[b] == QB_BACKEND_OPENCL && thr[ti] != 1);
            }
    for (size_t k = 0; k < a->mesh_count; k++) {
        char name[160];
        snprintf(name, sizeof name, "layouts/%s", a->meshes[k].name[0] ? a->meshes[k].name : "(unnamed)");
        selected += want(re, name);
    }
    if (!selected) {
        fprintf(stderr, "qbatch-bench: %s matches no row of the asset suite (rows: "
                        "pipeline/BACKEND/instances:N/threads:T, layouts/MESH)\n",
                c->filter ? "--benchmark_filter" : "--backend");
        qb_asset_destroy(a);
        qb_context_destroy(ctx);
        if (re) regfree(re);
        return 2;
    }
    printf("qbatch-bench --suite skinning --asset %s --instances %zu\n", path, instances);
    printf("%zu joints, clip '%s' (%.3g s), %zu meshes: %zu vertices after welding, %zu palette entries%s\n",
           a->joint_count, s.clip->name, (double)s.clip->duration, a->mesh_count, V, P,
           s.rigid ? "" : "; DQS n/a (a palette is not rigid)");
    printf("one frame: sample every joint (slerp), local to model (affine), palettes and LBS (and DQS) of\n"
           "every mesh; median of %d samples (%.3g s of frames a row); ns per joint (sample, l2m), per\n"
           "palette entry, per vertex; character-frames per second of the LBS pipeline; max |position -\n"
           "scalar's|. Rows: pipeline/BACKEND/instances:N/threads:T, layouts/MESH (--benchmark_filter).\n\n",
           reps, min_time);
    printf("%-8s %9s %8s %7s %7s %7s %7s %7s %12s %10s\n", "backend", "instances", "threads", "sample",
           "l2m", "palette", "lbs", "dqs", "frames/s", "max diff");
    for (int ci = 0; ci < 2; ci++)
        for (int ti = 0; ti < nth; ti++) {
            char name[160];
            int any = 0;
            for (size_t b = 0; b < sizeof bes / sizeof bes[0]; b++) {
                snprintf(name, sizeof name, "pipeline/%s/instances:%zu/threads:%d", qb_backend_name(bes[b]),
                         counts[ci], thr[ti]);
                any |= want(re, name) && suite_backend_picked(c, bes[b]);
            }
            if (!any) continue;
            worker *ref = reference(&s, counts[ci], thr[ti]);
            int lib;
            size_t nw = workers_of(counts[ci], thr[ti], &lib);
            for (size_t b = 0; b < sizeof bes / sizeof bes[0]; b++) {
                if (!suite_backend_picked(c, bes[b])) continue;
                /* OpenCL: the device's own parallelism, one host thread */
                if (bes[b] == QB_BACKEND_OPENCL && thr[ti] != 1) continue;
                snprintf(name, sizeof name, "pipeline/%s/instances:%zu/threads:%d", qb_backend_name(bes[b]),
                         counts[ci], thr[ti]);
                if (!want(re, name)) continue;
                row r = measure(&s, bes[b], counts[ci], thr[ti], reps, min_time, ref);
                if (!r.ok) {
                    printf("%-8s %9zu %8d   failed\n", qb_backend_name(bes[b]), counts[ci], thr[ti]);
                    continue;
                }
                printf("%-8s %9zu %8d %7.2f %7.2f %7.2f %7.3f %7.3f %12.0f %10.2g\n", qb_backend_name(bes[b]),
                       counts[ci], thr[ti], r.sample, r.l2m, r.pal, r.lbs, r.dqs, r.fps, r.diff);
            }
            if (ref) {
                for (size_t t = 0; t < nw; t++) worker_free(&ref[t], &s);
                free(ref);
            }
        }
    /* the layout measurement and the synthetic comparison, best CPU backend (of those
     * --backend names), one thread */
    qb_backend best = QB_BACKEND_SCALAR;
    for (size_t b = 0; b + 1 < sizeof bes / sizeof bes[0]; b++)
        if (suite_backend_picked(c, bes[b])) best = bes[b];
    int layouts = 0;
    for (size_t k = 0; k < a->mesh_count; k++) {
        char name[160];
        snprintf(name, sizeof name, "layouts/%s", a->meshes[k].name[0] ? a->meshes[k].name : "(unnamed)");
        layouts += want(re, name);
    }
    if (!layouts) goto done;
    float *pal = zalloc(12 * maxP * sizeof(float));
    for (size_t e = 0; e < maxP; e++) {
        static const float m[12] = {0.8f, -0.6f, 0, 0.1f, 0.6f, 0.8f, 0, 0.2f, 0, 0, 1, 0.3f};
        memcpy(pal + 12 * e, m, sizeof m);
    }
    printf("\nLBS layouts, %s, one thread, ns per vertex (median of %d): vertices partitioned by\n"
           "influence count (as loaded: one call a count) against every vertex padded with zero\n"
           "weights to the mesh's most (one call), and synthetic data of the same size, most\n"
           "influences and palette (random; the ratio is the real mesh's against it):\n", qb_backend_name(best), reps);
    printf("%-24s %8s %3s %12s %9s %10s %8s\n", "mesh", "vertices", "k", "partitioned", "padded", "synthetic", "ratio");
    for (size_t k = 0; k < a->mesh_count; k++) {
        const qb_asset_mesh *me = &a->meshes[k];
        char name[160];
        snprintf(name, sizeof name, "layouts/%s", me->name[0] ? me->name : "(unnamed)");
        if (!want(re, name)) continue;
        double part = lbs_layout(me, best, pal, 0, reps, min_time), pad = lbs_layout(me, best, pal, 1, reps, min_time);
        double syn = lbs_synthetic(me->vertex_count, me->influences, me->palette_count, best, pal, reps, min_time);
        printf("%-24.24s %8zu %3d %12.3f %9.3f %10.3f %7.2fx\n", me->name[0] ? me->name : "(unnamed)",
               me->vertex_count, me->influences, part, pad, syn, part / syn);
    }
    free(pal);
done:
    if (redone_all + kept_all)
        printf("\nnote: %d samples taken again because another core was over %.0f %% busy during them; %d kept "
               "busy after their retries (/proc/stat)\n", redone_all, 100 * TIMER_BUSY_SHARE, kept_all);
    if (re) regfree(re);
    qb_asset_destroy(a);
    qb_context_destroy(ctx);
    return 0;
}
