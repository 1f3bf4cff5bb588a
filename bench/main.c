/*
 * qbatch-bench: times qbatch's operations on every backend (and peers from other libraries)
 * on distinct random data, against the machine's memory-bandwidth roof, and compares their
 * accuracy. `qbatch-bench --help` and docs/bench.md describe the command line.
 */
#include "bench.h"
#include "outfile.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <regex.h>
#include <sys/stat.h>
#include <unistd.h>

static int g_check_inputs; /* --check-inputs on: every row's context validates its inputs */

static const char *g_help =
    "usage: qbatch-bench [options]\n"
    "\n"
    "Times qbatch operations on every backend on distinct random data (median of repeated runs),\n"
    "against a STREAM roof measured in the same run, and checks every backend's accuracy.\n"
    "With no options: the default suite (about a minute).\n"
    "\n"
    "What to run:\n"
    "  --suite NAME       quick | default | full | skinning | isa              (default: default)\n"
    "  --op LIST          operations, comma separated: %s, all\n"
    "  --backend LIST     scalar, sse41, avx2, avx512, opencl, peer:cglm, peer:eigen, peer:lie, peers, all\n"
    "  --n LIST           batch sizes (elements; suffixes k, M, G = 10^3, 10^6, 10^9)\n"
    "  --threads LIST     thread counts: 1, 2, ..., or all                      (default: 1,all)\n"
    "  --accuracy LIST    high, fast (operations without the choice always run)\n"
    "  --check-inputs on|off\n"
    "                     contexts that validate every input first (qb_options.check_inputs):\n"
    "                     its cost, e.g. --ab check:off check:on              (default: off)\n"
    "  --compare          accuracy report only: every backend and peer on every input class;\n"
    "                     exit status 1 when a qbatch backend exceeds its documented bound\n"
    "  --no-compare       skip the compact accuracy report of a suite run\n"
    "  --no-roof          skip the STREAM bandwidth roof\n"
    "  --asset FILE       with --suite skinning: the per-frame pipeline of a real character\n"
    "                     (glTF, FBX, BVH, X, ...) instead of the synthetic rows\n"
    "  --instances N      with --asset: the crowd's size                      (default: 16)\n"
    "  --list             list operations, backends (and why one is unavailable), peers, suites,\n"
    "                     OpenCL devices, then exit\n"
    "Method:\n"
    "  --min-time S       seconds of timed calls per row, over all samples  (default: 0.1)\n"
    "  --benchmark_filter REGEX, --benchmark_repetitions N, --benchmark_min_time S,\n"
    "  --benchmark_format F, --benchmark_out FILE, --benchmark_out_format F\n"
    "                     Google Benchmark's flags: rows whose name (op[/acc]/backend/n:N/\n"
    "                     threads:T) matches REGEX; --repeat; --min-time; --format (console:\n"
    "                     table); --out\n"
    "  --align BYTES      the arrays' alignment: 64, or 4, 8, 16, 32 (e.g. 16: as from malloc;\n"
    "                     every array that many bytes past a 64-byte boundary) (default: 64)\n"
    "  --repeat N         samples per row; the median is reported, with min and max (default: 7)\n"
    "  --seed N           random inputs                                      (default: 1)\n"
    "Output:\n"
    "  --format F         table | csv | json (Google Benchmark schema)       (default: table, or\n"
    "                     the extension of --out: .csv, .json)\n"
    "  --out FILE         write the report to FILE instead of standard output\n"
    "  --plot DIR         throughput against batch size per operation: DIR/*.dat, *.gp, and\n"
    "                     *.png, *.svg when gnuplot is installed\n"
    "  --no-progress      no progress bar (it is only drawn on a terminal anyway)\n"
    "  --help, --version\n"
    "A/B comparison:\n"
    "  --ab A B           time the rows on A and on B alternately (ABBA), each run a pinned child\n"
    "                     process (one core for one-thread rows), each pair after an idle check\n"
    "                     of the cores. A and B: build directories (DIR/bench/qbatch-bench),\n"
    "                     installed prefixes (PREFIX/bin/qbatch-bench), or settings of this\n"
    "                     build: backend:NAME, accuracy:high|fast. Rows: the filters above\n"
    "                     (default: --suite quick --threads 1; --suite skinning too). Per row:\n"
    "                     A's and B's medians over the pairs, the median of the per-pair ratios\n"
    "                     time_A / time_B (> 1: B is faster), its 95%% Hodges-Lehmann interval\n"
    "                     and a verdict: faster, slower or no difference (the interval excludes\n"
    "                     1 or not); --format and --out apply\n"
    "  --ab-pairs N       pairs of runs, 6 to 200                              (default: 10)\n"
    "  --ab-time S        pairs until S seconds have passed (at least 6, an even number)\n"
    "  --ab-wait S        longest wait before a pair for every core to be under 10%% busy\n"
    "                     (/proc/stat); 0: no idle check                       (default: 2)\n"
    "\n"
    "Exit status: 0 success; 1 an accuracy bound failed (or a row failed); 2 bad command line,\n"
    "unavailable backend or a size too large for memory (nothing is run or written), or an\n"
    "output (--out, --plot) that could not be written (no partial file is left; an existing\n"
    "--out file keeps its contents); 3 a run-time failure (allocation, library error). --ab: 2\n"
    "also for a bad A or B (before anything runs) or options a child refused; 3 a child failed.\n";


