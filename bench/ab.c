/*
 * --ab A B: the same rows timed on two builds (build directories, installed prefixes) or two
 * settings of this build (backend:NAME, accuracy:high|fast), alternately in ABBA order, each
 * run a child process pinned before exec, each pair started after an idle check of the cores.
 * ab_stats.c turns the pairs into ratios and intervals, report_ab.c prints them; docs/bench.md,
 * "A/B", gives the method.
 */
#include "bench.h"
#include "outfile.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <sched.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

#define AB_DEFAULT_PAIRS 10
#define AB_DEFAULT_WAIT_S 2.0
#define MAX_ARGS 128

static int ab_usage(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int ab_usage(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fprintf(stderr, "qbatch-bench: --ab: ");
    vfprintf(stderr, fmt, ap);
    fprintf(stderr, "\n");
    va_end(ap);
    return EXIT_BENCH_USAGE;
}

void ab_note(ab_run *run, const char *fmt, ...)
{
    if (run->n_notes >= (int)(sizeof run->notes / sizeof run->notes[0])) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(run->notes[run->n_notes], sizeof run->notes[0], fmt, ap);
    va_end(ap);
    for (int i = 0; i < run->n_notes; i++)
        if (!strcmp(run->notes[i], run->notes[run->n_notes])) return;
    run->n_notes++;
}

/* ---- A and B --------------------------------------------------------------------------- */

static int is_exec(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 && S_ISREG(st.st_mode) && access(path, X_OK) == 0;
}

static void append_path(char *list, size_t len, const char *dir)
{
    struct stat st;
    if (stat(dir, &st) || !S_ISDIR(st.st_mode)) return;
    size_t l = strlen(list);
    snprintf(list + l, len - l, "%s%s", l ? ":" : "", dir);
}

/* an installed prefix's library folders: PREFIX/lib/<multiarch> (Debian's x86_64-linux-gnu
 * and the like), PREFIX/lib64, PREFIX/lib, those that exist */
static void prefix_libpath(const char *prefix, char *out, size_t len)
{
    char lib[4200], sub[4500];
    out[0] = 0;
    snprintf(lib, sizeof lib, "%s/lib", prefix);
    DIR *d = opendir(lib);
    for (struct dirent *e; d && (e = readdir(d));)
        if (strstr(e->d_name, "-linux-")) {
            snprintf(sub, sizeof sub, "%s/%s", lib, e->d_name);
            append_path(out, len, sub);
        }
    if (d) closedir(d);
    snprintf(sub, sizeof sub, "%s/lib64", prefix);
    append_path(out, len, sub);
    append_path(out, len, lib);
}

static int peer_built(const char *name)
{
    const bench_peer *p;
    int n = bench_peers(&p);
    for (int i = 0; i < n; i++)
        if (!strcmp(p[i].name, name)) return 1;
    return 0;
}

/* the two-valued settings of this build: SPEC prefix, the child's option, its two values */
typedef struct {
    const char *prefix, *option, *what, *values[2];
    ab_kind kind;
} ab_setting;
static const ab_setting settings[] = {
    {"accuracy:", "--accuracy", "accuracy", {"high", "fast"}, AB_ACCURACY},
    {"check:", "--check-inputs", "check setting", {"on", "off"}, AB_CHECK},
};

static const ab_setting *setting_of(const char *spec)
{
    for (size_t k = 0; k < sizeof settings / sizeof settings[0]; k++)
        if (!strncmp(spec, settings[k].prefix, strlen(settings[k].prefix))) return &settings[k];
    return NULL;
}

/* one side: 0, or an exit status with the message printed */
static int resolve_side(ab_side *s, const char *spec, const char *which)
{
    const ab_setting *set;
    memset(s, 0, sizeof *s);
    s->spec = spec;
    struct stat st;
    int is_dir = stat(spec, &st) == 0 && S_ISDIR(st.st_mode);
    if (!is_dir && !strncmp(spec, "backend:", 8)) {
        const char *name = spec + 8, *pn = !strncmp(name, "peer:", 5) ? name + 5 : name;
        s->kind = AB_BACKEND;
        if (peer_built(pn)) {
            snprintf(s->setting[1], sizeof s->setting[1], "peer:%s", pn);
        } else {
            int b = qb_backend_from_name(name);
            if (!*name || b <= QB_BACKEND_AUTO || !strcmp(name, "auto"))
                return ab_usage("%s '%s': unknown backend '%s'; valid: scalar, sse41, avx2, avx512, opencl, "
                                "peer:NAME (built peers: %s)", which, spec, name, bench_peer_names());
            const char *why = backend_unavailable_reason((qb_backend)b);
            if (why) return ab_usage("%s '%s': backend '%s' is not available here: %s", which, spec, name, why);
            snprintf(s->setting[1], sizeof s->setting[1], "%s", name);
        }
        snprintf(s->setting[0], sizeof s->setting[0], "--backend");
    } else if (!is_dir && (set = setting_of(spec))) {
        const char *v = spec + strlen(set->prefix);
        if (strcmp(v, set->values[0]) && strcmp(v, set->values[1]))
            return ab_usage("%s '%s': unknown %s '%s'; valid: %s%s, %s%s", which, spec, set->what, v, set->prefix,
                            set->values[0], set->prefix, set->values[1]);
        s->kind = set->kind;
        snprintf(s->setting[0], sizeof s->setting[0], "%s", set->option);
        snprintf(s->setting[1], sizeof s->setting[1], "%s", v);
    } else if (is_dir) {
        char path[4200];
        snprintf(path, sizeof path, "%s/bench/qbatch-bench", spec);
        if (is_exec(path)) {
            s->kind = AB_BUILD;
        } else {
            snprintf(path, sizeof path, "%s/bin/qbatch-bench", spec);
            if (!is_exec(path))
                return ab_usage("%s '%s': neither a build directory (no executable %s/bench/qbatch-bench: configured "
                                "with -Dbench=false, or not built yet?) nor an installed prefix (no %s/bin/qbatch-bench)",
                                which, spec, spec, spec);
            s->kind = AB_PREFIX;
            prefix_libpath(spec, s->libpath, sizeof s->libpath);
        }
        if (!realpath(path, s->binary)) snprintf(s->binary, sizeof s->binary, "%.4000s", path);
        return 0;
    } else if (strchr(spec, ':') && strncmp(spec, "/", 1) && strncmp(spec, ".", 1)) {
        return ab_usage("%s '%s': unknown setting; settings are backend:NAME, accuracy:high|fast and check:on|off (or "
                        "give a build directory or an installed prefix)", which, spec);
    } else {
        return ab_usage("%s '%s': %s; A and B are build directories (DIR/bench/qbatch-bench), installed prefixes "
                        "(PREFIX/bin/qbatch-bench), backend:NAME, accuracy:high|fast or check:on|off", which, spec,
                        stat(spec, &st) ? strerror(errno) : "not a directory");
    }
    /* a setting: this very program */
    ssize_t l = readlink("/proc/self/exe", s->binary, sizeof s->binary - 1);
    if (l <= 0) return ab_usage("%s '%s': cannot find this program (/proc/self/exe): %s", which, spec, strerror(errno));
    s->binary[l] = 0;
    return 0;
}

/* ---- child processes ----------------------------------------------------------------------- */

/* the environment a side's children get: LD_LIBRARY_PATH led by a prefix's library folders;
 * for settings of this build QBATCH_BENCH_NO_BASELINE (suite.c), built before fork so that the
 * child calls nothing but async-signal-safe functions until exec */
typedef struct {
    char *envp[4096];
    char ld[16384], nobase[32];
} child_env;

static void make_env(child_env *e, const ab_side *s)
{
    int n = 0;
    const char *old_ld = getenv("LD_LIBRARY_PATH");
    for (char **p = environ; *p && n < 4090; p++)
        if (strncmp(*p, "LD_LIBRARY_PATH=", 16) && strncmp(*p, "QBATCH_BENCH_NO_BASELINE=", 25)) e->envp[n++] = *p;
    if (s->libpath[0])
        snprintf(e->ld, sizeof e->ld, "LD_LIBRARY_PATH=%s%s%s", s->libpath, old_ld && *old_ld ? ":" : "",
                 old_ld ? old_ld : "");
    else if (old_ld)
        snprintf(e->ld, sizeof e->ld, "LD_LIBRARY_PATH=%s", old_ld);
    else e->ld[0] = 0;
    if (e->ld[0]) e->envp[n++] = e->ld;
    if (s->kind == AB_BACKEND || s->kind == AB_ACCURACY || s->kind == AB_CHECK) {
        snprintf(e->nobase, sizeof e->nobase, "QBATCH_BENCH_NO_BASELINE=1");
        e->envp[n++] = e->nobase;
    }
    e->envp[n] = NULL;
}

/* runs args[0] with stdout and stderr into the two files; the wait status, or -1 */
static int run_child(char *const *args, const child_env *env, const cpu_set_t *pin, FILE *out, FILE *err)
{
    fflush(NULL);
    pid_t pid = fork();
    if (pid < 0) return -1;
    if (pid == 0) {
        if (pin && sched_setaffinity(0, sizeof *pin, pin)) {
            static const char m[] = "qbatch-bench --ab: sched_setaffinity failed: the child runs unpinned\n";
            if (write(fileno(err), m, sizeof m - 1) < 0) _exit(126);
        }
        if (dup2(fileno(out), 1) < 0 || dup2(fileno(err), 2) < 0) _exit(126);
        execve(args[0], args, env->envp);
        static const char m[] = "qbatch-bench --ab: exec failed\n";
        if (write(2, m, sizeof m - 1) < 0) _exit(127);
        _exit(127);
    }
    int st;
    while (waitpid(pid, &st, 0) < 0)
        if (errno != EINTR) return -1;
    return st;
}

static char *slurp(FILE *f)
{
    if (fflush(f) || fseek(f, 0, SEEK_END)) return NULL;
    long n = ftell(f);
    if (n < 0 || fseek(f, 0, SEEK_SET)) return NULL;
    char *buf = malloc((size_t)n + 1);
    if (!buf) return NULL;
    size_t got = fread(buf, 1, (size_t)n, f);
    buf[got] = 0;
    return buf;
}

/* the last few lines of a child's standard error, for a message */
static const char *tail_lines(const char *s, int lines)
{
    const char *p = s + strlen(s);
    while (p > s && (p[-1] == '\n')) p--;
    for (int k = 0; p > s; p--)
        if (p[-1] == '\n' && ++k == lines) break;
    return p;
}

/* ---- the children's CSV ---------------------------------------------------------------------- */

/* one CSV line split in place into fields (quoted fields, "" inside them); the count */
static int csv_split(char *line, char **f, int max)
{
    int n = 0;
    char *p = line;
    while (n < max) {
        char *out = p;
        f[n++] = out;
        if (*p == '"') {
            for (p++; *p; p++) {
                if (*p == '"' && p[1] == '"') *out++ = '"', p++;
                else if (*p == '"') {
                    p++;
                    break;
                } else *out++ = *p;
            }
            while (*p && *p != ',') p++;
        } else {
            while (*p && *p != ',') *out++ = *p++;
        }
        int more = *p == ',';
        *out = 0;
        if (!more) break;
        p++;
    }
    return n;
}

static int col(char **head, int n, const char *name)
{
    for (int i = 0; i < n; i++)
        if (!strcmp(head[i], name)) return i;
    return -1;
}

static ab_row *find_row(ab_run *run, const char *key, int *cap)
{
    for (int i = 0; i < run->n_rows; i++)
        if (!strcmp(run->rows[i].key, key)) return &run->rows[i];
    if (run->n_rows == *cap) {
        int nc = *cap ? 2 * *cap : 32;
        ab_row *r = realloc(run->rows, (size_t)nc * sizeof *r);
        if (!r) return NULL;
        run->rows = r, *cap = nc;
    }
    ab_row *r = &run->rows[run->n_rows++];
    memset(r, 0, sizeof *r);
    snprintf(r->key, sizeof r->key, "%s", key);
    return r;
}

/*
 * One child's report into the rows, at pair `pair`, side `side`. Both reports match by name
 * without the setting compared: the core suites' CSV (name, operation, accuracy, backend, n,
 * threads, ns_per_elem, error, and samples_redone, busy_samples_kept where the build has them)
 * and the skinning suite's (row, backend, unit, median, threads). Returns the rows read, or
 * -1 (out of memory); *failed counts the rows the child reports as failed.
 */
static int read_report(ab_run *run, char *csv, int side, int pair, ab_kind kind, int *cap, int *failed,
                       char *failed_name, size_t failed_len)
{
    char *save, *line = strtok_r(csv, "\n", &save);
    if (!line) return 0;
    char *head[64], *f[64];
    int nh = csv_split(line, head, 64);
    int c_op = col(head, nh, "operation"), c_acc = col(head, nh, "accuracy"), c_be = col(head, nh, "backend");
    int c_n = col(head, nh, "n"), c_thr = col(head, nh, "threads"), c_ns = col(head, nh, "ns_per_elem");
    int c_err = col(head, nh, "error"), c_red = col(head, nh, "samples_redone"), c_kept = col(head, nh, "busy_samples_kept");
    int c_row = col(head, nh, "row"), c_unit = col(head, nh, "unit"), c_med = col(head, nh, "median");
    int core = c_op >= 0 && c_be >= 0 && c_n >= 0 && c_thr >= 0 && c_ns >= 0;
    int skin = c_row >= 0 && c_be >= 0 && c_unit >= 0 && c_med >= 0 && c_thr >= 0;
    if (!core && !skin) return 0;
    int rows = 0;
    while ((line = strtok_r(NULL, "\n", &save))) {
        int nf = csv_split(line, f, 64);
        if (nf < nh) continue;
        char key[256];
        const char *value, *unit = "ns/elem";
        if (core) {
            const char *acc = c_acc >= 0 ? f[c_acc] : "-";
            snprintf(key, sizeof key, "%s%s%s%s%s/n:%s/threads:%s", f[c_op], kind != AB_ACCURACY && strcmp(acc, "-") ? "/" : "",
                     kind != AB_ACCURACY && strcmp(acc, "-") ? acc : "", kind != AB_BACKEND ? "/" : "",
                     kind != AB_BACKEND ? f[c_be] : "", f[c_n], f[c_thr]);
            value = f[c_ns];
            if ((c_err >= 0 && f[c_err][0]) || !value[0]) {
                if (!(*failed)++) snprintf(failed_name, failed_len, "%s: %s", key, c_err >= 0 ? f[c_err] : "no time");
                continue;
            }
        } else {
            snprintf(key, sizeof key, "%s%s%s/threads:%s", f[c_row], kind != AB_BACKEND ? "/" : "",
                     kind != AB_BACKEND ? f[c_be] : "", f[c_thr]);
            value = f[c_med], unit = f[c_unit];
        }
        ab_row *r = find_row(run, key, cap);
        if (!r) return -1;
        snprintf(r->name, sizeof r->name, "%s", key);
        snprintf(r->unit, sizeof r->unit, "%s", unit);
        size_t ul = strlen(unit);
        r->rate = ul > 2 && !strcmp(unit + ul - 2, "/s");
        r->v[side][pair] = strtod(value, NULL);
        r->have[side][pair] = 1;
        if (c_red >= 0) r->redone[side] += atoi(f[c_red]);
        if (c_kept >= 0) r->busy_kept[side] += atoi(f[c_kept]);
        rows++;
    }
    return rows;
}

/* ---- the idle check ------------------------------------------------------------------------ */

/* waits, at most wait_s, until every online core was under AB_IDLE_SHARE busy over one
 * AB_IDLE_WINDOW_S window: 1 met, 0 not (*share: the busiest core of the last window), -1 no
 * /proc/stat. This process sleeps meanwhile, so any busy core, the children's own included,
 * is another process's work. */
static int wait_idle(double wait_s, double *share)
{
    double t0 = timer_now();
    cpustat a, b;
    do {
        if (cpustat_read(&a)) return -1;
        struct timespec ts = {0, (long)(AB_IDLE_WINDOW_S * 1e9)};
        while (nanosleep(&ts, &ts) && errno == EINTR) {
        }
        if (cpustat_read(&b)) return -1;
        *share = cpustat_busiest(&a, &b, NULL, NULL);
        if (*share < AB_IDLE_SHARE) return 1;
    } while (timer_now() - t0 + AB_IDLE_WINDOW_S <= wait_s);
    return 0;
}

/* ---- the run ----------------------------------------------------------------------------------- */

static int in_list(const char *key, const char *const *list, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!strcmp(key, list[i])) return 1;
    return 0;
}

