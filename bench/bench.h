/*
 * qbatch-bench: the benchmark engine (bench/). Shared types of its modules:
 *   main.c       command line, orchestration, exit status
 *   suite.c      suites and filters -> the list of rows; sizes from the cache hierarchy
 *   data.c       distinct random inputs (parallel, deterministic), scalar references, errors
 *   timer.c      clocks, warm-up, calibration, median of repeated samples, thread pinning
 *   cpustat.c    per-core busy time from /proc/stat (busy samples, the --ab idle check)
 *   roof.c       STREAM-style copy and triad (the memory-bandwidth roof)
 *   machine.c    CPU model, ISA extensions, cores, caches, compiler, library, backends
 *   compare.c    accuracy of every backend and peer on every input class (--compare)
 *   report_*.c   table, CSV, Google Benchmark JSON
 *   plot.c       gnuplot data, scripts and images (--plot DIR)
 *   progress.c   progress bar on standard error (terminal only)
 *   ab.c         --ab A B: two builds or settings timed alternately as child processes
 *   ab_stats.c   --ab: per-row medians, ratio, Hodges-Lehmann interval, verdict
 *   report_ab.c  --ab: table, CSV, JSON
 *   peers/       cglm, Eigen and a double-precision Lie-group comparator
 */
#ifndef QBATCH_BENCH_H
#define QBATCH_BENCH_H

#include <stdint.h>
#include <stdio.h>

#include "outfile.h"
#include "support/qbt.h"

#define BENCH_MAX_SIZES 32
#define BENCH_MAX_THREADS 8
#define BENCH_MAX_OPS 64
#define BENCH_MAX_PEERS 8

/* exit statuses */
/* a failed output write is EXIT_BENCH_OUTPUT (2), as qbatch-traj and qbatch-anim exit on bad
 * input or output: nothing partial is left (tools/outfile.h) */
enum { EXIT_BENCH_OK = 0, EXIT_BENCH_FAILED = 1, EXIT_BENCH_USAGE = 2, EXIT_BENCH_OUTPUT = 2, EXIT_BENCH_RUNTIME = 3 };

typedef enum { FMT_TABLE, FMT_CSV, FMT_JSON } bench_format;
typedef enum { LEVEL_L1, LEVEL_L2, LEVEL_L3, LEVEL_DRAM } bench_level;

/* ---- peers (comparators from other libraries, timed by the same harness) -------------- */

/* runs on the SoA buffers of qbt's op (slerp: 9 inputs, 4 outputs; rotate: 7 and 3) */
typedef void (*peer_fn)(const float *const *in, float *const *out, size_t n);
typedef struct {
    const char *name;  /* "cglm", "eigen", "lie" */
    const char *op;    /* qbt op name it stands beside */
    const char *what;  /* the call it times */
    peer_fn fn;
    int slow;          /* double-precision reference: skipped at DRAM sizes in the default suite */
} bench_peer;

int bench_peers(const bench_peer **out); /* the peers built into this binary */
const char *bench_peer_names(void);      /* "cglm, eigen, lie" (those built), for messages */

/* ---- machine ---------------------------------------------------------------------- */

typedef struct {
    char cpu_model[128];
    char isa[256];
    int cores_online;
    long l1d, l2, l3;              /* bytes, as the OS reports them (0 unknown) */
    long l3_effective;             /* what the sizes use (see machine.c: VM figures) */
    char l3_note[200];
    long long mem_available;       /* bytes */
    char compiler[128], flags[256], build_type[32];
    char library[64];
    char backends_built[128];
    char opencl[512];
    char peers[128];
    char pinning[200];
    char date[40], host[64];
} bench_machine;

void machine_probe(bench_machine *m);
void machine_print(FILE *f, const bench_machine *m);
const char *backend_unavailable_reason(qb_backend b); /* NULL if available */
long long machine_mem_available(void);

/* ---- sizes, rows, results ---------------------------------------------------------- */

typedef struct {
    const qbt_op *op;
    int acc;                /* qb_accuracy; -1 for ops where it makes no difference */
} bench_opsel;

