/* Per-core busy time from /proc/stat: whether another core was busy during a sample
 * (timer.c) or before an --ab pair (ab.c). */
#include "bench.h"

#include <string.h>
#include <unistd.h>

int cpustat_read(cpustat *s)
{
    FILE *f = fopen("/proc/stat", "r");
    if (!f) return -1;
    char line[512];
    s->n = 0;
    memset(s->present, 0, sizeof s->present);
    /* "cpuN user nice system idle iowait irq softirq steal ...": the cpu lines come first,
     * the aggregate "cpu" line before them */
    while (fgets(line, sizeof line, f) && !strncmp(line, "cpu", 3)) {
        int cpu;
        unsigned long long v[8] = {0};
        if (line[3] == ' ') continue;
        int got = sscanf(line + 3, "%d %llu %llu %llu %llu %llu %llu %llu %llu", &cpu, &v[0], &v[1], &v[2], &v[3],
                         &v[4], &v[5], &v[6], &v[7]);
        if (got < 5 || cpu < 0 || cpu >= CPUSTAT_MAX) continue;
        /* busy: everything but idle and iowait; steal counts, since a vCPU the host holds back
         * is one another guest keeps busy */
        s->busy[cpu] = v[0] + v[1] + v[2] + v[5] + v[6] + v[7];
        s->present[cpu] = 1;
        if (cpu + 1 > s->n) s->n = cpu + 1;
    }
    fclose(f);
    s->t = timer_now();
    return s->n > 0 ? 0 : -1;
}

double cpustat_busiest(const cpustat *a, const cpustat *b, const unsigned char *watch, int *which)
{
    static double hz;
    if (!hz) {
        long t = sysconf(_SC_CLK_TCK);
        hz = t > 0 ? (double)t : 100;
    }
    /* ticks are coarse (10 ms at 100 Hz): over a shorter window one busy tick reads as a share
     * above 1, which is what it is, a core seen busy while the window was open */
    double window = (b->t - a->t) * hz, worst = -1;
    if (window <= 0) window = 1e-9;
    int n = a->n < b->n ? a->n : b->n;
    for (int c = 0; c < n; c++) {
        if (!a->present[c] || !b->present[c] || (watch && !watch[c])) continue;
        double share = b->busy[c] > a->busy[c] ? (double)(b->busy[c] - a->busy[c]) / window : 0;
        if (share > worst) {
            worst = share;
            if (which) *which = c;
        }
    }
    return worst;
}
