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

static char g_ops_list[512];

static const char *ops_list(void)
{
    if (!g_ops_list[0])
        for (int i = 0; i < qbt_op_count; i++) {
            if (qbt_ops[i].test_only) continue;
            if (g_ops_list[0]) strncat(g_ops_list, ", ", sizeof g_ops_list - strlen(g_ops_list) - 1);
            strncat(g_ops_list, qbt_ops[i].name, sizeof g_ops_list - strlen(g_ops_list) - 1);
        }
    return g_ops_list;
}

static int usage_error(const char *fmt, const char *a, const char *b)
{
    fprintf(stderr, "qbatch-bench: ");
    fprintf(stderr, fmt, a, b);
    fprintf(stderr, "\n(qbatch-bench --help lists every option)\n");
    return EXIT_BENCH_USAGE;
}

/* strict unsigned parse with optional k/M/G; returns 0 on success */
static int parse_size(const char *s, size_t *out)
{
    if (!s || !*s || *s == '-' || *s == '+') return -1;
    errno = 0;
    char *end;
    unsigned long long v = strtoull(s, &end, 10);
    if (errno || end == s) return -1;
    unsigned long long mul = 1;
    if (*end == 'k' || *end == 'K') mul = 1000, end++;
    else if (*end == 'M') mul = 1000000, end++;
    else if (*end == 'G') mul = 1000000000, end++;
    if (*end) return -1;
    if (v > ULLONG_MAX / mul) return -1;
    *out = (size_t)(v * mul);
    return 0;
}

static int parse_double(const char *s, double *out)
{
    if (!s || !*s) return -1;
    errno = 0;
    char *end;
    double v = strtod(s, &end);
    if (errno || end == s || *end || !isfinite(v)) return -1;
    *out = v;
    return 0;
}

/* split a comma list into tokens (in place); returns count or -1 on an empty token */
static int split(char *s, char **tok, int max)
{
    int n = 0;
    for (char *p = s;;) {
        char *c = strchr(p, ',');
        if (c) *c = 0;
        if (!*p || n >= max) return -1;
        tok[n++] = p;
        if (!c) break;
        p = c + 1;
    }
    return n;
}

static int add_peer_name(bench_config *c, const char *name)
{
    const bench_peer *p;
    int n = bench_peers(&p), found = 0;
    for (int i = 0; i < n; i++)
        if (!strcmp(p[i].name, name)) {
            int dup = 0;
            for (int k = 0; k < c->n_peers; k++) dup |= c->peers[k] == &p[i];
            if (!dup && c->n_peers < BENCH_MAX_PEERS) c->peers[c->n_peers++] = &p[i];
            found = 1, c->peers_given = 1;
        }
    return found;
}

static int g_check_inputs; /* --check-inputs on: every row's context validates its inputs */

