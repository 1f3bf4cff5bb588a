/* Clocks, warm-up, calibration, median of repeated samples; thread pinning. */
#include "bench.h"

#include <math.h>
#include <sched.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

double timer_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* process CPU time: all threads together (an all-cores row shows ~threads x real time) */
double timer_cpu(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static cpu_set_t g_full_mask;
static int g_have_mask, g_first_cpu = -1, g_pinned_one = 0;

/*
 * OpenMP reads OMP_PROC_BIND / OMP_PLACES when its runtime loads, before main: setting them
 * here is too late for this process, so when they are unset the program re-executes itself
 * once with OMP_PROC_BIND=close OMP_PLACES=cores (the user's own settings always win).
 * One-thread rows pin the calling thread to the first CPU it may run on.
 */
void timer_pin_setup(bench_machine *m, char **argv)
{
    if (!getenv("OMP_PROC_BIND") && !getenv("QBATCH_BENCH_REEXEC") && !getenv("QBATCH_BENCH_NO_PIN")) {
        setenv("OMP_PROC_BIND", "close", 1);
        if (!getenv("OMP_PLACES")) setenv("OMP_PLACES", "cores", 1);
        setenv("QBATCH_BENCH_REEXEC", "1", 1);
        execv("/proc/self/exe", argv);
        /* could not re-execute: go on unpinned for OpenMP */
    }
    if (sched_getaffinity(0, sizeof g_full_mask, &g_full_mask) == 0) {
        g_have_mask = 1;
        for (int c = 0; c < CPU_SETSIZE; c++)
            if (CPU_ISSET(c, &g_full_mask)) {
                g_first_cpu = c;
                break;
            }
    }
    if (getenv("QBATCH_BENCH_NO_PIN")) {
        g_have_mask = 0;
        snprintf(m->pinning, sizeof m->pinning, "off (QBATCH_BENCH_NO_PIN)");
        return;
    }
    const char *bind = getenv("OMP_PROC_BIND"), *places = getenv("OMP_PLACES");
    if (bind && strcmp(bind, "false") && strcmp(bind, "FALSE")) {
        /* OpenMP has already bound this (initial) thread to the first place: one-thread rows
         * run there; changing its mask here would only fight the runtime */
        g_have_mask = 0;
        snprintf(m->pinning, sizeof m->pinning, "OpenMP OMP_PROC_BIND=%s OMP_PLACES=%s: threads bound to places; "
                 "one-thread rows on the initial thread (cpu %d)", bind, places ? places : "(unset)", g_first_cpu);
    } else
        snprintf(m->pinning, sizeof m->pinning, "OpenMP threads unbound (OMP_PROC_BIND=%s); one-thread rows: cpu %d "
                 "(sched_setaffinity)", bind ? bind : "(unset)", g_first_cpu);
}

/*
 * With OMP_PROC_BIND set, libgomp binds the initial thread to one core when it loads, and
 * every thread created later inherits that mask: PoCL's worker threads (created when the
 * OpenCL platform is first probed) would all share the one core. So the OpenCL platform is
 * initialised here, first thing, from a thread briefly widened to every online CPU.
 */
void timer_init_opencl_unpinned(void)
{
    cpu_set_t bound, all;
    if (sched_getaffinity(0, sizeof bound, &bound) != 0) {
        (void)qb_opencl_device_count();
        return;
    }
    CPU_ZERO(&all);
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    for (long c = 0; c < n && c < CPU_SETSIZE; c++) CPU_SET((int)c, &all);
    int widened = sched_setaffinity(0, sizeof all, &all) == 0;
    (void)qb_opencl_device_count();
    if (widened) sched_setaffinity(0, sizeof bound, &bound);
}

void timer_pin(int threads)
{
    if (!g_have_mask || g_first_cpu < 0) return;
    if (threads == 1 && !g_pinned_one) {
        cpu_set_t one;
        CPU_ZERO(&one);
        CPU_SET(g_first_cpu, &one);
        if (sched_setaffinity(0, sizeof one, &one) == 0) g_pinned_one = 1;
    } else if (threads != 1 && g_pinned_one) {
        if (sched_setaffinity(0, sizeof g_full_mask, &g_full_mask) == 0) g_pinned_one = 0;
    }
}

int timer_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

#define MAX_SAMPLES 1000
#define WARM_PREFIX 262144
#define WARM_BATCH_S 20e-6 /* a timed warm-up batch lasts at least this: the clock's cost stays out */
#define BUSY_TRIES 3       /* tries a sample gets when another core is busy, the first included */

/*
 * The cores to watch while a row's samples run: every online core but the row's own. A
 * one-thread row owns the core it runs on (pinned, see timer_pin); a row on T threads the T
 * cores from there on, as OMP_PROC_BIND=close places them. Rows on every core, and OpenCL
 * rows (the device's threads may run anywhere), leave nothing to watch: 0.
 */
static int watch_set(const bench_row *row, const cpustat *now, unsigned char *watch)
{
    if (row->backend == QB_BACKEND_OPENCL) return 0;
    int cpu = sched_getcpu(), own = row->threads > 1 ? row->threads : 1, left = 0;
    memcpy(watch, now->present, CPUSTAT_MAX);
    for (int step = 0, c = cpu < 0 || cpu >= now->n ? 0 : cpu; own > 0 && step < now->n; step++, c = (c + 1) % now->n)
        if (now->present[c]) watch[c] = 0, own--;
    for (int c = 0; c < now->n; c++) left += watch[c];
    return left > 0;
}

/*
 * One row: warm-up (at least 10 ms of calls; a big row warms up on its first WARM_PREFIX
 * elements, so a DRAM row does not pay a whole extra call), then `repeat` samples of k calls
 * each, k chosen so that all samples together last at least min_time (fast rows: many calls
 * per sample; slow rows: one), and at least TIMER_CALLS_FLOOR unless that would make a sample
 * last over TIMER_FLOOR_SAMPLE_S. With `reduce` (quick and default suites), a row whose single
 * call is longer than min_time / repeat takes fewer samples, at least 3: about min_time in
 * all, so the suite stays within its time. A sample during which another core was over
 * TIMER_BUSY_SHARE busy (/proc/stat) is taken again, within bounds (see below).
 */
int timer_measure(timed_fn fn, void *arg, size_t n, double min_time, int repeat, int reduce, bench_row *row)
{
    size_t nw = n > WARM_PREFIX ? WARM_PREFIX : n;
    /* the call's time from the median of the last warm batches, not the last one alone: one
     * slow call (a descheduled moment on a shared machine) would otherwise set the whole row's
     * calls per sample; calls too short to time alone are timed in batches (doubled until a
     * batch lasts WARM_BATCH_S), so the clock's own cost does not count as theirs */
    enum { KEEP = 9 };
    double t0 = timer_now(), last[KEEP];
    long long batch = 1;
    int warm = 0;
    do {
        double a = timer_now();
        for (long long i = 0; i < batch; i++)
            if (fn(arg, nw)) return -1;
        double d = timer_now() - a;
        if (d < WARM_BATCH_S && batch < (1LL << 24)) {
            batch *= 2;
            continue;
        }
        last[warm % KEEP] = d / (double)batch;
        warm++;
    } while ((timer_now() - t0 < 0.01 || warm < 3) && warm < 1000000);
    int kept = warm < KEEP ? warm : KEEP;
    qsort(last, (size_t)kept, sizeof(double), timer_cmp_double);
    double t_call = last[kept / 2] * (double)n / (double)nw;
    if (t_call < 1e-9) t_call = 1e-9;
    int samples = repeat, have_first = 0;
    double first_wall = 0, first_cpu = 0;
    if (nw < n) { /* a prefix underestimates a DRAM call: time one whole call, the first sample */
        double c0 = timer_cpu(), a = timer_now();
        if (fn(arg, n)) return -1;
        first_wall = t_call = timer_now() - a, first_cpu = timer_cpu() - c0;
        have_first = 1;
    }
    if (reduce && t_call * repeat > min_time) {
        samples = (int)ceil(min_time / t_call);
        if (samples < 3) samples = 3;
        if (samples > repeat) samples = repeat;
    }
    if (samples > MAX_SAMPLES) samples = MAX_SAMPLES;
    double per_sample = min_time / samples;
    long long k = (long long)ceil(per_sample / t_call);
    /* the floor holds at any --min-time, but never stretches a slow row's sample beyond
     * TIMER_FLOOR_SAMPLE_S (the default suite keeps its length; timer_notes says which fall short) */
    long long k_floor = (long long)(TIMER_FLOOR_SAMPLE_S / t_call);
    if (k_floor > TIMER_CALLS_FLOOR) k_floor = TIMER_CALLS_FLOOR;
    if (k < k_floor) k = k_floor;
    if (k < 1) k = 1;
    double wall[MAX_SAMPLES], cpu[MAX_SAMPLES], sorted[MAX_SAMPLES];
    int s0 = 0;
    if (have_first && k == 1) wall[0] = first_wall, cpu[0] = first_cpu, s0 = 1;
    /* busy cores: a sample is tried up to BUSY_TRIES times, and a row redoes at most half its
     * samples; after a row that ran out of retries, one (a machine that stayed busy through
     * them will likely stay busy through this row's too), so the suite keeps about its length */
    static cpustat before, after;
    static unsigned char watch[CPUSTAT_MAX];
    static int busy_last;
    int watched = cpustat_read(&before) == 0 && watch_set(row, &before, watch);
    int budget = busy_last ? 1 : (samples + 1) / 2, redone = 0, busy_kept = 0;
    for (int s = s0; s < samples; s++) {
        for (int tries = 1;; tries++) {
            int have = watched && cpustat_read(&before) == 0;
            double c0 = timer_cpu(), w0 = timer_now();
            for (long long i = 0; i < k; i++)
                if (fn(arg, n)) return -1;
            double w1 = timer_now(), c1 = timer_cpu();
            wall[s] = (w1 - w0) / (double)k;
            cpu[s] = (c1 - c0) / (double)k;
            if (!have || cpustat_read(&after) || cpustat_busiest(&before, &after, watch, NULL) <= TIMER_BUSY_SHARE) break;
            if (tries >= BUSY_TRIES || redone >= budget) {
                busy_kept++;
                break;
            }
            redone++;
        }
    }
    memcpy(sorted, wall, sizeof(double) * (size_t)samples);
    qsort(sorted, (size_t)samples, sizeof(double), timer_cmp_double);
    double med = samples % 2 ? sorted[samples / 2] : 0.5 * (sorted[samples / 2 - 1] + sorted[samples / 2]);
    /* CPU time of the sample nearest the median */
    int best = 0;
    for (int s = 1; s < samples; s++)
        if (fabs(wall[s] - med) < fabs(wall[best] - med)) best = s;
    row->med_s = med, row->min_s = sorted[0], row->max_s = sorted[samples - 1];
    row->cpu_s = cpu[best];
    for (int s = 0; s < samples && s < 64; s++) row->sample_s[s] = wall[s];
    row->samples = samples, row->calls_per_sample = (int)(k > 2000000000LL ? 2000000000LL : k);
    row->iterations = k * samples;
    row->samples_redone = redone, row->busy_kept = busy_kept, row->busy_watched = watched;
    if (watched) busy_last = busy_kept > 0;
    return 0;
}

void timer_notes(bench_report *r)
{
    int rows_redone = 0, redone = 0, rows_kept = 0, kept = 0, unwatched = 0, short_rows = 0, fewest = 0;
    char fewest_name[160] = "";
    for (int i = 0; i < r->n_rows; i++) {
        const bench_row *w = &r->rows[i];
        if (!w->ok || w->hidden) continue;
        rows_redone += w->samples_redone > 0, redone += w->samples_redone;
        rows_kept += w->busy_kept > 0, kept += w->busy_kept;
        unwatched += !w->busy_watched;
        if (w->calls_per_sample < TIMER_CALLS_FLOOR) {
            if (!short_rows++ || w->calls_per_sample < fewest) {
                fewest = w->calls_per_sample;
                row_name(w, fewest_name, sizeof fewest_name);
            }
        }
    }
    if (redone)
        report_note(r, "%d samples of %d rows were taken again: another core was over %.0f%% busy while they ran "
                       "(/proc/stat; CSV and JSON: samples_redone)", redone, rows_redone, 100 * TIMER_BUSY_SHARE);
    if (kept)
        report_note(r, "%d rows kept %d samples taken while another core was busy: a sample is tried at most %d times "
                       "and a row takes at most half its samples again, one after a row that kept some (CSV and "
                       "JSON: busy_samples_kept)",
                    rows_kept, kept, BUSY_TRIES);
    if (unwatched)
        report_note(r, "%d rows were not checked for busy cores: they run on every core, are OpenCL rows (the "
                       "device's threads run anywhere), or /proc/stat could not be read", unwatched);
    if (short_rows)
        report_note(r, "%d rows take fewer than %d calls a sample (the fewest: %d, %s): their calls are too slow for "
                       "%d in a sample of --min-time / samples, and the floor stretches a sample to %.0f ms at most "
                       "(a larger --min-time gives them more calls)", short_rows, TIMER_CALLS_FLOOR, fewest,
                    fewest_name, TIMER_CALLS_FLOOR, TIMER_FLOOR_SAMPLE_S * 1e3);
}