/* the suite options of the command line, as given, for every child; 0 or an exit status */
static int child_options(int argc, char **argv, const char **opt, int *n_opt)
{
    /* forwarded as given (main.c has checked them), and this run's own, left out */
    static const char *const fwd[] = {"--suite", "--op", "--backend", "--n", "--threads", "--accuracy", "--min-time",
                                      "--repeat", "--seed", "--align", "--benchmark_filter", "--benchmark_repetitions",
                                      "--benchmark_min_time"};
    static const char *const own[] = {"--format", "--out", "--benchmark_format", "--benchmark_out",
                                      "--benchmark_out_format", "--ab-pairs", "--ab-time", "--ab-wait"};
    int n = 0, suite = 0, threads = 0;
    for (int i = 1; i < argc; i++) {
        char key[64];
        snprintf(key, sizeof key, "%s", argv[i]);
        char *eq = strchr(key, '=');
        if (eq) *eq = 0;
        if (!strcmp(key, "--ab")) {
            i += 2;
        } else if (in_list(key, fwd, sizeof fwd / sizeof fwd[0])) {
            suite |= !strcmp(key, "--suite"), threads |= !strcmp(key, "--threads");
            if (n + 2 >= MAX_ARGS - 24) return ab_usage("too many options for the children");
            opt[n++] = argv[i];
            if (!eq && i + 1 < argc) opt[n++] = argv[++i];
        } else if (in_list(key, own, sizeof own / sizeof own[0])) {
            if (!eq) i++;
        } /* flags: --no-roof, --no-compare, --no-progress (every child gets them), the rest refused before */
    }
    /* the default rows: the quick suite's, on one thread (children pinned to one core) */
    if (!suite) opt[n++] = "--suite", opt[n++] = "quick";
    if (!threads) opt[n++] = "--threads", opt[n++] = "1";
    *n_opt = n;
    return 0;
}