typedef struct {
    /* what */
    const qbt_op *op;
    int acc;                /* qb_accuracy, or -1 (no accuracy choice) */
    int backend;            /* qb_backend, or -1 for a peer */
    const bench_peer *peer;
    size_t n;
    int threads_req;        /* 1, N, or QB_THREADS_ALL */
    int threads;            /* resolved */
    bench_level level;
    int hidden;             /* scalar baseline measured for speedups but not asked for */
    /* results */
    int done, ok;
    char error[160];
    double med_s, min_s, max_s;  /* one call over n elements, seconds */
    double sample_s[64];         /* the first 64 samples, seconds a call (JSON repetitions) */
    double cpu_s;                /* process CPU seconds per call (median sample) */
    long long iterations;        /* calls timed in all samples */
    int samples, calls_per_sample;
    int samples_redone;          /* samples taken again: another core was busy during them */
    int busy_kept;               /* samples kept although another core was busy (retries ran out) */
    int busy_watched;            /* 0: no other core to watch (all cores, OpenCL) or no /proc/stat */
    double max_err;              /* max |out - scalar| per component (rotate: / |p|) */
    uint32_t max_ulp;            /* max ulp distance from the scalar backend */
    int ref_checked;             /* 0: no reference (scalar itself or not comparable) */
    double speedup;              /* scalar time / this time (same op, accuracy, n, threads); 0 = n/a */
    double gbps, roof_share;     /* GB/s moved (op->bytes per element), share of the roof */
    int bound;                   /* 0 n/a (not DRAM), 1 memory-bound, 2 compute-bound */
    /* OpenCL only */
    int has_cl, cl_cached;
    double cl_kernel_s, cl_total_s, cl_build_s;
} bench_row;

typedef struct {
    double copy_gbps[2], triad_gbps[2]; /* [0] one thread, [1] all cores */
    double copy_nt_gbps[2];             /* copy with non-temporal stores */
    int threads_all;
    size_t bytes;                       /* working set of the arrays */
    int done, measured_twice;
} bench_roof;

typedef struct {
    /* per (op, backend|peer, accuracy) over all input classes */
    const qbt_op *op;
    int acc, backend;
    const bench_peer *peer;
    double max_abs, mean_abs, max_angle, max_norm;
    uint32_t max_ulp;       /* vs scalar (same inputs); UINT32_MAX NaN mismatch */
    int ulp_valid;
    const char *worst_class;
    int worst_extrap;
    double bound;
    int pass;               /* 1 pass, 0 fail; peers: within (1) / exceeds (0) qbatch's bound */
    long long elements;
} bench_cmp;

typedef struct {
    int n_sizes;
    size_t sizes[BENCH_MAX_SIZES];
    bench_level levels[BENCH_MAX_SIZES];
    char why[BENCH_MAX_SIZES][160];  /* how each size was chosen */
} bench_sizes;

typedef struct {
    const char *suite;
    double min_time;
    int repeat;
    int repeat_given;       /* --repeat given (suites with their own default use it then) */
    uint64_t seed;
    int align;              /* --align: the arrays' byte offset from a 64-byte boundary is 64 - align (64: none) */
    const char *filter;     /* --benchmark_filter: an extended regex over the rows' names, or NULL */
    int gb_repetitions;     /* --benchmark_repetitions given: JSON rows as Google Benchmark's repetitions */
    bench_format format;
    int format_set;
    const char *out_path;
    const char *plot_dir;
    const char *asset_path; /* --asset: the skinning suite on a real character */
    size_t instances;       /* --instances (0: the default, 16) */
    int compare_only;
    int no_compare, no_roof, list;
    int progress;           /* 1 on a terminal */
    size_t cmp_n;           /* elements per input class in the compare */
    /* filters (0 = not given) */
    int n_ops; bench_opsel ops[BENCH_MAX_OPS * 2];
    int ops_given;
    int n_backends; int backends[QB_BACKEND_COUNT]; int backends_given;
    int n_peers; const bench_peer *peers[BENCH_MAX_PEERS]; int peers_given;
    int n_sizes; size_t sizes[BENCH_MAX_SIZES];
    int n_threads; int threads[BENCH_MAX_THREADS];
    int accs_given; int acc_mask;   /* bit 0 HIGH, bit 1 FAST */
    int check_inputs, check_given;  /* --check-inputs on|off: the contexts validate every input */
    /* --ab A B (ab.c) */
    const char *ab[2];
    int ab_pairs;           /* --ab-pairs (0: not given) */
    double ab_time;         /* --ab-time seconds (0: not given) */
    double ab_wait;         /* --ab-wait seconds (-1: not given) */
} bench_config;

