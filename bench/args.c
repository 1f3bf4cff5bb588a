/*
 * qbatch-bench's command line (docs/bench.md): every option checked as it is read, the first
 * problem printed to stderr with the usage hint. No other side effect (files are only tested
 * for writability), so tests/fuzz/fuzz_bench_args.c drives it as it is.
 */
#include "bench.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <regex.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char *const g_suites[] = {"quick", "default", "full", "skinning", "isa"};

int suite_known(const char *name)
{
    for (size_t i = 0; i < sizeof g_suites / sizeof g_suites[0]; i++)
        if (!strcmp(name, g_suites[i])) return 1;
    return 0;
}

/*
 * Why a --benchmark_filter is refused before regcomp, or NULL. glibc's regcomp copies a
 * repeated subexpression once per '+' and per bound of {m,n}, so nested or stacked repeats
 * grow its tree exponentially ("s+++++..." took gigabytes: found by
 * tests/fuzz/fuzz_bench_args.c). A repeat directly after another is undefined in POSIX
 * regular expressions anyway; row filters need neither that nor more than a few repeats.
 */
static const char *filter_risk(const char *re)
{
    if (strlen(re) > 4096) return "longer than 4096 characters"; /* bench/ozz/run.sh's row list is ~700 */
    double growth = 1;
    int after_repeat = 0;
    const char *open = NULL; /* the '[' of the bracket expression p is in */
    for (const char *p = re; *p; p++) {
        if (open) { /* [...]: literal up to the closing ']'; one right after "[" or "[^" is literal */
            if (*p == ']' && p != open + 1 && !(p == open + 2 && open[1] == '^')) open = NULL;
            continue;
        }
        if (*p == '\\') {
            if (p[1]) p++;
            after_repeat = 0;
            continue;
        }
        if (*p == '[') {
            open = p, after_repeat = 0;
            continue;
        }
        if (*p == '*' || *p == '+' || *p == '?' || *p == '{') {
            if (after_repeat) return "a repetition directly after another";
            if (*p == '+') growth *= 2;
            if (*p == '{') { /* {m}, {m,} or {m,n}: the largest count copies */
                char *e;
                double m = strtod(p + 1, &e), n = m;
                if (*e == ',') n = e[1] == '}' ? m + 1 : strtod(e + 1, &e);
                growth *= n > 1 ? n : 1;
                const char *close = strchr(p, '}');
                if (close) p = close;
            }
            if (growth > 4096) return "its repetitions would copy the expression more than 4096 times";
            after_repeat = 1;
            continue;
        }
        after_repeat = 0;
    }
    return NULL;
}

static char g_ops_list[512];

const char *bench_ops_list(void)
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


int bench_parse_args(int argc, char **argv, bench_config *c)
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
        if (!strcmp(key, "--help")) return BENCH_ARGS_HELP;
        if (!strcmp(key, "--version")) return BENCH_ARGS_VERSION;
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
            const char *risk = filter_risk(val);
            if (risk) return usage_error("bad --benchmark_filter '%s': %s", val, risk);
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
                        fprintf(stderr, "qbatch-bench: unknown operation '%s'; valid operations: %s, all\n", v, bench_ops_list());
                        return EXIT_BENCH_USAGE;
                    }
                } else if (!strcmp(key, "--backend")) {
                    c->backends_given = 1;
                    if (!strcmp(v, "all") || !strcmp(v, "peers")) {
                        if (!strcmp(v, "all"))
                            for (int b = QB_BACKEND_SCALAR; b < QB_BACKEND_COUNT; b++) {
                                int dup = 0; /* "all" after a backend, or twice, adds each once */
                                for (int k = 0; k < c->n_backends; k++) dup |= c->backends[k] == b;
                                if (!dup && qb_backend_available((qb_backend)b)) c->backends[c->n_backends++] = b;
                            }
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