static int check_config(const bench_config *c, const ab_side *s)
{
    int settings = s[0].kind == AB_BACKEND || s[0].kind == AB_ACCURACY || s[0].kind == AB_CHECK;
    int builds_b = s[1].kind == AB_BUILD || s[1].kind == AB_PREFIX;
    if (settings ? s[1].kind != s[0].kind : !builds_b)
        return ab_usage("A '%s' and B '%s' are not alike: compare two builds (directories or prefixes), two "
                        "backend:, two accuracy: or two check: settings", s[0].spec, s[1].spec);
    if (s[0].kind == AB_BACKEND && c->backends_given)
        return ab_usage("--backend and --ab backend:... both choose the backend; drop one");
    if (s[0].kind == AB_ACCURACY && c->accs_given)
        return ab_usage("--accuracy and --ab accuracy:... both choose the accuracy; drop one");
    if (s[0].kind == AB_CHECK && c->check_given)
        return ab_usage("--check-inputs and --ab check:... both choose the input checks; drop one");
    if (c->compare_only) return ab_usage("--compare does not apply: --ab compares times");
    if (c->plot_dir) return ab_usage("--plot does not apply: --ab reports ratios, not throughput curves");
    if (c->asset_path || c->instances) return ab_usage("--asset and --instances do not apply (the skinning suite's synthetic rows do)");
    if (!strcmp(c->suite, "isa")) return ab_usage("--suite isa does not apply (its rates are the CPU's, not a build's)");
    if (c->ab_pairs && c->ab_time > 0) return ab_usage("give --ab-pairs N or --ab-time S, not both");
    return 0;
}

