/*
 * Concurrency: 16 threads on one context. For each backend, a table of mixed calls (every
 * operation of qbt_ops, both accuracies where they differ, n = 1, 17, 1000, 4099, misaligned
 * pointers, in-place calls, clip sampling on one shared clip) is run once single-threaded for
 * the reference outputs; then 16 threads loop over the table, each in its own shuffled order,
 * all on the same contexts, each writing into its own output buffers, and every output must be
 * bit-identical (memcmp) to the reference. They run for QBT_STRESS_SECONDS (default 1.0) a
 * backend. The same program runs under ThreadSanitizer (setup.sh's TSan build).
 */
#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <cmocka.h>

#include "support/anim.h"
#include "support/cases.h"
#include "support/qbt.h"

#define STRESS_THREADS 16
#define MAX_JOBS 160

/* One call of the table. Core calls: op on the inputs `in` (shared, read-only), writing into
 * the caller's outputs; in_place >= 0: the outputs are the caller's copy of input streams
 * in_place .. in_place + n_out - 1, called with in == out for those streams. Clip calls: one
 * qb_sample_clip at `time` with `mode`, optionally through the caller's own cursor. */
typedef struct {
    const qbt_op *op; /* NULL: a clip call */
    int acc;          /* which context: [QB_ACCURACY_HIGH] or [QB_ACCURACY_FAST] */
    size_t n;
    int skew;
    int in_place;
    qbt_buffers in;   /* inputs; ref's outputs live in ref */
    qbt_buffers ref;
    float time;       /* clip calls */
    qb_sample_mode mode;
    int use_cursor;
    pose_buf ref_pose;
    char label[96];
} job;

typedef struct {
    int jobs;
    job j[MAX_JOBS];
    qb_context *ctx[2];
    test_clip *clip; /* sampled on ctx[HIGH] */
    double seconds;
    pthread_barrier_t start;
} table;

typedef struct {
    table *t;
    int id;
    unsigned long long calls;
    char failure[256]; /* the first mismatch, "" when none */
} worker;

