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

/*
 * One row: warm-up (at least 10 ms of calls; a big row warms up on its first WARM_PREFIX
 * elements, so a DRAM row does not pay a whole extra call), then `repeat` samples of k calls
 * each, k chosen so that all samples together last at least min_time (fast rows: many calls
 * per sample; slow rows: one). With `reduce` (quick and default suites), a row whose single
 * call is longer than min_time / repeat takes fewer samples, at least 3, of one call each:
 * about min_time in all, so the suite stays within its time.
 */
int timer_measure(timed_fn fn, void *arg, size_t n, double min_time, int repeat, int reduce, bench_row *row)
{
    size_t nw = n > WARM_PREFIX ? WARM_PREFIX : n;
    /* the call's time from the median of the last warm calls, not the last one alone: one slow
     * call (a descheduled moment on a shared machine) would otherwise set the whole row's
     * calls per sample */
    enum { KEEP = 9 };
    double t0 = timer_now(), last[KEEP];
    int warm = 0;
    do {
        double a = timer_now();
        if (fn(arg, nw)) return -1;
        last[warm % KEEP] = timer_now() - a;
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
    if (k < 1) k = 1;
    double wall[MAX_SAMPLES], cpu[MAX_SAMPLES], sorted[MAX_SAMPLES];
    int s0 = 0;
    if (have_first && k == 1) wall[0] = first_wall, cpu[0] = first_cpu, s0 = 1;
    for (int s = s0; s < samples; s++) {
        double c0 = timer_cpu(), w0 = timer_now();
        for (long long i = 0; i < k; i++)
            if (fn(arg, n)) return -1;
        double w1 = timer_now(), c1 = timer_cpu();
        wall[s] = (w1 - w0) / (double)k;
        cpu[s] = (c1 - c0) / (double)k;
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
    return 0;
}