typedef struct {
    bench_machine machine;
    bench_config cfg;
    bench_sizes sizes;
    bench_roof roof;
    bench_row *rows;
    int n_rows;
    bench_cmp *cmp;
    int n_cmp;
    int cmp_compact;
    char notes[16][480];
    int n_notes;
    double wall_s;
    double lane_rate[3];    /* floats per ns of mul and add (and FMA) at 128, 256, 512 bits; 0: not measured */
} bench_report;

void report_note(bench_report *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* suite.c */
int suite_known(const char *name);
void suite_sizes(const bench_report *r, bench_sizes *s);
int suite_rows(bench_report *r); /* fills r->rows; returns -1 on allocation failure */
int suite_ops(const bench_report *r, bench_opsel *ops); /* the (op, accuracy) pairs selected */
/* backend b runs here and --backend (when given) names it: the suites of fixed shapes */
int suite_backend_picked(const bench_config *c, qb_backend b);
/* bench/args.c: the command line into c: 0, EXIT_BENCH_USAGE (the message printed), or one of
 * these for --help and --version (nothing printed) */
enum { BENCH_ARGS_HELP = -1, BENCH_ARGS_VERSION = -2 };
int bench_parse_args(int argc, char **argv, bench_config *c);
const char *bench_ops_list(void); /* "slerp, nlerp, ...": the operations --op takes */
const char *level_name(bench_level l);
bench_level level_of(const bench_machine *m, size_t bytes);

/* data.c */
void data_fill(qbt_buffers *b, uint64_t seed, int cls, int extrap);
size_t data_bytes_needed(const qbt_op *op, size_t n);
/* max |out - ref| per component (rotate: / |p|) and max ulp distance over all outputs;
 * elements where the op accepts either answer (slerp/nlerp with |dot| < 1e-6, q vs -q for
 * sign-free ops) are compared with the nearer answer or skipped (*skipped counts them) */
float *data_weights(const qbt_buffers *b); /* qb_aligned_free it */
void data_diff(const qbt_buffers *b, float *const *ref, const float *weights, double *max_err, uint32_t *max_ulp,
               long long *skipped);
void data_transpose(const qbt_buffers *from, qbt_buffers *to);

/* timer.c */
double timer_now(void);
/* qsort's comparison of doubles, ascending */
int timer_cmp_double(const void *a, const void *b);
double timer_cpu(void);
void timer_pin(int threads);
void timer_pin_setup(bench_machine *m, char **argv);
typedef int (*timed_fn)(void *arg, size_t n); /* one call on the first n elements; non-zero on failure */
int timer_measure(timed_fn fn, void *arg, size_t n, double min_time, int repeat, int reduce, bench_row *row);
/* the floor of calls per sample (a sample may stay below it only when it would last over
 * TIMER_FLOOR_SAMPLE_S seconds) and the busy share of another core that makes a sample redone */
#define TIMER_CALLS_FLOOR 10
#define TIMER_FLOOR_SAMPLE_S 0.01
#define TIMER_BUSY_SHARE 0.10
void timer_notes(bench_report *r); /* the calibration's and busy samples' notes, after the rows */

/* cpustat.c: cumulative busy time per online core (user, nice, system, irq, softirq, steal) */
#define CPUSTAT_MAX 1024
typedef struct {
    double t;                           /* timer_now() when read */
    int n;                              /* highest core number + 1 */
    unsigned char present[CPUSTAT_MAX];
    unsigned long long busy[CPUSTAT_MAX]; /* clock ticks (sysconf(_SC_CLK_TCK) a second) */
} cpustat;
int cpustat_read(cpustat *s); /* 0, or -1 when /proc/stat cannot be read */
/* the largest share of the time between two readings that one core of `watch` (NULL: every
 * core) spent busy, its number in *which; -1 when no such core was in both readings */
double cpustat_busiest(const cpustat *a, const cpustat *b, const unsigned char *watch, int *which);

/* roof.c */
void roof_measure(bench_roof *roof, size_t bytes, double min_time);
double roof_gbps(const bench_roof *roof, int threads);

/* compare.c */
int compare_run(bench_report *r, size_t n_per_class); /* returns number of failed bounds */

/* reports */
void report_table(FILE *f, const bench_report *r);
void report_csv(FILE *f, const bench_report *r);
void report_json(FILE *f, const bench_report *r);
void report_compare_table(FILE *f, const bench_report *r);
void row_name(const bench_row *row, char *buf, size_t len);
const char *row_backend_name(const bench_row *row);
const char *acc_name(int acc);
/* plot.c: returns 0 on success */
int plot_write(const bench_report *r, const char *dir, FILE *msg);

/* progress.c */
void progress_start(int enabled, int total);
void progress_update(int index, const char *label, double est_left_s);
void progress_end(void);

/* timer.c: initialise OpenCL (PoCL's threads) before any pinning applies */
void timer_init_opencl_unpinned(void);

/* suite_skinning.c: --suite skinning (its own rows and report) */
int bench_skinning_suite(const bench_config *c);
/* The report's output (main.c): standard output without a path, else the path through a
 * temporary file beside it (tools/outfile.h); NULL with the message printed. Closing commits
 * it: 0, or EXIT_BENCH_OUTPUT with the message printed (nothing of it left behind). */
FILE *bench_out_open(const char *path, qb_outfile *of);
int bench_out_close(const char *path, qb_outfile *of);
/* the report writers' escaping, shared by every report: report_json.c, report_csv.c */
void bench_json_str(FILE *f, const char *s);
void bench_json_num(FILE *f, double v);
void bench_csv_field(FILE *f, const char *s);
/* isa_rates.c: --suite isa (instruction rates at each vector width) */
int bench_isa_suite(const bench_config *c);
/* The lane rates of this run (floats per ns, the mean over mul, add and FMA where the width
 * has it) at SSE, AVX2 and AVX-512 width, 0 where the CPU lacks one: the ceiling of a
 * narrower backend's speed over a wider one's on compute-bound kernels. */
void bench_lane_rates(double rate[3]);
/* the per-frame pipeline of a real character (bench/suite_asset.c) */
int bench_asset_suite(const bench_config *c);

/* ---- --ab A B (ab.c, ab_stats.c, report_ab.c) ---------------------------------------- */

#define AB_MAX_PAIRS 200
#define AB_MIN_PAIRS 6          /* the fewest pairs with a 95 % signed-rank interval */
#define AB_CONFIDENCE 0.95
#define AB_IDLE_SHARE 0.10      /* the idle check: every core under this busy share */
#define AB_IDLE_WINDOW_S 0.2    /* over one window this long */

typedef enum { AB_BUILD, AB_PREFIX, AB_BACKEND, AB_ACCURACY, AB_CHECK } ab_kind;

typedef struct {
    const char *spec;           /* as given */
    ab_kind kind;
    char binary[4096];
    char setting[2][64];        /* the child's extra option and value (settings), or "" */
    char libpath[8192];         /* LD_LIBRARY_PATH entries of an installed prefix, or "" */
    char version[128];          /* its --version line */
} ab_side;

typedef struct {
    char key[256];              /* what matches A's row with B's */
    char name[256];             /* shown: the row's name without the setting compared */
    char unit[32];              /* ns/elem, or the skinning suite's unit */
    int rate;                   /* the unit is a rate (higher is faster): compared as 1/value */
    double v[2][AB_MAX_PAIRS];  /* A's and B's value in each pair (as printed: the unit's) */
    unsigned char have[2][AB_MAX_PAIRS];
    int redone[2], busy_kept[2];
    /* ab_stats */
    int pairs;                  /* pairs with both values */
    double med[2];              /* A's and B's median over those pairs */
    double ratio;               /* median of the per-pair time_A / time_B */
    double hl;                  /* the Hodges-Lehmann estimate of it */
    double lo, hi, level;       /* the interval and its exact coverage (0: none) */
    int verdict;                /* 1 faster, -1 slower, 0 no difference, -2 too few pairs */
} ab_row;

typedef struct {
    ab_side side[2];
    bench_machine machine;
    char child_args[1024];      /* the options every child gets, for the header */
    char pinning[160];
    int pairs;
    double wait_s;              /* the idle check's longest wait (0: off) */
    int idle_met;               /* pairs started with every core idle */
    char idle_missed[400];      /* the pairs that started anyway */
    double idle_worst;          /* the busiest share seen when it was not met */
    ab_row *rows;
    int n_rows;
    char notes[12][480];
    int n_notes;
    double wall_s;
} ab_run;

int ab_main(const bench_config *c, int argc, char **argv); /* the exit status */
void ab_stats(ab_row *row);
const char *ab_verdict_name(int verdict);
void ab_note(ab_run *run, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void report_ab_table(FILE *f, const ab_run *run);
void report_ab_csv(FILE *f, const ab_run *run);
void report_ab_json(FILE *f, const ab_run *run);

#endif