static size_t pose_floats(void) { return 8 * (CLIP_TRACKS + 32); }

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Runs job j on ctx into out (a core call's output buffers, allocated like j->in with j->skew)
 * or pose (a clip call), with cursor for clip calls that use one. */
static qb_status run_job(const table *t, const job *j, qbt_buffers *out, pose_buf *pose,
                         qb_sample_cursor *cursor)
{
    qb_context *ctx = t->ctx[j->acc];
    if (!j->op)
        return qb_sample_clip(ctx, t->clip->clip, j->time, j->mode, j->use_cursor ? cursor : NULL,
                              pose_out(pose));
    const qbt_op *op = j->op;
    const float *in[QBT_MAX_STREAMS];
    for (int k = 0; k < op->n_in; k++) in[k] = j->in.in[k];
    if (j->in_place >= 0)
        for (int k = 0; k < op->n_out; k++) {
            int s = j->in_place + k;
            memcpy(out->out[k], j->in.in[s], j->n * (size_t)op->in_stride[s] * sizeof(float));
            in[s] = out->out[k];
        }
    return op->call(ctx, in, out->out, j->n);
}

/* the first output stream of a core call that differs from the reference, or -1 */
static int differs(const job *j, const qbt_buffers *out, const pose_buf *pose, size_t *elem)
{
    if (!j->op) {
        const float *a = pose->block, *b = j->ref_pose.block;
        for (size_t i = 0; i < pose_floats(); i++)
            if (memcmp(&a[i], &b[i], sizeof(float))) return *elem = i % (CLIP_TRACKS + 32), (int)(i / (CLIP_TRACKS + 32));
        return -1;
    }
    for (int k = 0; k < j->op->n_out; k++) {
        size_t len = j->n * (size_t)j->op->out_stride[k];
        if (memcmp(out->out[k], j->ref.out[k], len * sizeof(float)) == 0) continue;
        for (size_t i = 0; i < len; i++)
            if (memcmp(&out->out[k][i], &j->ref.out[k][i], sizeof(float)))
                return *elem = i / (size_t)j->op->out_stride[k], k;
    }
    return -1;
}

static void *work(void *arg)
{
    worker *w = arg;
    table *t = w->t;
    qbt_buffers *out = calloc((size_t)t->jobs, sizeof *out);
    pose_buf *pose = calloc((size_t)t->jobs, sizeof *pose);
    int order[MAX_JOBS];
    qb_sample_cursor *cursor = NULL;
    if (!out || !pose || qb_sample_cursor_create(t->clip->clip, &cursor) != QB_OK) {
        snprintf(w->failure, sizeof w->failure, "thread %d: setup failed", w->id);
        pthread_barrier_wait(&t->start);
        goto done;
    }
    for (int i = 0; i < t->jobs; i++) {
        const job *j = &t->j[i];
        if (j->op && qbt_alloc(&out[i], j->op, j->n, j->skew)) {
            snprintf(w->failure, sizeof w->failure, "thread %d: out of memory", w->id);
            break;
        }
        if (!j->op) pose[i] = pose_alloc(CLIP_TRACKS, j->skew);
        order[i] = i;
    }
    pthread_barrier_wait(&t->start);
    if (w->failure[0]) goto done;
    uint64_t rng = 0x51ED + (uint64_t)w->id * 0x9E3779B97F4A7C15ull;
    double end = now() + t->seconds;
    do {
        /* a fresh order every pass; the same start differs thread by thread */
        for (int i = t->jobs - 1; i > 0; i--) {
            int r = (int)(qbt_next(&rng) % (uint64_t)(i + 1)), x = order[i];
            order[i] = order[r], order[r] = x;
        }
        for (int o = 0; o < t->jobs; o++) {
            const job *j = &t->j[order[o]];
            qbt_buffers *b = &out[order[o]];
            pose_buf *p = &pose[order[o]];
            /* stale results must not pass for new ones */
            if (j->op)
                for (int k = 0; k < j->op->n_out; k++)
                    memset(b->out[k], 0xA5, j->n * (size_t)j->op->out_stride[k] * sizeof(float));
            else
                memset(p->block, 0, pose_floats() * sizeof(float));
            qb_status st = run_job(t, j, b, p, cursor);
            w->calls++;
            size_t elem = 0;
            int k = st == QB_OK ? differs(j, b, p, &elem) : -1;
            if (st != QB_OK || k >= 0) {
                if (st != QB_OK)
                    snprintf(w->failure, sizeof w->failure, "%s: thread %d, call %llu: %s (%s)", j->label,
                             w->id, w->calls, qb_status_string(st), qb_context_last_error(t->ctx[j->acc]));
                else
                    snprintf(w->failure, sizeof w->failure,
                             "%s: thread %d, call %llu: output stream %d element %zu differs from the "
                             "single-threaded run", j->label, w->id, w->calls, k, elem);
                goto done;
            }
        }
    } while (now() < end);
done:
    if (out)
        for (int i = 0; i < t->jobs; i++) qbt_free(&out[i]);
    if (pose)
        for (int i = 0; i < t->jobs; i++) free(pose[i].block);
    free(out), free(pose);
    qb_sample_cursor_destroy(cursor);
    return NULL;
}

static void add_core(table *t, const qbt_op *op, int acc, size_t n, int skew, int in_place, uint64_t seed)
{
    assert_true(t->jobs < MAX_JOBS);
    job *j = &t->j[t->jobs++];
    memset(j, 0, sizeof *j);
    j->op = op, j->acc = acc, j->n = n, j->skew = skew, j->in_place = in_place;
    assert_int_equal(qbt_alloc(&j->in, op, n, skew), 0);
    assert_int_equal(qbt_alloc(&j->ref, op, n, skew), 0);
    qbt_fill_mixed(&j->in, 0, seed);
    snprintf(j->label, sizeof j->label, "%s %s n=%zu skew=%d%s", op->name, acc ? "FAST" : "HIGH", n, skew,
             in_place >= 0 ? " in-place" : "");
}

static void add_clip(table *t, float time, int mode, int use_cursor, int skew)
{
    assert_true(t->jobs < MAX_JOBS);
    job *j = &t->j[t->jobs++];
    memset(j, 0, sizeof *j);
    j->acc = QB_ACCURACY_HIGH, j->n = CLIP_TRACKS, j->skew = skew, j->in_place = -1;
    j->time = time, j->mode = modes[mode], j->use_cursor = use_cursor;
    j->ref_pose = pose_alloc(CLIP_TRACKS, skew);
    snprintf(j->label, sizeof j->label, "qb_sample_clip mode %d t=%g n=%d%s", mode, (double)time, CLIP_TRACKS,
             use_cursor ? " cursor" : "");
}

static double stress_seconds(void)
{
    const char *e = getenv("QBT_STRESS_SECONDS");
    double s = e ? strtod(e, NULL) : 1.0;
    return s >= 0 ? s : 1.0;
}

static void test_stress(void **state)
{
    qb_backend b = qbt_case_backend(state);
    table *t = calloc(1, sizeof *t);
    assert_non_null(t);
    t->seconds = stress_seconds();
    for (int a = 0; a < 2; a++) t->ctx[a] = make_ctx(b, (qb_accuracy)a, 1);
    t->clip = calloc(1, sizeof *t->clip);
    assert_non_null(t->clip);
    make_clip(t->ctx[QB_ACCURACY_HIGH], t->clip, 0xC11F);

    /* every operation, both accuracies where they differ, four sizes, misaligned (skew 1..3 floats)
     * for half the calls */
    static const size_t sizes[] = {1, 17, 1000, 4099};
    uint64_t seed = 1;
    for (int i = 0; i < qbt_op_count; i++)
        for (int a = 0; a <= qbt_ops[i].uses_accuracy; a++)
            for (int s = 0; s < 4; s++)
                add_core(t, &qbt_ops[i], a, sizes[s], (int)((seed + (uint64_t)s) % 2 ? (seed + (uint64_t)s) % 4 : 0), -1,
                         seed), seed++;
    /* exact in place: out == q0 (slerp, nlerp, the AoS slerp, interp_lie), out == a (quat_mul),
     * out == q (quat_normalize, quat_conjugate; quat_log and to_euler into q's first three
     * streams), out == p (rotate: input streams 4..6) */
    static const struct { const char *op; int first; } inplace[] = {
        {"slerp", 0}, {"nlerp", 0}, {"slerp_aos", 0}, {"quat_mul", 0}, {"quat_normalize", 0}, {"rotate", 4},
        {"quat_conjugate", 0}, {"quat_log", 0}, {"quat_interp_lie", 0}, {"quat_to_euler_zxz", 0}};
    for (size_t i = 0; i < sizeof inplace / sizeof inplace[0]; i++) {
        const qbt_op *op = qbt_find_op(inplace[i].op);
        assert_non_null(op);
        for (int a = 0; a <= op->uses_accuracy; a++)
            add_core(t, op, a, i % 2 ? 1000 : 17, (int)(i % 3), inplace[i].first, seed++);
    }
    /* one shared clip, read-only: every mode, times inside, at the ends and outside (loops) */
    static const float times[] = {-0.5f, 0.0f, 0.37f, 1.01f, 1.999f, 3.7f};
    for (int m = 0; m < 6; m++)
        for (int k = 0; k < 2; k++) add_clip(t, times[(m + 3 * k) % 6], m, k, (m + k) % 3);

    /* the single-threaded reference, on the same contexts */
    for (int i = 0; i < t->jobs; i++) {
        job *j = &t->j[i];
        qb_sample_cursor *cur = NULL;
        if (!j->op) assert_int_equal(qb_sample_cursor_create(t->clip->clip, &cur), QB_OK);
        qb_status st = run_job(t, j, &j->ref, &j->ref_pose, cur);
        qb_sample_cursor_destroy(cur);
        if (st != QB_OK) fail_msg("%s: reference run: %s (%s)", j->label, qb_status_string(st),
                                  qb_context_last_error(t->ctx[j->acc]));
    }

    worker w[STRESS_THREADS];
    pthread_t th[STRESS_THREADS];
    assert_int_equal(pthread_barrier_init(&t->start, NULL, STRESS_THREADS), 0);
    double t0 = now();
    for (int i = 0; i < STRESS_THREADS; i++) {
        w[i] = (worker){.t = t, .id = i};
        assert_int_equal(pthread_create(&th[i], NULL, work, &w[i]), 0);
    }
    unsigned long long calls = 0;
    int bad = 0;
    for (int i = 0; i < STRESS_THREADS; i++) {
        pthread_join(th[i], NULL);
        calls += w[i].calls;
        if (w[i].failure[0]) print_error("%s: %s\n", qb_backend_name(b), w[i].failure), bad++;
    }
    double wall = now() - t0;
    pthread_barrier_destroy(&t->start);
    print_message("stress/%s: %llu calls (%d kinds) by %d threads on one context per accuracy in %.2f s\n",
                  qb_backend_name(b), calls, t->jobs, STRESS_THREADS, wall);

    for (int i = 0; i < t->jobs; i++) {
        qbt_free(&t->j[i].in), qbt_free(&t->j[i].ref);
        free(t->j[i].ref_pose.block);
    }
    qb_clip_destroy(t->clip->clip);
    free(t->clip);
    for (int a = 0; a < 2; a++) qb_context_destroy(t->ctx[a]);
    free(t);
    if (bad) fail_msg("%d of %d threads saw a result differ from the single-threaded run", bad, STRESS_THREADS);
}

/* Threads failing on one context at once each read their own failure's message: thread k
 * passes a non-unit q1 at element k + 1 and must find "element k + 1" named. */
typedef struct {
    qb_context *ctx;
    int id, iters, wrong;
    char seen[160];
} msg_worker;

static void *msg_work(void *arg)
{
    msg_worker *m = arg;
    enum { N = 64 };
    float q[4][N], p[4][N], t[N], o[4][N];
    for (int i = 0; i < N; i++) {
        for (int c = 0; c < 4; c++) q[c][i] = p[c][i] = c == 3;
        t[i] = 0.5f;
    }
    p[3][m->id + 1] = 2; /* |q1| = 2 at element id + 1 */
    char want[32];
    snprintf(want, sizeof want, "element %d of q1", m->id + 1);
    for (int k = 0; k < m->iters; k++) {
        qb_status st = qb_slerp(m->ctx, (qb_const_quat_soa){q[0], q[1], q[2], q[3]}, (qb_const_quat_soa){p[0], p[1], p[2], p[3]},
                                t, (qb_quat_soa){o[0], o[1], o[2], o[3]}, N);
        const char *msg = qb_context_last_error(m->ctx);
        if (st != QB_ERR_INVALID_INPUT || !strstr(msg, want)) {
            if (!m->wrong++) snprintf(m->seen, sizeof m->seen, "%s", msg);
        }
    }
    return NULL;
}

static void test_messages_per_thread(void **state)
{
    qb_backend b = qbt_case_backend(state);
    qb_context *c = make_ctx(b, QB_ACCURACY_HIGH, 1);
    msg_worker w[8];
    pthread_t th[8];
    for (int i = 0; i < 8; i++) {
        w[i] = (msg_worker){.ctx = c, .id = i, .iters = b == QB_BACKEND_OPENCL ? 50 : 2000};
        assert_int_equal(pthread_create(&th[i], NULL, msg_work, &w[i]), 0);
    }
    int bad = 0;
    for (int i = 0; i < 8; i++) {
        pthread_join(th[i], NULL);
        if (w[i].wrong) print_error("thread %d: %d of %d messages not its own, e.g. \"%s\"\n", i, w[i].wrong, w[i].iters, w[i].seen), bad++;
    }
    qb_context_destroy(c);
    if (bad) fail_msg("%d of 8 threads read another thread's failure", bad);
}

int main(int argc, char **argv)
{
    static const qbt_case cases[] = {{"stress", test_stress, 1}, {"messages_per_thread", test_messages_per_thread, 1}};
    return qbt_run_cases("stress", cases, 2, NULL, 0, argc, argv);
}
