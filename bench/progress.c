/* Progress bar on standard error while a suite runs: the row being measured and the time
 * left. Only on a terminal (main decides); silent when piped. */
#include "bench.h"

#include <string.h>

static int g_on, g_total;

void progress_start(int enabled, int total)
{
    g_on = enabled, g_total = total > 0 ? total : 1;
}

void progress_update(int index, const char *label, double left_s)
{
    if (!g_on) return;
    char bar[31];
    int fill = (int)(30.0 * index / g_total);
    for (int i = 0; i < 30; i++) bar[i] = i < fill ? '#' : '.';
    bar[30] = 0;
    char left[32];
    if (left_s >= 0) snprintf(left, sizeof left, "%3.0f s left", left_s);
    else snprintf(left, sizeof left, "           ");
    fprintf(stderr, "\r\033[K[%s] %4d/%d %s  %.60s", bar, index, g_total, left, label);
    fflush(stderr);
}

void progress_end(void)
{
    if (!g_on) return;
    fprintf(stderr, "\r\033[K");
    fflush(stderr);
}