static void list_all(void)
{
    printf("operations (bytes moved per element):\n");
    for (int i = 0; i < qbt_op_count; i++)
        if (!qbt_ops[i].test_only)
            printf("  %-20s %3zu B%s%s%s\n", qbt_ops[i].name, qbt_ops[i].bytes,
                   qbt_ops[i].uses_accuracy ? "  (high, fast)" : "", qbt_ops[i].seq ? "  seq " : "",
                   qbt_ops[i].seq ? qbt_ops[i].seq : "");
    printf("backends:\n");
    for (int b = QB_BACKEND_SCALAR; b < QB_BACKEND_COUNT; b++) {
        const char *why = backend_unavailable_reason((qb_backend)b);
        printf("  %-20s %s%s\n", qb_backend_name((qb_backend)b), why ? "unavailable: " : "available", why ? why : "");
    }
    printf("peers:\n");
    const bench_peer *p;
    int np = bench_peers(&p);
    for (int i = 0; i < np; i++) printf("  peer:%-15s %-8s %s\n", p[i].name, p[i].op, p[i].what);
    printf("suites: quick, default, full, skinning (clip sampling, local to model, LBS and DQS skinning),\n"
           "        isa (instruction rates at each vector width)\n");
    int nd = qb_opencl_device_count();
    printf("OpenCL devices: %d\n", nd);
    for (int i = 0; i < nd; i++) {
        qb_opencl_device_desc d;
        if (qb_opencl_device_info(i, &d) == QB_OK)
            printf("  %d/%d  %s (%s), %s, %d compute units, %s\n", d.platform, d.device, d.device_name, d.platform_name,
                   d.device_type, d.compute_units, d.version);
    }
}

/* ---- running the rows ------------------------------------------------------------------- */

typedef struct {
    qb_context *ctx;
    const bench_peer *peer;
    qbt_buffers *b;
} call_arg;

static int do_call(void *p, size_t n)
{
    call_arg *a = p;
    if (a->peer) {
        a->peer->fn((const float *const *)a->b->in, a->b->out, n);
        return 0;
    }
    return a->b->op->call(a->ctx, (const float *const *)a->b->in, a->b->out, n) != QB_OK;
}

typedef struct {
    int backend, acc, threads;
    qb_context *ctx;
} ctx_slot;
static ctx_slot g_ctx[64];
static int g_nctx;

static qb_context *get_ctx(int backend, int acc, int threads, char *err, size_t len)
{
    for (int i = 0; i < g_nctx; i++)
        if (g_ctx[i].backend == backend && g_ctx[i].acc == acc && g_ctx[i].threads == threads) return g_ctx[i].ctx;
    qb_options o = {0};
    o.backend = (qb_backend)backend, o.accuracy = (qb_accuracy)acc, o.threads = threads;
    o.check_inputs = g_check_inputs;
    qb_context *c = NULL;
    qb_status st = qb_context_create(&o, &c);
    if (st != QB_OK) {
        snprintf(err, len, "qb_context_create: %s: %s", qb_status_string(st), qb_last_error_global());
        return NULL;
    }
    if (g_nctx < 64) g_ctx[g_nctx++] = (ctx_slot){backend, acc, threads, c};
    return c;
}

