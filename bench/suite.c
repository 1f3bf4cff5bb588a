/* Suites and filters -> the rows to time; sizes chosen from the cache hierarchy. */
#include "bench.h"

#include <math.h>
#include <regex.h>
#include <stdlib.h>
#include <string.h>


const char *level_name(bench_level l)
{
    static const char *const n[] = {"L1", "L2", "L3", "DRAM"};
    return n[l];
}

bench_level level_of(const bench_machine *m, size_t bytes)
{
    if (bytes <= (size_t)m->l1d) return LEVEL_L1;
    if (bytes <= (size_t)m->l2) return LEVEL_L2;
    if (bytes <= (size_t)m->l3_effective) return LEVEL_L3;
    return LEVEL_DRAM;
}

/* round down to `digits` significant decimal digits */
static size_t round_sig(double v, int digits)
{
    if (v < 1) return 1;
    double p = pow(10, floor(log10(v)) - digits + 1);
    return (size_t)(floor(v / p) * p);
}

#define BPE 52 /* the largest bytes per element of the core operations (slerp, nlerp) */

static void add_size(bench_sizes *s, size_t n, bench_level l, const char *why)
{
    for (int i = 0; i < s->n_sizes; i++)
        if (s->sizes[i] == n) return;
    if (s->n_sizes >= BENCH_MAX_SIZES) return;
    s->sizes[s->n_sizes] = n, s->levels[s->n_sizes] = l;
    snprintf(s->why[s->n_sizes], sizeof s->why[0], "%s", why);
    s->n_sizes++;
}

static int cmp_size(const void *a, const void *b)
{
    size_t x = *(const size_t *)a, y = *(const size_t *)b;
    return x < y ? -1 : x > y;
}

void suite_sizes(const bench_report *r, bench_sizes *s)
{
    const bench_machine *m = &r->machine;
    const bench_config *c = &r->cfg;
    char why[160];
    memset(s, 0, sizeof *s);
    if (c->n_sizes) {
        for (int i = 0; i < c->n_sizes; i++) {
            bench_level l = level_of(m, c->sizes[i] * BPE);
            snprintf(why, sizeof why, "--n: %.1f MB at 52 B/elem: %s", c->sizes[i] * BPE / 1e6, level_name(l));
            add_size(s, c->sizes[i], l, why);
        }
        return;
    }
    size_t l1 = (size_t)(0.5 * (double)m->l1d / BPE) / 64 * 64;
    if (l1 < 64) l1 = 64;
    size_t l2 = round_sig(0.5 * (double)m->l2 / BPE, 2);
    size_t l3 = round_sig(sqrt((double)m->l2 * (double)m->l3_effective) / BPE, 2);
    size_t dram = round_sig(4.0 * (double)m->l3_effective / BPE, 1);
    /* cap by free memory: the inputs, outputs and references of one op must fit in half */
    const qbt_op *big = qbt_find_op("slerp");
    char capped[64] = "";
    while (dram > l3 && (long long)data_bytes_needed(big, dram) > m->mem_available / 2)
        dram /= 2, snprintf(capped, sizeof capped, ", halved to fit in half the free memory");
    snprintf(why, sizeof why, "half the L1d (%ld KiB) at 52 B/elem, a multiple of 64", m->l1d >> 10);
    add_size(s, l1, LEVEL_L1, why);
    snprintf(why, sizeof why, "half the L2 (%ld KiB) at 52 B/elem", m->l2 >> 10);
    add_size(s, l2, LEVEL_L2, why);
    snprintf(why, sizeof why, "between L2 and L3: geometric mean of %ld KiB and %ld MiB", m->l2 >> 10,
             m->l3_effective >> 20);
    add_size(s, l3, level_of(m, l3 * BPE), why);
    snprintf(why, sizeof why, "4x the L3 assumed (%ld MiB), %.0f MB at 52 B/elem%s", m->l3_effective >> 20,
             dram * (double)BPE / 1e6, capped);
    add_size(s, dram, LEVEL_DRAM, why);
    if (!strcmp(c->suite, "quick")) {
        /* quick: the L2 size only */
        s->sizes[0] = l2, s->levels[0] = LEVEL_L2;
        snprintf(s->why[0], sizeof s->why[0], "half the L2 (%ld KiB) at 52 B/elem", m->l2 >> 10);
        s->n_sizes = 1;
    }
    if (!strcmp(c->suite, "full")) {
        for (size_t n = 64; n < dram; n *= 4) add_size(s, n, level_of(m, n * BPE), "sweep: powers of 4 (for --plot)");
        /* keep the sizes sorted, the explanations with them */
        bench_sizes t = *s;
        qsort(t.sizes, (size_t)t.n_sizes, sizeof(size_t), cmp_size);
        for (int i = 0; i < t.n_sizes; i++)
            for (int j = 0; j < s->n_sizes; j++)
                if (s->sizes[j] == t.sizes[i]) {
                    t.levels[i] = s->levels[j];
                    memcpy(t.why[i], s->why[j], sizeof t.why[0]);
                }
        *s = t;
    }
}