static void cpu_list(const cpu_set_t *set, char *buf, size_t len)
{
    buf[0] = 0;
    for (int c = 0; c < CPU_SETSIZE; c++) {
        if (!CPU_ISSET(c, set)) continue;
        int e = c;
        while (e + 1 < CPU_SETSIZE && CPU_ISSET(e + 1, set)) e++;
        size_t l = strlen(buf);
        if (e > c) snprintf(buf + l, len - l, "%s%d-%d", l ? "," : "", c, e);
        else snprintf(buf + l, len - l, "%s%d", l ? "," : "", c);
        c = e;
    }
}

/* the children's cores: one (the last the parent may use; the first takes more of the system's
 * interrupts) when every row runs on one thread, else all of them */
static void choose_pin(const bench_config *c, ab_run *run, cpu_set_t *pin)
{
    cpu_set_t allowed;
    CPU_ZERO(&allowed);
    if (sched_getaffinity(0, sizeof allowed, &allowed)) CPU_SET(0, &allowed);
    int multi = 0;
    for (int i = 0; i < c->n_threads; i++) multi |= c->threads[i] != 1;
    char list[128];
    if (multi) {
        *pin = allowed;
        cpu_list(pin, list, sizeof list);
        snprintf(run->pinning, sizeof run->pinning, "children on cpus %s (rows on more than one thread; OpenMP "
                 "binds their threads)", list);
        return;
    }
    int last = 0;
    for (int k = 0; k < CPU_SETSIZE; k++)
        if (CPU_ISSET(k, &allowed)) last = k;
    CPU_ZERO(pin);
    CPU_SET(last, pin);
    snprintf(run->pinning, sizeof run->pinning, "children pinned to cpu %d (sched_setaffinity before exec)", last);
}