static int same_layout(const qbt_op *a, const qbt_op *b)
{
    if (!a || !b || a->gen != b->gen || a->n_in != b->n_in || a->n_out != b->n_out) return 0;
    for (int k = 0; k < a->n_in; k++)
        if (a->in_stride[k] != b->in_stride[k]) return 0;
    for (int k = 0; k < a->n_out; k++)
        if (a->out_stride[k] != b->out_stride[k]) return 0;
    return 1;
}

#define DIFF_MAX 1048576

static int run_rows(bench_report *r)
{
    const bench_config *c = &r->cfg;
    int reduce = strcmp(c->suite, "full") != 0;
    qbt_buffers b;
    memset(&b, 0, sizeof b);
    const qbt_op *filled_op = NULL, *ref_op = NULL;
    size_t filled_n = 0;
    float *ref[2][QBT_MAX_STREAMS] = {{0}};
    int have_ref[2] = {0, 0};
    float *weights = NULL;
    double t_start = timer_now(), last_el = 0;
    char last_label[160] = "";
    int visible = 0, failures = 0;
    for (int i = 0; i < r->n_rows; i++) visible += !r->rows[i].hidden;
    progress_start(c->progress && isatty(2), r->n_rows);
    /* time left: elapsed time scaled by a rough cost model of the rows left (fixed cost per
     * row, plus n x a per-element guess: scalar and peers are slow, SIMD fast) */
    double *cost = calloc((size_t)r->n_rows + 1, sizeof(double)), total_cost = 0, done_cost = 0;
    for (int i = 0; cost && i < r->n_rows; i++) {
        const bench_row *w = &r->rows[i];
        double per = (w->backend == QB_BACKEND_SCALAR || w->peer ? 60e-9 : 5e-9) * (double)w->op->bytes / 52;
        cost[i] = c->min_time + 0.015 + 4 * per * (double)w->n / (w->threads > 1 ? 2 : 1);
        total_cost += cost[i];
    }
    for (int i = 0; i < r->n_rows; i++) {
        bench_row *w = &r->rows[i];
        const qbt_op *op = w->op;
        int a = w->acc < 0 ? QB_ACCURACY_HIGH : w->acc;
        char label[160];
        row_name(w, label, sizeof label);
        double el = timer_now() - t_start;
        progress_update(i, label, cost && done_cost > 0 ? el / done_cost * (total_cost - done_cost) : -1);
        if (cost) done_cost += cost[i];
        if (getenv("QBATCH_BENCH_DEBUG") && i) fprintf(stderr, "%8.3f s %s\n", el - last_el, last_label);
        last_el = el;
        snprintf(last_label, sizeof last_label, "%s", label);
        w->done = 1;
        /* inputs: refill only when the size or the generator changes (slerp high/fast and
         * nlerp share their inputs; slerp_aos and rotate_aos get the SoA ones, transposed) */
        if (!(filled_n == w->n && same_layout(filled_op, op))) {
            for (int x = 0; x < 2; x++)
                for (int k = 0; k < QBT_MAX_STREAMS; k++) qb_aligned_free(ref[x][k]), ref[x][k] = NULL;
            have_ref[0] = have_ref[1] = 0, ref_op = NULL;
            int derive = filled_op && filled_n == w->n && filled_op->gen == op->gen && filled_op->in_floats == op->in_floats;
            qbt_buffers nb;
            memset(&nb, 0, sizeof nb);
            size_t need = data_bytes_needed(op, w->n) + (derive ? data_bytes_needed(filled_op, w->n) : 0);
            if (!derive) qbt_free(&b), filled_op = NULL;
            if ((long long)need > machine_mem_available() * 9 / 10 + (derive ? (long long)data_bytes_needed(filled_op, w->n) : 0)) {
                snprintf(w->error, sizeof w->error, "needs %.2f GB, more than the memory available: refused", need / 1e9);
                qbt_free(&b), filled_op = NULL, failures++;
                continue;
            }
            /* --align A < 64: every array starts A bytes past a 64-byte boundary (16: what malloc,
             * new or numpy give), so it is A-byte aligned and no better */
            if (qbt_alloc(&nb, op, w->n, c->align < 64 ? c->align / (int)sizeof(float) : 0)) {
                snprintf(w->error, sizeof w->error, "out of memory allocating %.2f GB", need / 1e9);
                qbt_free(&b), filled_op = NULL, failures++;
                continue;
            }
            double tf = timer_now();
            if (derive) data_transpose(&b, &nb);
            else data_fill(&nb, c->seed, 0, 0);
            qbt_free(&b);
            b = nb;
            qb_aligned_free(weights);
            weights = data_weights(&b);
            if (getenv("QBATCH_BENCH_DEBUG")) fprintf(stderr, "   %s %.3f s\n", derive ? "transpose" : "fill", timer_now() - tf);
            filled_op = op, filled_n = w->n;
        }
        b.op = op;
        if (ref_op != op) {
            for (int x = 0; x < 2; x++)
                for (int k = 0; k < QBT_MAX_STREAMS; k++) qb_aligned_free(ref[x][k]), ref[x][k] = NULL;
            have_ref[0] = have_ref[1] = 0, ref_op = op;
        }
        call_arg ca = {NULL, w->peer, &b};
        if (!w->peer) {
            ca.ctx = get_ctx(w->backend, a, w->threads_req, w->error, sizeof w->error);
            if (!ca.ctx) {
                failures++;
                continue;
            }
            w->threads = qb_context_threads(ca.ctx);
        }
        timer_pin(w->threads);
        double tm = timer_now();
        if (timer_measure(do_call, &ca, w->n, c->min_time, c->repeat, reduce, w)) {
            snprintf(w->error, sizeof w->error, "call failed: %s", ca.ctx ? qb_context_last_error(ca.ctx) : "?");
            failures++;
            continue;
        }
        w->ok = 1;
        if (getenv("QBATCH_BENCH_DEBUG")) fprintf(stderr, "   measure %.3f s (%d x %d)\n", timer_now() - tm, w->samples, w->calls_per_sample);
        if (reduce && w->samples < c->repeat)
            report_note(r, "rows whose single call takes over min-time / repeat take fewer samples (at least 3) in "
                           "the quick and default suites; --suite full always takes --repeat");
        if (w->backend == QB_BACKEND_SCALAR && !have_ref[a]) {
            for (int k = 0; k < op->n_out; k++) {
                size_t bytes = w->n * (size_t)op->out_stride[k] * sizeof(float);
                ref[a][k] = qb_aligned_alloc(bytes + 64);
                if (ref[a][k]) memcpy(ref[a][k], b.out[k], bytes);
            }
            have_ref[a] = ref[a][0] != NULL;
        } else if (w->backend != QB_BACKEND_SCALAR && have_ref[w->peer ? QB_ACCURACY_HIGH : a]) {
            long long skipped = 0;
            double td = timer_now();
            /* all elements up to DIFF_MAX; beyond, the first DIFF_MAX (the rows' cost at DRAM sizes
             * would otherwise be dominated by the check; --compare covers accuracy in depth) */
            size_t n_all = b.n;
            if (b.n > DIFF_MAX) {
                b.n = DIFF_MAX;
                report_note(r, "max |err| vs scalar is over the first %d elements of rows with n > %d", DIFF_MAX, DIFF_MAX);
            }
            data_diff(&b, ref[w->peer ? QB_ACCURACY_HIGH : a], weights, &w->max_err, &w->max_ulp, &skipped);
            b.n = n_all;
            if (getenv("QBATCH_BENCH_DEBUG")) fprintf(stderr, "   diff %.3f s\n", timer_now() - td);
            w->ref_checked = 1;
        }
        /* speedup against the scalar row of the same op, accuracy, n (and threads; peers: 1) */
        for (int j = i - 1; j >= 0; j--) {
            bench_row *s = &r->rows[j];
            if (s->n != w->n || s->op != op) break;
            if (s->backend == QB_BACKEND_SCALAR && s->ok && s->acc == w->acc && s->threads == w->threads) {
                w->speedup = s->med_s / w->med_s;
                break;
            }
        }
        w->gbps = (double)w->n * (double)op->bytes / w->med_s * 1e-9;
        if (w->backend == QB_BACKEND_OPENCL) {
            qb_opencl_stats st;
            if (qb_context_opencl_stats(ca.ctx, &st) == QB_OK) {
                w->has_cl = 1, w->cl_kernel_s = st.last_kernel_seconds, w->cl_total_s = st.last_total_seconds;
                w->cl_build_s = st.build_seconds, w->cl_cached = st.build_cached;
            }
        }
    }
    progress_end();
    free(cost);
    for (int x = 0; x < 2; x++)
        for (int k = 0; k < QBT_MAX_STREAMS; k++) qb_aligned_free(ref[x][k]);
    qbt_free(&b);
    qb_aligned_free(weights);
    (void)visible;
    return failures;
}