int suite_ops(const bench_report *r, bench_opsel *ops)
{
    const bench_config *c = &r->cfg;
    int n = 0;
    if (c->ops_given) {
        for (int i = 0; i < c->n_ops; i++) ops[n++] = c->ops[i];
    } else if (!strcmp(c->suite, "full")) {
        for (int i = 0; i < qbt_op_count && n + 2 <= BENCH_MAX_OPS * 2; i++) {
            if (qbt_ops[i].test_only) continue; /* the tests' extra Euler sequences */
            if (qbt_ops[i].uses_accuracy) {
                ops[n++] = (bench_opsel){&qbt_ops[i], QB_ACCURACY_HIGH};
                ops[n++] = (bench_opsel){&qbt_ops[i], QB_ACCURACY_FAST};
            } else ops[n++] = (bench_opsel){&qbt_ops[i], -1};
        }
    } else {
        static const struct { const char *op; int acc; } def[] = {
            {"slerp", QB_ACCURACY_HIGH}, {"slerp", QB_ACCURACY_FAST}, {"nlerp", -1}, {"slerp_aos", QB_ACCURACY_HIGH},
            {"rotate", -1}, {"rotate_aos", -1}, {"quat_mul", -1}}; /* AoS after SoA: same inputs, transposed */
        int quick = !strcmp(c->suite, "quick");
        for (size_t i = 0; i < sizeof def / sizeof def[0]; i++) {
            if (quick && i != 0 && i != 1 && i != 4) continue;
            ops[n++] = (bench_opsel){qbt_find_op(def[i].op), def[i].acc};
        }
    }
    /* --accuracy: ops without an accuracy choice stay (they have one mode) */
    if (c->accs_given) {
        int k = 0;
        for (int i = 0; i < n; i++)
            if (ops[i].acc < 0 || (c->acc_mask >> ops[i].acc & 1)) ops[k++] = ops[i];
        n = k;
    }
    return n;
}

/* QBATCH_BENCH_NO_BASELINE (set by --ab for its children, which report no speedups): the
 * scalar rows nobody asked for are not timed at all */
static int no_baseline(void) { return getenv("QBATCH_BENCH_NO_BASELINE") != NULL; }

/* --benchmark_filter: the rows whose name matches, with the scalar row of each kept (hidden
 * where it does not match) for their speedups; rows left with nothing to go with are dropped */
static void filter_rows(bench_report *r, const char *pattern)
{
    regex_t re;
    if (regcomp(&re, pattern, REG_EXTENDED | REG_NOSUB)) return; /* checked when parsed */
    int kept = 0;
    for (int i = 0; i < r->n_rows; i++) {
        bench_row *w = &r->rows[i];
        char name[160];
        row_name(w, name, sizeof name);
        int match = regexec(&re, name, 0, NULL, 0) == 0;
        if (w->backend == QB_BACKEND_SCALAR && !w->peer) {
            int any = match;
            for (int j = i + 1; j < r->n_rows && !any; j++) {
                const bench_row *x = &r->rows[j];
                if (x->op != w->op || x->acc != w->acc || x->n != w->n || x->threads_req != w->threads_req) continue;
                char xn[160];
                row_name(x, xn, sizeof xn);
                any = regexec(&re, xn, 0, NULL, 0) == 0;
            }
            if (!any || (!match && no_baseline())) continue;
            if (!match) w->hidden = 1;
        } else if (!match) {
            continue;
        }
        r->rows[kept++] = *w;
    }
    r->n_rows = kept;
    regfree(&re);
}

