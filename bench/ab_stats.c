/*
 * --ab's statistics per row: A's and B's medians over the pairs, the median of the per-pair
 * ratios time_A / time_B, and a 95 % interval of it from the pairs alone: the Hodges-Lehmann
 * interval of the log ratios (Walsh averages cut at the exact Wilcoxon signed-rank quantiles;
 * Hollander, Wolfe & Chicken, Nonparametric Statistical Methods, 3rd ed., section 3.2).
 * docs/bench.md, "A/B", says why this interval.
 */
#include "bench.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

const char *ab_verdict_name(int verdict)
{
    return verdict == 1 ? "faster" : verdict == -1 ? "slower" : verdict == 0 ? "no difference" : "too few pairs";
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, timer_cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/*
 * The lower cut of the interval: the largest k with P(T+ <= k - 1) <= (1 - confidence) / 2,
 * T+ the signed-rank statistic of n pairs under "no difference" (each rank's sign a fair coin;
 * its distribution counted exactly), so that [w_(k), w_(M+1-k)] of the M = n(n+1)/2 sorted
 * Walsh averages covers the centre with probability 1 - 2 P(T+ <= k - 1) (*level). 0 when even
 * k = 1 falls short (fewer than 6 pairs at 95 %).
 */
static int signed_rank_cut(int n, double confidence, double *level)
{
    int m = n * (n + 1) / 2;
    double *p = calloc((size_t)m + 1, sizeof *p);
    if (!p) return 0;
    p[0] = 1;
    for (int r = 1; r <= n; r++) /* add rank r with either sign: counts of each sum, halved */
        for (int s = r * (r + 1) / 2; s >= 0; s--) p[s] = 0.5 * (p[s] + (s >= r ? p[s - r] : 0));
    double tail = 0, alpha2 = (1 - confidence) / 2;
    int k = 0;
    for (int s = 0; s <= m; s++) {
        if (tail + p[s] > alpha2 + 1e-12) break;
        tail += p[s], k = s + 1;
    }
    *level = k ? 1 - 2 * tail : 0;
    free(p);
    return k;
}

void ab_stats(ab_row *row)
{
    double a[AB_MAX_PAIRS], b[AB_MAX_PAIRS], ratio[AB_MAX_PAIRS], d[AB_MAX_PAIRS];
    int n = 0;
    for (int i = 0; i < AB_MAX_PAIRS; i++) {
        if (!row->have[0][i] || !row->have[1][i]) continue;
        /* a rate (the skinning suite's frames per second) compares as its inverse, a time */
        double ta = row->rate ? 1 / row->v[0][i] : row->v[0][i], tb = row->rate ? 1 / row->v[1][i] : row->v[1][i];
        if (!(ta > 0) || !(tb > 0) || !isfinite(ta) || !isfinite(tb)) continue;
        a[n] = row->v[0][i], b[n] = row->v[1][i], ratio[n] = ta / tb, d[n] = log(ta / tb);
        n++;
    }
    row->pairs = n;
    row->med[0] = row->med[1] = row->ratio = row->hl = row->lo = row->hi = NAN;
    row->level = 0;
    row->verdict = -2;
    if (!n) return;
    row->med[0] = median(a, n), row->med[1] = median(b, n), row->ratio = median(ratio, n);
    /* Walsh averages (d_i + d_j) / 2, i <= j: their median is the Hodges-Lehmann estimate, their
     * order statistics the interval's ends */
    int m = n * (n + 1) / 2;
    double *w = malloc((size_t)m * sizeof *w);
    if (!w) return;
    int k = 0;
    for (int i = 0; i < n; i++)
        for (int j = i; j < n; j++) w[k++] = 0.5 * (d[i] + d[j]);
    row->hl = exp(median(w, m)); /* sorts w */
    int cut = signed_rank_cut(n, AB_CONFIDENCE, &row->level);
    if (cut) {
        row->lo = exp(w[cut - 1]), row->hi = exp(w[m - cut]);
        row->verdict = row->lo > 1 ? 1 : row->hi < 1 ? -1 : 0;
    }
    free(w);
}