static int parse_args(int argc, char **argv, bench_config *c)
{
    memset(c, 0, sizeof *c);
    c->suite = "default", c->min_time = 0.1, c->repeat = 7, c->seed = 1, c->progress = 1, c->align = 64;
    c->ab_wait = -1;
    for (int i = 1; i < argc; i++) {
        char *arg = argv[i], *val = NULL, key[64];
        if (strncmp(arg, "--", 2)) return usage_error("unexpected argument '%s'%s", arg, "");
        snprintf(key, sizeof key, "%s", arg);
        char *eq = strchr(key, '=');
        if (eq) *eq = 0, val = arg + (eq - key) + 1;
        /* Google Benchmark's flags, as aliases of the native ones (scripts written for any
         * Google Benchmark binary run this one) */
        static const char *const gb[][2] = {{"--benchmark_repetitions", "--repeat"},
                                            {"--benchmark_min_time", "--min-time"},
                                            {"--benchmark_format", "--format"},
                                            {"--benchmark_out", "--out"},
                                            {"--benchmark_out_format", "--format"},
                                            {"--benchmark_filter", "--benchmark_filter"}};
        static char gb_val[256];
        for (size_t k = 0; k < sizeof gb / sizeof gb[0]; k++)
            if (!strcmp(key, gb[k][0])) {
                snprintf(key, sizeof key, "%s", gb[k][1]);
                if (!val && i + 1 < argc) val = argv[++i];
                if (!val) return usage_error("option '%s' needs a value%s", gb[k][0], "");
                size_t l = strlen(val);
                if (!strcmp(key, "--repeat")) c->gb_repetitions = 1;
                if (!strcmp(key, "--min-time") && l > 1 && val[l - 1] == 's' && l < sizeof gb_val) {
                    snprintf(gb_val, sizeof gb_val, "%.*s", (int)(l - 1), val); /* "0.5s" */
                    val = gb_val;
                } else if (!strcmp(key, "--min-time") && l > 1 && val[l - 1] == 'x') {
                    return usage_error("--benchmark_min_time '%s': an iteration count is not supported; give seconds%s",
                                       val, "");
                } else if (!strcmp(key, "--format") && !strcmp(val, "console")) {
                    val = "table";
                }
                break;
            }
        if (!strcmp(key, "--ab")) { /* the one option with two values */
            if (val || i + 2 >= argc)
                return usage_error("--ab takes two values, --ab A B: build directories, installed prefixes, "
                                   "backend:NAME or accuracy:high|fast%s%s", "", "");
            c->ab[0] = argv[i + 1], c->ab[1] = argv[i + 2], i += 2;
            continue;
        }
        static const char *const flags[] = {"--help", "--version", "--compare", "--no-compare", "--no-roof",
                                            "--list", "--no-progress"};
        static const char *const valued[] = {"--suite", "--op", "--backend", "--n", "--threads", "--accuracy",
                                             "--min-time", "--repeat", "--seed", "--format", "--out", "--plot",
                                             "--asset", "--instances", "--align", "--benchmark_filter",
                                             "--ab-pairs", "--ab-time", "--ab-wait", "--check-inputs"};
        int is_flag = 0, is_valued = 0;
        for (size_t k = 0; k < sizeof flags / sizeof flags[0]; k++) is_flag |= !strcmp(key, flags[k]);
        for (size_t k = 0; k < sizeof valued / sizeof valued[0]; k++) is_valued |= !strcmp(key, valued[k]);
        if (!is_flag && !is_valued)
            return usage_error("unknown option '%s'; valid options: --suite --op --backend --n --threads --accuracy "
                               "--check-inputs --min-time --repeat --seed --align --format --out --plot --asset --instances --compare --no-compare --no-roof "
                               "--list --no-progress --ab --ab-pairs --ab-time --ab-wait --help --version (and Google Benchmark's --benchmark_filter, "
                               "--benchmark_repetitions, --benchmark_min_time, --benchmark_format, --benchmark_out, "
                               "--benchmark_out_format)%s", key, "");
        if (is_flag && val) return usage_error("option '%s' takes no value%s", key, "");
        if (is_valued && !val) {
            if (i + 1 >= argc) return usage_error("option '%s' needs a value%s", key, "");
            val = argv[++i];
        }
        if (!strcmp(key, "--help")) {
            printf(g_help, ops_list());
            exit(0);
        }
        if (!strcmp(key, "--version")) {
            printf("qbatch-bench %s\n", qb_version_string());
            exit(0);
        }
        if (!strcmp(key, "--compare")) c->compare_only = 1;
        else if (!strcmp(key, "--no-compare")) c->no_compare = 1;
        else if (!strcmp(key, "--no-roof")) c->no_roof = 1;
        else if (!strcmp(key, "--list")) c->list = 1;
        else if (!strcmp(key, "--no-progress")) c->progress = 0;
        else if (!strcmp(key, "--suite")) {
            if (!suite_known(val)) return usage_error("unknown suite '%s'; valid suites: quick, default, full, skinning, isa%s", val, "");
            c->suite = val;
        } else if (!strcmp(key, "--min-time")) {
            if (parse_double(val, &c->min_time) || !(c->min_time > 0) || c->min_time > 60)
                return usage_error("bad --min-time '%s': a number of seconds in (0, 60]%s", val, "");
        } else if (!strcmp(key, "--repeat")) {
            size_t v;
            if (parse_size(val, &v) || v < 1 || v > 1000) return usage_error("bad --repeat '%s': an integer in [1, 1000]%s", val, "");
            c->repeat = (int)v, c->repeat_given = 1;
        } else if (!strcmp(key, "--seed")) {
            size_t v;
            if (parse_size(val, &v)) return usage_error("bad --seed '%s': a non-negative integer%s", val, "");
            c->seed = v;
        } else if (!strcmp(key, "--benchmark_filter")) {
            regex_t re;
            int e = regcomp(&re, val, REG_EXTENDED | REG_NOSUB);
            if (e) {
                char msg[128];
                regerror(e, &re, msg, sizeof msg);
                return usage_error("bad --benchmark_filter '%s': %s", val, msg);
            }
            regfree(&re);
            c->filter = val;
        } else if (!strcmp(key, "--check-inputs")) {
            if (strcmp(val, "on") && strcmp(val, "off"))
                return usage_error("bad --check-inputs '%s': on or off%s", val, "");
            c->check_inputs = !strcmp(val, "on"), c->check_given = 1;
            g_check_inputs = c->check_inputs;
        } else if (!strcmp(key, "--align")) {
            size_t v;
            if (parse_size(val, &v) || (v != 4 && v != 8 && v != 16 && v != 32 && v != 64))
                return usage_error("bad --align '%s': 4, 8, 16, 32 or 64 bytes%s", val, "");
            c->align = (int)v;
        } else if (!strcmp(key, "--format")) {
            if (!strcmp(val, "table")) c->format = FMT_TABLE;
            else if (!strcmp(val, "csv")) c->format = FMT_CSV;
            else if (!strcmp(val, "json")) c->format = FMT_JSON;
            else return usage_error("unknown format '%s'; valid formats: table, csv, json%s", val, "");
            c->format_set = 1;
        } else if (!strcmp(key, "--out")) {
            if (!*val) return usage_error("--out needs a file name%s%s", "", "");
            c->out_path = val;
        } else if (!strcmp(key, "--asset")) {
            if (!*val) return usage_error("--asset needs a file name%s%s", "", "");
            c->asset_path = val;
        } else if (!strcmp(key, "--instances")) {
            size_t v;
            if (parse_size(val, &v) || v < 1 || v > 65536)
                return usage_error("bad --instances '%s': an integer in [1, 65536]%s", val, "");
            c->instances = v;
        } else if (!strcmp(key, "--ab-pairs")) {
            size_t v;
            if (parse_size(val, &v) || v < AB_MIN_PAIRS || v > AB_MAX_PAIRS)
                return usage_error("bad --ab-pairs '%s': an integer in [6, 200] (6: the fewest with a 95%% interval)%s",
                                   val, "");
            c->ab_pairs = (int)v;
        } else if (!strcmp(key, "--ab-time")) {
            if (parse_double(val, &c->ab_time) || !(c->ab_time > 0) || c->ab_time > 86400)
                return usage_error("bad --ab-time '%s': seconds in (0, 86400]%s", val, "");
        } else if (!strcmp(key, "--ab-wait")) {
            if (parse_double(val, &c->ab_wait) || c->ab_wait < 0 || c->ab_wait > 600)
                return usage_error("bad --ab-wait '%s': seconds in [0, 600]%s", val, "");
        } else if (!strcmp(key, "--plot")) {
            if (!*val) return usage_error("--plot needs a directory%s%s", "", "");
            c->plot_dir = val;
        } else {
            char buf[1024], *tok[64];
            snprintf(buf, sizeof buf, "%s", val);
            int nt = split(buf, tok, 64);
            if (nt < 0) return usage_error("bad list '%s' for %s (comma separated, no empty items)", val, key);
            for (int t = 0; t < nt; t++) {
                const char *v = tok[t];
                if (!strcmp(key, "--op")) {
                    c->ops_given = 1;
                    for (int k = 0; k < qbt_op_count; k++) {
                        const qbt_op *op = &qbt_ops[k];
                        if (op->test_only || (strcmp(v, "all") && strcmp(v, op->name))) continue;
                        int dup = 0; /* an operation named twice (or by "all" again) runs once */
                        for (int j = 0; j < c->n_ops; j++) dup |= c->ops[j].op == op;
                        if (dup) continue;
                        if (c->n_ops + 2 > BENCH_MAX_OPS * 2)
                            return usage_error("too many operations in --op '%s'%s", val, "");
                        if (op->uses_accuracy) {
                            c->ops[c->n_ops++] = (bench_opsel){op, QB_ACCURACY_HIGH};
                            c->ops[c->n_ops++] = (bench_opsel){op, QB_ACCURACY_FAST};
                        } else c->ops[c->n_ops++] = (bench_opsel){op, -1};
                    }
                    if (strcmp(v, "all") && (!qbt_find_op(v) || qbt_find_op(v)->test_only)) {
                        fprintf(stderr, "qbatch-bench: unknown operation '%s'; valid operations: %s, all\n", v, ops_list());
                        return EXIT_BENCH_USAGE;
                    }
                } else if (!strcmp(key, "--backend")) {
                    c->backends_given = 1;
                    if (!strcmp(v, "all") || !strcmp(v, "peers")) {
                        if (!strcmp(v, "all"))
                            for (int b = QB_BACKEND_SCALAR; b < QB_BACKEND_COUNT; b++)
                                if (qb_backend_available((qb_backend)b)) c->backends[c->n_backends++] = b;
                        const bench_peer *p;
                        int np = bench_peers(&p);
                        for (int k = 0; k < np; k++) add_peer_name(c, p[k].name);
                        continue;
                    }
                    const char *pn = !strncmp(v, "peer:", 5) ? v + 5 : v;
                    if (!strcmp(pn, "cglm") || !strcmp(pn, "eigen") || !strcmp(pn, "lie")) {
                        if (!add_peer_name(c, pn)) {
                            fprintf(stderr, "qbatch-bench: peer '%s' is not built into this qbatch-bench: meson did not find %s "
                                    "(-Dpeers=auto builds it when installed); built peers: %s\n", pn,
                                    !strcmp(pn, "cglm") ? "cglm (Debian: libcglm-dev)" : "Eigen 3 (Debian: libeigen3-dev) or a C++ compiler",
                                    bench_peer_names());
                            return EXIT_BENCH_USAGE;
                        }
                        continue;
                    }
                    int b = qb_backend_from_name(v);
                    if (b <= QB_BACKEND_AUTO || !strcmp(v, "auto")) {
                        fprintf(stderr, "qbatch-bench: unknown backend '%s'; valid backends: scalar, sse41, avx2, avx512, "
                                "opencl, peer:cglm, peer:eigen, peer:lie, peers, all\n", v);
                        return EXIT_BENCH_USAGE;
                    }
                    const char *why = backend_unavailable_reason((qb_backend)b);
                    if (why) {
                        fprintf(stderr, "qbatch-bench: backend '%s' is not available here: %s\n", v, why);
                        return EXIT_BENCH_USAGE;
                    }
                    int dup = 0;
                    for (int k = 0; k < c->n_backends; k++) dup |= c->backends[k] == b;
                    if (!dup) c->backends[c->n_backends++] = b;
                } else if (!strcmp(key, "--n")) {
                    size_t n;
                    if (parse_size(v, &n) || n < 1 || n > (size_t)1e11)
                        return usage_error("bad size '%s' in --n: a positive integer (suffixes k, M, G)%s", v, "");
                    if (c->n_sizes >= BENCH_MAX_SIZES) return usage_error("too many sizes in --n '%s' (at most 32)%s", val, "");
                    c->sizes[c->n_sizes++] = n;
                } else if (!strcmp(key, "--threads")) {
                    size_t n;
                    int th;
                    if (!strcmp(v, "all")) th = QB_THREADS_ALL;
                    else if (parse_size(v, &n) || n < 1 || n > 4096)
                        return usage_error("bad thread count '%s' in --threads: 1, 2, ... or all%s", v, "");
                    else th = (int)n;
                    if (c->n_threads >= BENCH_MAX_THREADS) return usage_error("too many thread counts in '%s'%s", val, "");
                    c->threads[c->n_threads++] = th;
                } else if (!strcmp(key, "--accuracy")) {
                    c->accs_given = 1;
                    if (!strcmp(v, "high")) c->acc_mask |= 1;
                    else if (!strcmp(v, "fast")) c->acc_mask |= 2;
                    else return usage_error("unknown accuracy '%s'; valid accuracies: high, fast%s", v, "");
                }
            }
        }
    }
    if (!c->ab[0] && (c->ab_pairs || c->ab_time > 0 || c->ab_wait >= 0))
        return usage_error("--ab-pairs, --ab-time and --ab-wait go with --ab A B%s%s", "", "");
    if (!c->format_set && c->out_path) {
        size_t l = strlen(c->out_path);
        if (l > 5 && !strcmp(c->out_path + l - 5, ".json")) c->format = FMT_JSON;
        if (l > 4 && !strcmp(c->out_path + l - 4, ".csv")) c->format = FMT_CSV;
    }
    if (c->out_path) { /* fail now, before any work, if the file cannot be created there */
        char dir[4096];
        snprintf(dir, sizeof dir, "%s", c->out_path);
        char *sl = strrchr(dir, '/');
        if (sl) *(sl == dir ? sl + 1 : sl) = 0;
        else snprintf(dir, sizeof dir, ".");
        if (access(dir, W_OK)) return usage_error("cannot write --out '%s': directory '%s' is not writable", c->out_path, dir);
    }
    if (c->plot_dir) { /* the same before any work: the folder, or the one it would be made in */
        struct stat st;
        char parent[4096];
        snprintf(parent, sizeof parent, "%s", c->plot_dir);
        size_t l = strlen(parent);
        while (l > 1 && parent[l - 1] == '/') parent[--l] = 0;
        char *sl = strrchr(parent, '/');
        if (sl) *(sl == parent ? sl + 1 : sl) = 0;
        else snprintf(parent, sizeof parent, ".");
        if (stat(c->plot_dir, &st) == 0) {
            if (!S_ISDIR(st.st_mode)) return usage_error("cannot write --plot '%s': not a directory%s", c->plot_dir, "");
            if (access(c->plot_dir, W_OK)) return usage_error("cannot write --plot '%s': not writable%s", c->plot_dir, "");
        } else if (access(parent, W_OK)) {
            return usage_error("cannot make --plot '%s': directory '%s' is missing or not writable", c->plot_dir, parent);
        }
    }
    c->cmp_n = c->compare_only ? 16384 : 1024;
    if (c->compare_only && c->n_sizes) c->cmp_n = c->sizes[0] < 100000 ? c->sizes[0] : 100000;
    return 0;
}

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
    int rc = parse_args(argc, argv, &r.cfg);
    if (rc) return rc;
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