int suite_rows(bench_report *r)
{
    const bench_config *c = &r->cfg;
    bench_opsel ops[BENCH_MAX_OPS * 2 + 8];
    int n_ops = suite_ops(r, ops);
    int threads[BENCH_MAX_THREADS], n_thr = 0;
    if (c->n_threads) {
        for (int i = 0; i < c->n_threads; i++) threads[n_thr++] = c->threads[i];
    } else {
        threads[n_thr++] = 1;
        if (r->machine.cores_online > 1 && strcmp(c->suite, "skinning")) threads[n_thr++] = QB_THREADS_ALL;
    }
    int backends[QB_BACKEND_COUNT], n_be = 0, want_scalar = 0;
    if (c->backends_given) {
        for (int i = 0; i < c->n_backends; i++) {
            backends[n_be++] = c->backends[i];
            if (c->backends[i] == QB_BACKEND_SCALAR) want_scalar = 1;
        }
    } else {
        for (int b = QB_BACKEND_SCALAR; b < QB_BACKEND_COUNT; b++)
            if (qb_backend_available((qb_backend)b)) backends[n_be++] = b;
        want_scalar = 1;
    }
    const bench_peer *peers[BENCH_MAX_PEERS];
    int n_peers = 0;
    if (c->peers_given) {
        for (int i = 0; i < c->n_peers; i++) peers[n_peers++] = c->peers[i];
    } else if (!c->backends_given) {
        const bench_peer *p;
        int np = bench_peers(&p);
        for (int i = 0; i < np && n_peers < BENCH_MAX_PEERS; i++) peers[n_peers++] = &p[i];
    }
    int full = !strcmp(c->suite, "full");

    size_t cap = (size_t)r->sizes.n_sizes * (size_t)n_ops * (size_t)n_thr * (size_t)(n_be + 1 + n_peers) + 1;
    r->rows = calloc(cap, sizeof *r->rows);
    if (!r->rows) return -1;
    r->n_rows = 0;
    for (int si = 0; si < r->sizes.n_sizes; si++) {
        size_t n = r->sizes.sizes[si];
        for (int oi = 0; oi < n_ops; oi++) {
            const qbt_op *op = ops[oi].op;
            bench_level lv = level_of(&r->machine, n * op->bytes);
            /* the default suite times an L1-sized batch on one thread only: it is too small to
             * split across cores (the library keeps small calls on one thread) */
            int one_only = !c->n_threads && !c->n_sizes && !strcmp(c->suite, "default") && r->sizes.levels[si] == LEVEL_L1;
            int last_ti = 0; /* the group the OpenCL row goes to: the last one timed */
            for (int ti = 0; ti < n_thr; ti++) {
                int th = threads[ti];
                int resolved = th == QB_THREADS_ALL ? r->machine.cores_online : (th < 1 ? 1 : th);
                if (!(one_only && resolved > 1)) last_ti = ti;
            }
            for (int ti = 0; ti < n_thr; ti++) {
                int th = threads[ti];
                int resolved = th == QB_THREADS_ALL ? r->machine.cores_online : (th < 1 ? 1 : th);
                if (one_only && resolved > 1) continue;
                bench_row base = {0};
                base.op = op, base.acc = ops[oi].acc, base.n = n, base.threads_req = th;
                base.threads = resolved, base.level = lv;
                /* the scalar row first: every other row's speedup is against it */
                bench_row row = base;
                row.backend = QB_BACKEND_SCALAR, row.hidden = !want_scalar;
                if (!(row.hidden && no_baseline())) r->rows[r->n_rows++] = row;
                for (int bi = 0; bi < n_be; bi++) {
                    if (backends[bi] == QB_BACKEND_SCALAR) continue;
                    /* OpenCL: the device uses its own compute units whatever the thread count:
                     * once per size, beside the scalar row with the most threads */
                    if (backends[bi] == QB_BACKEND_OPENCL && ti != last_ti) continue;
                    row = base, row.backend = backends[bi];
                    r->rows[r->n_rows++] = row;
                }
                /* peers: one thread (they are per-element C/C++ calls), the HIGH variant */
                if (resolved != 1 || ops[oi].acc == QB_ACCURACY_FAST) continue;
                for (int pi = 0; pi < n_peers; pi++) {
                    if (strcmp(peers[pi]->op, op->name)) continue;
                    if (peers[pi]->slow && lv == LEVEL_DRAM && !full && !c->peers_given) continue;
                    row = base, row.backend = -1, row.peer = peers[pi];
                    r->rows[r->n_rows++] = row;
                }
            }
        }
    }
    if (c->filter) filter_rows(r, c->filter);
    return 0;
}

int suite_backend_picked(const bench_config *c, qb_backend b)
{
    if (!qb_backend_available(b)) return 0;
    if (!c->backends_given) return 1;
    for (int k = 0; k < c->n_backends; k++)
        if (c->backends[k] == (int)b) return 1;
    return 0;
}