/* the side's --version line: the binary must start (its library found) before any pair runs */
static int probe_version(ab_side *s, const char *which)
{
    char *args[] = {s->binary, "--version", NULL};
    child_env *env = malloc(sizeof *env);
    FILE *out = tmpfile(), *err = tmpfile();
    int rc = 0;
    if (!env || !out || !err) {
        fprintf(stderr, "qbatch-bench: --ab: cannot make temporary files: %s\n", strerror(errno));
        rc = EXIT_BENCH_RUNTIME;
    } else {
        make_env(env, s);
        int st = run_child(args, env, NULL, out, err);
        char *so = slurp(out), *se = slurp(err);
        if (st < 0 || !WIFEXITED(st) || WEXITSTATUS(st) || !so || strncmp(so, "qbatch-bench ", 13))
            rc = ab_usage("%s '%s': %s --version does not run%s%s%s", which, s->spec, s->binary,
                          se && *se ? ": " : "", se && *se ? tail_lines(se, 3) : "",
                          s->libpath[0] ? " (LD_LIBRARY_PATH led by the prefix's library folders)" : "");
        else snprintf(s->version, sizeof s->version, "%.*s", (int)strcspn(so, "\n"), so);
        free(so), free(se);
    }
    if (out) fclose(out);
    if (err) fclose(err);
    free(env);
    return rc;
}

