/*
 * --compare (and its compact form in every suite run): every backend and peer on the same
 * inputs of every input class of every selected operation, against qbt's long-double oracle
 * and against the scalar backend. Per (operation, backend, accuracy): max and mean absolute
 * component error, max angular error, max norm drift, max ulp distance from scalar, and
 * pass/fail against the documented bound (HIGH: t in [0, 1] and [-1, 2]; FAST: t in [0, 1]),
 * the same criterion as tests/checkasm.c. Peers are judged against qbatch's bound for
 * information only: they never change the exit status.
 */
#include "bench.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#ifdef _OPENMP
#include <omp.h>
static int cmp_threads(void) { return omp_get_num_procs(); }
#else
static int cmp_threads(void) { return 1; }
#endif

typedef struct {
    int backend;            /* -1 peer */
    const bench_peer *peer;
} target;

static qb_context *make_ctx(int backend, int acc)
{
    qb_options o = {0};
    o.backend = (qb_backend)backend, o.accuracy = acc < 0 ? QB_ACCURACY_HIGH : (qb_accuracy)acc, o.threads = 1;
    qb_context *c = NULL;
    return qb_context_create(&o, &c) == QB_OK ? c : NULL;
}

int compare_run(bench_report *r, size_t n)
{
    const bench_config *c = &r->cfg;
    bench_opsel ops[BENCH_MAX_OPS * 2 + 8];
    int n_ops = suite_ops(r, ops);
    target tg[QB_BACKEND_COUNT + BENCH_MAX_PEERS];
    int n_tg = 0;
    tg[n_tg++] = (target){QB_BACKEND_SCALAR, NULL};
    for (int b = QB_BACKEND_SCALAR + 1; b < QB_BACKEND_COUNT; b++) {
        int want = !c->backends_given;
        for (int i = 0; i < c->n_backends; i++) want |= c->backends[i] == b;
        if (want && qb_backend_available((qb_backend)b)) tg[n_tg++] = (target){b, NULL};
    }
    const bench_peer *pp;
    int np = bench_peers(&pp);
    for (int i = 0; i < np; i++) {
        int want = !c->backends_given;
        for (int k = 0; k < c->n_peers; k++) want |= c->peers[k] == &pp[i];
        if (want) tg[n_tg++] = (target){-1, &pp[i]};
    }
    free(r->cmp);
    r->cmp = calloc((size_t)(n_ops * n_tg + 1), sizeof *r->cmp);
    r->n_cmp = 0;
    if (!r->cmp) return -1;
    int failures = 0;
    float *ref[QBT_MAX_STREAMS] = {0};
    /* testing aid (docs/bench.md): scale every documented bound, e.g. 1e-6 to make them fail */
    double bound_scale = 1;
    const char *bs = getenv("QBATCH_BENCH_BOUND_SCALE");
    if (bs && atof(bs) > 0) bound_scale = atof(bs);
    for (int oi = 0; oi < n_ops; oi++) {
        const qbt_op *op = ops[oi].op;
        int acc = ops[oi].acc, a = acc < 0 ? QB_ACCURACY_HIGH : acc;
        qb_context *sc = make_ctx(QB_BACKEND_SCALAR, acc);
        bench_cmp *res[QB_BACKEND_COUNT + BENCH_MAX_PEERS] = {0};
        qb_context *ctx[QB_BACKEND_COUNT + BENCH_MAX_PEERS] = {0};
        for (int t = 0; t < n_tg; t++) {
            if (tg[t].peer && (strcmp(tg[t].peer->op, op->name) || acc == QB_ACCURACY_FAST)) continue;
            bench_cmp *e = &r->cmp[r->n_cmp++];
            memset(e, 0, sizeof *e);
            e->op = op, e->acc = acc, e->backend = tg[t].backend, e->peer = tg[t].peer;
            e->bound = op->bound[a] * bound_scale, e->worst_class = op->classes[0], e->ulp_valid = 1;
            res[t] = e;
            if (!tg[t].peer) ctx[t] = tg[t].backend == QB_BACKEND_SCALAR ? sc : make_ctx(tg[t].backend, acc);
        }
        qbt_buffers b;
        if (qbt_alloc(&b, op, n, 0)) return -1;
        for (int k = 0; k < op->n_out; k++) {
            ref[k] = malloc(n * (size_t)op->out_stride[k] * sizeof(float) + 64);
            if (!ref[k]) return -1;
        }
        double sum_abs[QB_BACKEND_COUNT + BENCH_MAX_PEERS] = {0};
        for (int cls = 0; cls < op->n_classes; cls++)
            for (int ex = 0; ex <= (op->has_t && a == QB_ACCURACY_HIGH); ex++) {
                data_fill(&b, r->cfg.seed + 7919u * (uint64_t)cls + 104729u * (uint64_t)ex, cls, ex);
                if (!sc || qbt_run(sc, &b) != QB_OK) return -1;
                for (int k = 0; k < op->n_out; k++)
                    memcpy(ref[k], b.out[k], n * (size_t)op->out_stride[k] * sizeof(float));
                for (int t = 0; t < n_tg; t++) {
                    bench_cmp *e = res[t];
                    if (!e) continue;
                    if (tg[t].peer) tg[t].peer->fn((const float *const *)b.in, b.out, n);
                    else if (!ctx[t] || qbt_run(ctx[t], &b) != QB_OK) {
                        e->max_abs = INFINITY;
                        continue;
                    }
                    double mx = 0, mn = 0, ang = 0, nrm = 0;
                    long long nn = (long long)n;
                    /* the long-double oracle dominates: every core (NaN errors map to +inf) */
#pragma omp parallel for schedule(static) reduction(max : mx, ang, nrm) reduction(+ : mn) num_threads(cmp_threads())
                    for (long long i = 0; i < nn; i++) {
                        float in[QBT_MAX_STREAMS * 4], out[QBT_MAX_STREAMS * 4];
                        qbt_gather_in(&b, (size_t)i, in);
                        qbt_gather_out(&b, (size_t)i, out);
                        qbt_err er = qbt_element_error(op, in, out);
                        double ea = isnan(er.abs_err) ? INFINITY : er.abs_err;
                        double eg = isnan(er.angle_err) ? INFINITY : er.angle_err;
                        double en = isnan(er.norm_err) ? INFINITY : er.norm_err;
                        if (ea > mx) mx = ea;
                        mn += ea;
                        if (eg > ang) ang = eg;
                        if (en > nrm) nrm = en;
                    }
                    double me;
                    uint32_t mu;
                    long long skipped = 0;
                    float *wg = data_weights(&b);
                    data_diff(&b, ref, wg, &me, &mu, &skipped);
                    qb_aligned_free(wg);
                    if (mu > e->max_ulp) e->max_ulp = mu;
                    sum_abs[t] += mn;
                    e->elements += (long long)n;
                    if (!(mx <= e->max_abs)) e->max_abs = mx, e->worst_class = op->classes[cls], e->worst_extrap = ex;
                    if (!(ang <= e->max_angle)) e->max_angle = ang;
                    if (!(nrm <= e->max_norm)) e->max_norm = nrm;
                }
            }
        for (int t = 0; t < n_tg; t++) {
            bench_cmp *e = res[t];
            if (!e) continue;
            e->mean_abs = e->elements ? sum_abs[t] / (double)e->elements : 0;
            e->pass = e->max_abs <= e->bound && e->max_norm <= e->bound;
            if (!e->pass && !e->peer) failures++;
            if (ctx[t] && ctx[t] != sc) qb_context_destroy(ctx[t]);
        }
        for (int k = 0; k < op->n_out; k++) free(ref[k]), ref[k] = NULL;
        qbt_free(&b);
        qb_context_destroy(sc);
    }
    return failures;
}