/* a regular file is replaced only by a complete, synced one (tools/outfile.h) */
FILE *bench_out_open(const char *path, qb_outfile *of)
{
    char err[4400];
    if (!path) return stdout;
    if (qb_outfile_open(of, path, err, sizeof err)) {
        fprintf(stderr, "qbatch-bench: %s\n", err);
        return NULL;
    }
    return of->f;
}

int bench_out_close(const char *path, qb_outfile *of)
{
    char err[4400];
    if (!path) return 0;
    if (qb_outfile_commit(of, err, sizeof err)) {
        fprintf(stderr, "qbatch-bench: %s\n", err);
        return EXIT_BENCH_OUTPUT;
    }
    fprintf(stderr, "qbatch-bench: report written to %s\n", path);
    return 0;
}

int main(int argc, char **argv)
{
    static bench_report r;
    timer_init_opencl_unpinned();
    int rc = bench_parse_args(argc, argv, &r.cfg);
    if (rc == BENCH_ARGS_HELP) {
        printf(g_help, bench_ops_list());
        return 0;
    }
    if (rc == BENCH_ARGS_VERSION) {
        printf("qbatch-bench %s\n", qb_version_string());
        return 0;
    }
    if (rc) return rc;
    g_check_inputs = r.cfg.check_inputs;
    bench_config *c = &r.cfg;
    if (c->list) {
        list_all();
        return 0;
    }
    if (c->ab[0]) return ab_main(c, argc, argv);
    if (c->asset_path && strcmp(c->suite, "skinning")) {
        fprintf(stderr, "qbatch-bench: --asset runs with --suite skinning only\n");
        return 2;
    }
    if (c->instances && !c->asset_path) {
        fprintf(stderr, "qbatch-bench: --instances needs --asset\n");
        return 2;
    }
    if (c->asset_path || !strcmp(c->suite, "isa")) {
        /* suites of fixed shapes that print a table: what does not apply is refused, not ignored */
        const char *suite = c->asset_path ? "--suite skinning --asset" : "--suite isa";
        if (c->ops_given || c->n_sizes || c->accs_given || c->n_peers || c->plot_dir || c->compare_only ||
            c->check_given) {
            fprintf(stderr, "qbatch-bench: %s times fixed shapes: --op, --n, --accuracy, peers, --plot, --compare and "
                            "--check-inputs do not apply (pick rows with --benchmark_filter REGEX)\n", suite);
            return EXIT_BENCH_USAGE;
        }
        if (c->format != FMT_TABLE || c->out_path) {
            fprintf(stderr, "qbatch-bench: %s prints a table on standard output only: --format csv|json and --out do "
                            "not apply\n", suite);
            return EXIT_BENCH_USAGE;
        }
        if (!c->asset_path && c->n_threads) {
            fprintf(stderr, "qbatch-bench: --suite isa measures one core's instruction rates: --threads does not "
                            "apply\n");
            return EXIT_BENCH_USAGE;
        }
        return c->asset_path ? bench_asset_suite(c) : bench_isa_suite(c);
    }
    if (!strcmp(c->suite, "skinning")) {
        if (c->ops_given || c->n_sizes || c->accs_given || c->n_peers || c->plot_dir) {
            fprintf(stderr, "qbatch-bench: --suite skinning times fixed shapes: --op, --n, --accuracy, peers and --plot "
                            "do not apply (pick its rows with --benchmark_filter REGEX, e.g. 'blend|LBS')\n");
            return EXIT_BENCH_USAGE;
        }
        return bench_skinning_suite(c);
    }
    machine_probe(&r.machine);
    timer_pin_setup(&r.machine, argv); /* may re-execute this program once (OpenMP pinning) */
    /* sizes too large for memory: refuse before allocating anything */
    if (c->n_sizes && !c->compare_only) {
        bench_opsel ops[BENCH_MAX_OPS * 2 + 8];
        int n_ops = suite_ops(&r, ops);
        for (int i = 0; i < c->n_sizes; i++)
            for (int k = 0; k < n_ops; k++) {
                size_t need = data_bytes_needed(ops[k].op, c->sizes[i]);
                if (need == (size_t)-1 || (long long)need > r.machine.mem_available * 9 / 10) {
                    fprintf(stderr, "qbatch-bench: --n %zu is too large for memory: %s needs %.1f GB (inputs, outputs and "
                            "the scalar references), %.1f GB are available\n", c->sizes[i], ops[k].op->name,
                            need == (size_t)-1 ? INFINITY : need / 1e9, r.machine.mem_available / 1e9);
                    return EXIT_BENCH_USAGE;
                }
            }
    }
    double t0 = timer_now();
    int failures = 0, cmp_fail = 0;
    double t_roof = 0, t_rows = 0, t_cmp = 0;
    if (!qb_backend_available(QB_BACKEND_OPENCL))
        report_note(&r, "opencl: %s; its rows are absent", backend_unavailable_reason(QB_BACKEND_OPENCL));
    if (!c->compare_only) {
        suite_sizes(&r, &r.sizes);
        if (suite_rows(&r)) {
            fprintf(stderr, "qbatch-bench: out of memory\n");
            return EXIT_BENCH_RUNTIME;
        }
        if (c->filter && r.n_rows == 0) {
            fprintf(stderr, "qbatch-bench: --benchmark_filter '%s' matches no row of the suite (names: "
                            "op[/accuracy]/backend/n:N/threads:T)\n", c->filter);
            return EXIT_BENCH_USAGE;
        }
        if (!c->no_roof) {
            size_t bytes = (size_t)(4 * r.machine.l3_effective);
            if ((long long)bytes > r.machine.mem_available / 4) bytes = (size_t)(r.machine.mem_available / 4);
            if (c->progress && isatty(2)) fprintf(stderr, "\rmeasuring the STREAM roof...");
            double t = timer_now();
            roof_measure(&r.roof, bytes, c->min_time > 0.1 ? c->min_time : 0.1);
            t_roof = timer_now() - t;
        }
        double t = timer_now();
        failures = run_rows(&r);
        t_rows = timer_now() - t;
        timer_notes(&r);
        /* the ISA ratios' ceiling, measured in the same run (report_table.c prints the check) */
        int simd_backends = 0;
        for (int k = 0; k < c->n_backends; k++)
            simd_backends += c->backends[k] == QB_BACKEND_SSE41 || c->backends[k] == QB_BACKEND_AVX2 ||
                             c->backends[k] == QB_BACKEND_AVX512;
        if (simd_backends >= 2) bench_lane_rates(r.lane_rate);
        int dram = 0;
        for (int i = 0; i < r.n_rows; i++) dram |= r.rows[i].level == LEVEL_DRAM;
        if (!c->no_roof && dram) {
            /* again after the rows: on a shared machine bandwidth drifts; the roof is the best seen */
            bench_roof again;
            double t2 = timer_now();
            roof_measure(&again, r.roof.bytes, c->min_time > 0.1 ? c->min_time : 0.1);
            t_roof += timer_now() - t2;
            for (int k = 0; k < 2; k++) {
                if (again.copy_gbps[k] > r.roof.copy_gbps[k]) r.roof.copy_gbps[k] = again.copy_gbps[k];
                if (again.triad_gbps[k] > r.roof.triad_gbps[k]) r.roof.triad_gbps[k] = again.triad_gbps[k];
                if (again.copy_nt_gbps[k] > r.roof.copy_nt_gbps[k]) r.roof.copy_nt_gbps[k] = again.copy_nt_gbps[k];
            }
            r.roof.measured_twice = 1;
        }
        if (dram && r.machine.l3 > r.machine.l3_effective)
            report_note(&r, "the DRAM size assumes a %ld MiB L3; if the %ld MiB the OS reports are real, part of its "
                            "working set is served from L3, which shows as shares of the roof above 100%% (a size beyond "
                            "4x the reported L3, e.g. --n %zu, measures memory alone)",
                        r.machine.l3_effective >> 20, r.machine.l3 >> 20, (size_t)(4.0 * (double)r.machine.l3 / 52 / 1e6 + 1) * 1000000);
        for (int i = 0; i < r.n_rows; i++) {
            bench_row *w = &r.rows[i];
            double roof = roof_gbps(&r.roof, w->threads);
            if (!w->ok || roof <= 0) continue;
            w->roof_share = w->gbps / roof;
            if (w->level != LEVEL_DRAM) continue;
            /* memory-bound: near the roof, or much slower than the same row in cache (the
             * memory system limits it below STREAM's figure); else compute-bound */
            const bench_row *cached = NULL;
            for (int j = 0; j < r.n_rows; j++) {
                const bench_row *x = &r.rows[j];
                if (x->ok && x->op == w->op && x->acc == w->acc && x->backend == w->backend && x->peer == w->peer &&
                    x->threads == w->threads && (x->level == LEVEL_L2 || x->level == LEVEL_L3) &&
                    (!cached || x->level == LEVEL_L2))
                    cached = x;
            }
            double per_elem_dram = w->med_s / (double)w->n;
            double per_elem_cache = cached ? cached->med_s / (double)cached->n : 0;
            w->bound = w->roof_share >= 0.6 || (w->roof_share >= 0.25 && cached && per_elem_cache < 0.7 * per_elem_dram) ? 1 : 2;
        }
        int hidden = 0;
        for (int i = 0; i < r.n_rows; i++) hidden += r.rows[i].hidden;
        if (hidden) report_note(&r, "the scalar backend was timed (not shown) for the speedup column");
        if (!strcmp(c->suite, "default") && !c->n_threads && !c->n_sizes && r.machine.cores_online > 1)
            report_note(&r, "the L1 size runs on one thread only in the default suite (too small to split; "
                            "--threads 1,all times it on all cores)");
        report_note(&r, "peers (peer:...) run on one thread: they are per-element calls; their speedup is against "
                        "scalar qbatch HIGH on one thread, their error against scalar HIGH");
        report_note(&r, "bound (DRAM rows): memory when the row reaches 60%% or more of the STREAM roof at its "
                        "thread count, or 25%% or more and over 1.4x slower per element than the same row at the L2 "
                        "(else L3) size; else compute");
        report_note(&r, "max |err| vs scalar: per component over all n outputs, rotate relative to |p|; "
                        "'identical' = bit-identical to the scalar backend; ulp = representable floats between the two "
                        "(large for components near 0 even when |err| is tiny); slerp/nlerp elements with |dot| < 1e-6, "
                        "where either arc is correct, are left out");
        if (qb_backend_available(QB_BACKEND_OPENCL))
            report_note(&r, "opencl rows: once per size, beside the scalar row with the most threads (the device "
                            "uses its own compute units); ns/elem is the host-array call end to end, the line under "
                            "it splits kernel time (profiling events) from it, and the one-time program build");
    }
    if (c->compare_only || !c->no_compare) {
        r.cmp_compact = !c->compare_only;
        if (c->progress && isatty(2)) fprintf(stderr, "\rcomparing accuracy on every input class...");
        double t = timer_now();
        cmp_fail = compare_run(&r, c->cmp_n);
        t_cmp = timer_now() - t;
        if (c->progress && isatty(2)) fprintf(stderr, "\r\033[K");
        if (cmp_fail < 0) {
            fprintf(stderr, "qbatch-bench: the accuracy comparison failed (allocation or library error)\n");
            return EXIT_BENCH_RUNTIME;
        }
    }
    r.wall_s = timer_now() - t0;
    report_note(&r, "time: roof %.1f s, timed rows %.1f s (inputs generated included), accuracy comparison %.1f s",
                t_roof, t_rows, t_cmp);
    qb_outfile of;
    FILE *out = bench_out_open(c->out_path, &of);
    if (!out) return EXIT_BENCH_OUTPUT;
    if (c->format == FMT_JSON) report_json(out, &r);
    else if (c->format == FMT_CSV) report_csv(out, &r);
    else report_table(out, &r);
    if (bench_out_close(c->out_path, &of)) return EXIT_BENCH_OUTPUT;
    if (c->plot_dir && r.n_rows && plot_write(&r, c->plot_dir, stderr)) return EXIT_BENCH_OUTPUT;
    for (int i = 0; i < g_nctx; i++) qb_context_destroy(g_ctx[i].ctx);
    free(r.rows);
    free(r.cmp);
    if (cmp_fail > 0) {
        fprintf(stderr, "qbatch-bench: %d accuracy bound(s) failed\n", cmp_fail);
        return EXIT_BENCH_FAILED;
    }
    return failures ? EXIT_BENCH_FAILED : 0;
}