/* one pair's two children, in the order `first`, then the other */
static int run_pair(ab_run *run, int pair, const char **opt, int n_opt, const cpu_set_t *pin,
                    child_env *env[2], int *cap, int *failed)
{
    for (int k = 0; k < 2; k++) {
        int side = pair % 2 == 0 ? k : 1 - k; /* ABBA: A first in pairs 1, 3, 5, ... */
        const ab_side *s = &run->side[side];
        const char *which = side ? "B" : "A";
        char *args[MAX_ARGS];
        int na = 0;
        args[na++] = (char *)s->binary;
        for (int i = 0; i < n_opt; i++) args[na++] = (char *)opt[i];
        if (s->setting[0][0]) args[na++] = (char *)s->setting[0], args[na++] = (char *)s->setting[1];
        static const char *const common[] = {"--format", "csv", "--no-roof", "--no-compare", "--no-progress"};
        for (size_t i = 0; i < sizeof common / sizeof common[0]; i++) args[na++] = (char *)common[i];
        args[na] = NULL;
        progress_update(2 * pair + k, which, -1);
        FILE *out = tmpfile(), *err = tmpfile();
        if (!out || !err) {
            fprintf(stderr, "qbatch-bench: --ab: cannot make temporary files: %s\n", strerror(errno));
            if (out) fclose(out);
            if (err) fclose(err);
            return EXIT_BENCH_RUNTIME;
        }
        int st = run_child(args, env[side], pin, out, err);
        char *so = slurp(out), *se = slurp(err);
        fclose(out), fclose(err);
        int rc = 0, code = st >= 0 && WIFEXITED(st) ? WEXITSTATUS(st) : -1;
        if (code != 0 && code != 1) {
            progress_end();
            char how[48];
            if (code >= 0) snprintf(how, sizeof how, "exit status %d", code);
            else if (st >= 0 && WIFSIGNALED(st)) snprintf(how, sizeof how, "signal %d", WTERMSIG(st));
            else snprintf(how, sizeof how, "not started: %s", strerror(errno));
            fprintf(stderr, "qbatch-bench: --ab: %s ('%s') %s in pair %d (%s)%s\n", which, s->spec,
                    code == 2 ? "refused the options" : "failed", pair + 1, how, se && *se ? "; its messages:" : "");
            if (se && *se) fprintf(stderr, "%s%s", tail_lines(se, 6), se[strlen(se) - 1] == '\n' ? "" : "\n");
            rc = code == 2 ? EXIT_BENCH_USAGE : EXIT_BENCH_RUNTIME;
        } else {
            char first_failed[300] = "";
            ab_kind kind = s->kind == AB_PREFIX ? AB_BUILD : s->kind;
            int f = 0, got = so ? read_report(run, so, side, pair, kind, cap, &f, first_failed, sizeof first_failed) : -1;
            if (got < 0) {
                fprintf(stderr, "qbatch-bench: --ab: out of memory\n");
                rc = EXIT_BENCH_RUNTIME;
            } else if (got == 0 && !f) {
                progress_end();
                fprintf(stderr, "qbatch-bench: --ab: %s ('%s') reported no rows in pair %d%s\n%s", which, s->spec,
                        pair + 1, se && *se ? "; its messages:" : "", se ? tail_lines(se, 6) : "");
                rc = EXIT_BENCH_RUNTIME;
            }
            if (f) {
                *failed += f;
                ab_note(run, "%s's runs reported failed rows, left out of those pairs (the first: %s)", which, first_failed);
            }
        }
        free(so), free(se);
        if (rc) return rc;
    }
    return 0;
}

int ab_main(const bench_config *c, int argc, char **argv)
{
    static ab_run run;
    int rc;
    memset(&run, 0, sizeof run);
    if ((rc = resolve_side(&run.side[0], c->ab[0], "A")) || (rc = resolve_side(&run.side[1], c->ab[1], "B"))) return rc;
    if ((rc = check_config(c, run.side))) return rc;
    const char *opt[MAX_ARGS];
    int n_opt = 0;
    if ((rc = child_options(argc, argv, opt, &n_opt))) return rc;
    if ((rc = probe_version(&run.side[0], "A")) || (rc = probe_version(&run.side[1], "B"))) return rc;
    machine_probe(&run.machine);
    cpu_set_t pin;
    choose_pin(c, &run, &pin);
    run.child_args[0] = 0;
    for (int i = 0; i < n_opt; i++) {
        size_t l = strlen(run.child_args);
        snprintf(run.child_args + l, sizeof run.child_args - l, "%s%s", i ? " " : "", opt[i]);
    }
    run.wait_s = c->ab_wait >= 0 ? c->ab_wait : AB_DEFAULT_WAIT_S;
    int target = c->ab_pairs ? c->ab_pairs : AB_DEFAULT_PAIRS;
    child_env *env[2] = {malloc(sizeof(child_env)), malloc(sizeof(child_env))};
    if (!env[0] || !env[1]) {
        free(env[0]), free(env[1]);
        fprintf(stderr, "qbatch-bench: --ab: out of memory\n");
        return EXIT_BENCH_RUNTIME;
    }
    make_env(env[0], &run.side[0]), make_env(env[1], &run.side[1]);
    int cap = 0, failed = 0, idle_unreadable = 0;
    double t0 = timer_now();
    progress_start(c->progress && isatty(2), 2 * (c->ab_time > 0 ? AB_MIN_PAIRS : target));
    for (int p = 0; p < AB_MAX_PAIRS && !rc; p++) {
        if (c->ab_time > 0 ? p >= AB_MIN_PAIRS && p % 2 == 0 && timer_now() - t0 >= c->ab_time : p >= target) break;
        if (run.wait_s > 0 && !idle_unreadable) {
            double share = 0;
            int met = wait_idle(run.wait_s, &share);
            if (met < 0) idle_unreadable = 1;
            else if (met) run.idle_met++;
            else {
                size_t l = strlen(run.idle_missed);
                if (l < sizeof run.idle_missed - 8) snprintf(run.idle_missed + l, sizeof run.idle_missed - l, "%s%d", l ? ", " : "", p + 1);
                if (share > run.idle_worst) run.idle_worst = share;
            }
        }
        rc = run_pair(&run, p, opt, n_opt, &pin, env, &cap, &failed);
        if (!rc) run.pairs = p + 1;
    }
    progress_end();
    free(env[0]), free(env[1]);
    if (rc) {
        free(run.rows);
        return rc;
    }
    if (idle_unreadable) ab_note(&run, "no idle check: /proc/stat cannot be read");
    if (run.idle_missed[0])
        ab_note(&run, "the cores were never all under %.0f%% busy within %.3g s before pairs %s (started anyway; the "
                      "busiest core at %.0f%%): another process shares the machine, and the per-pair ratios carry its "
                      "noise into the intervals", 100 * AB_IDLE_SHARE, run.wait_s, run.idle_missed,
                100 * (run.idle_worst < 1 ? run.idle_worst : 1));
    int redone[2] = {0, 0}, kept[2] = {0, 0}, one_sided = 0;
    char one_sided_name[300] = "";
    for (int i = 0; i < run.n_rows; i++) {
        ab_row *r = &run.rows[i];
        ab_stats(r);
        for (int s = 0; s < 2; s++) redone[s] += r->redone[s], kept[s] += r->busy_kept[s];
        int in[2] = {0, 0};
        for (int p = 0; p < run.pairs; p++) in[0] |= r->have[0][p], in[1] |= r->have[1][p];
        if (!in[0] || !in[1]) {
            if (!one_sided++) snprintf(one_sided_name, sizeof one_sided_name, "%s, only in %s", r->name, in[0] ? "A" : "B");
        }
    }
    if (one_sided)
        ab_note(&run, "%d rows ran on one side only and are not compared (the first: %s)", one_sided, one_sided_name);
    if (redone[0] + redone[1] + kept[0] + kept[1])
        ab_note(&run, "the children took samples again because another core was busy during them: A %d, B %d; and "
                      "kept busy samples after their retries: A %d, B %d (timer.c)", redone[0], redone[1], kept[0], kept[1]);
    run.wall_s = timer_now() - t0;
    qb_outfile of;
    FILE *out = bench_out_open(c->out_path, &of);
    if (!out) {
        free(run.rows);
        return EXIT_BENCH_OUTPUT;
    }
    if (c->format == FMT_JSON) report_ab_json(out, &run);
    else if (c->format == FMT_CSV) report_ab_csv(out, &run);
    else report_ab_table(out, &run);
    free(run.rows);
    if (bench_out_close(c->out_path, &of)) return EXIT_BENCH_OUTPUT;
    return failed ? EXIT_BENCH_FAILED : EXIT_BENCH_OK;
}
