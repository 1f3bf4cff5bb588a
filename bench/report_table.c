/* The table report (the default): the machine, the sizes and the roof first, then one block
 * per size, a summary that answers "how much faster, how close to the limit, do they agree",
 * and the compact accuracy comparison. Also the helpers every report shares. */
#include "bench.h"

#include <math.h>
#include <stdarg.h>
#include <string.h>

const char *acc_name(int acc) { return acc < 0 ? "-" : acc == QB_ACCURACY_FAST ? "fast" : "high"; }

const char *row_backend_name(const bench_row *row)
{
    static char buf[4][48];
    static int k;
    if (!row->peer) return qb_backend_name((qb_backend)row->backend);
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "peer:%s", row->peer->name);
    return buf[k];
}

/* Google Benchmark style: op[/accuracy]/backend/n:N/threads:T */
void row_name(const bench_row *row, char *buf, size_t len)
{
    char acc[16] = "";
    if (row->acc >= 0) snprintf(acc, sizeof acc, "/%s", acc_name(row->acc));
    snprintf(buf, len, "%s%s/%s/n:%zu/threads:%d", row->op->name, acc, row_backend_name(row), row->n, row->threads);
}

void report_note(bench_report *r, const char *fmt, ...)
{
    if (r->n_notes >= (int)(sizeof r->notes / sizeof r->notes[0])) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->notes[r->n_notes], sizeof r->notes[0], fmt, ap);
    va_end(ap);
    for (int i = 0; i < r->n_notes; i++)
        if (!strcmp(r->notes[i], r->notes[r->n_notes])) return;
    r->n_notes++;
}

static void human_bytes(double b, char *buf, size_t len)
{
    if (b >= 1e9) snprintf(buf, len, "%.2f GB", b / 1e9);
    else if (b >= 1e6) snprintf(buf, len, "%.1f MB", b / 1e6);
    else snprintf(buf, len, "%.1f KB", b / 1e3);
}

static void print_header(FILE *f, const bench_report *r)
{
    const bench_config *c = &r->cfg;
    if (c->compare_only) fprintf(f, "qbatch-bench --compare: seed %llu\n", (unsigned long long)c->seed);
    else
        fprintf(f, "qbatch-bench: suite %s, min-time %.3g s, repeat %d, seed %llu, arrays %d-byte aligned\n", c->suite,
                c->min_time, c->repeat, (unsigned long long)c->seed, c->align);
    machine_print(f, &r->machine);
    for (int i = 0; i < r->sizes.n_sizes; i++)
        fprintf(f, "%-9s n = %-10zu %-4s (%s)\n", i ? "" : "sizes", r->sizes.sizes[i], level_name(r->sizes.levels[i]),
                r->sizes.why[i]);
    if (r->roof.done) {
        char b[32];
        human_bytes((double)r->roof.bytes, b, sizeof b);
        fprintf(f, "roof      STREAM on %s, GB/s: copy %.1f, triad %.1f, copy with non-temporal stores %.1f (1 thread); "
                   "%.1f, %.1f, %.1f (%d threads)%s.\n          A row's roof is the best of the three at its thread count "
                   "(all cores: at least the one-thread figure); bytes as STREAM counts them (no write-allocate), like B/el.\n",
                b, r->roof.copy_gbps[0], r->roof.triad_gbps[0], r->roof.copy_nt_gbps[0], r->roof.copy_gbps[1],
                r->roof.triad_gbps[1], r->roof.copy_nt_gbps[1], r->roof.threads_all,
                r->roof.measured_twice ? "; best of a measurement before and one after the rows" : "");
    } else if (!c->compare_only) fprintf(f, "roof      not measured (--no-roof)\n");
}

static void fmt_err(char *buf, size_t len, const bench_row *row)
{
    if (!row->ref_checked) snprintf(buf, len, "%s", "(ref)");
    else if (row->max_ulp == 0) snprintf(buf, len, "%s", "identical");
    else if (row->max_ulp == UINT32_MAX || isinf(row->max_err)) snprintf(buf, len, "NaN mismatch");
    else snprintf(buf, len, "%.1e %6u ulp", row->max_err, row->max_ulp);
}

static void print_rows(FILE *f, const bench_report *r)
{
    size_t cur_n = (size_t)-1;
    const qbt_op *cur_op = NULL;
    int cur_acc = -2;
    for (int i = 0; i < r->n_rows; i++) {
        const bench_row *w = &r->rows[i];
        if (w->hidden || !w->done) continue;
        if (w->n != cur_n) {
            cur_n = w->n, cur_op = NULL;
            fprintf(f, "\n== n = %zu elements: %s for 52 B/elem (level of each row: column 'lvl') ==\n", w->n,
                    level_name(level_of(&r->machine, w->n * 52)));
            fprintf(f, "%-12s %-4s %-11s %3s %-4s %9s %19s %9s %8s %4s %7s %6s %-7s %s\n", "operation", "acc",
                    "backend", "thr", "lvl", "ns/elem", "(min .. max)", "Melem/s", "x scalar", "B/el", "GB/s",
                    "%roof", "bound", "max |err| vs scalar");
        }
        if (w->op != cur_op || w->acc != cur_acc) {
            if (cur_op) fprintf(f, "\n");
            cur_op = w->op, cur_acc = w->acc;
        }
        if (!w->ok) {
            fprintf(f, "%-12s %-4s %-11s %3d %-4s failed: %s\n", w->op->name, acc_name(w->acc), row_backend_name(w),
                    w->threads, level_name(w->level), w->error);
            continue;
        }
        double ns = w->med_s * 1e9 / (double)w->n, mn = w->min_s * 1e9 / (double)w->n, mx = w->max_s * 1e9 / (double)w->n;
        char range[40], sp[16], err[48], share[16];
        snprintf(range, sizeof range, "(%.3g .. %.3g)", mn, mx);
        if (w->speedup > 0) snprintf(sp, sizeof sp, "%.2fx", w->speedup);
        else snprintf(sp, sizeof sp, "-");
        if (w->roof_share > 0) snprintf(share, sizeof share, "%.0f%%", 100 * w->roof_share);
        else snprintf(share, sizeof share, "-");
        fmt_err(err, sizeof err, w);
        fprintf(f, "%-12s %-4s %-11s %3d %-4s %9.3f %19s %9.1f %8s %4zu %7.2f %6s %-7s %s\n", w->op->name,
                acc_name(w->acc), row_backend_name(w), w->threads, level_name(w->level), ns, range,
                (double)w->n / w->med_s * 1e-6, sp, w->op->bytes, w->gbps, share,
                w->bound == 1 ? "memory" : w->bound == 2 ? "compute" : "-", err);
        if (w->has_cl)
            fprintf(f, "%-12s   opencl: kernel %.3f ns/elem (profiling events), end-to-end %.3f ns/elem (host arrays), "
                       "program build %.3f s%s (once per context)\n", "", w->cl_kernel_s * 1e9 / (double)w->n,
                    w->cl_total_s * 1e9 / (double)w->n, w->cl_build_s, w->cl_cached ? " (from the kernel cache)" : "");
    }
}

/* best non-scalar qbatch backend per (op, accuracy) and size, one thread and all cores */
static void print_summary(FILE *f, const bench_report *r)
{
    fprintf(f, "\nSummary: speedup of the best SIMD/OpenCL backend over scalar (which backend), per size\n");
    for (int th = 0; th < 2; th++) {
        int any = 0;
        for (int i = 0; i < r->n_rows; i++) {
            const bench_row *w = &r->rows[i];
            if ((th ? w->threads > 1 : w->threads == 1) && w->done && w->ok && !w->peer) any = 1;
        }
        if (!any) continue;
        fprintf(f, "  %s\n  %-18s", th ? "all cores:" : "one thread:", "operation");
        for (int s = 0; s < r->sizes.n_sizes; s++) {
            char h[32];
            snprintf(h, sizeof h, "n=%zu", r->sizes.sizes[s]);
            fprintf(f, " %18s", h);
        }
        fprintf(f, "\n");
        const qbt_op *seen_op[64];
        int seen_acc[64], n_seen = 0;
        for (int i = 0; i < r->n_rows; i++) {
            const bench_row *w = &r->rows[i];
            int dup = 0;
            for (int k = 0; k < n_seen; k++) dup |= seen_op[k] == w->op && seen_acc[k] == w->acc;
            if (dup || n_seen >= 64) continue;
            seen_op[n_seen] = w->op, seen_acc[n_seen++] = w->acc;
            char label[40];
            snprintf(label, sizeof label, "%s%s%s", w->op->name, w->acc >= 0 ? " " : "", w->acc >= 0 ? acc_name(w->acc) : "");
            fprintf(f, "  %-18s", label);
            for (int s = 0; s < r->sizes.n_sizes; s++) {
                const bench_row *best = NULL;
                for (int j = 0; j < r->n_rows; j++) {
                    const bench_row *x = &r->rows[j];
                    if (x->op != w->op || x->acc != w->acc || x->n != r->sizes.sizes[s] || !x->done || !x->ok) continue;
                    if (x->peer || x->backend == QB_BACKEND_SCALAR || (th ? x->threads == 1 : x->threads != 1)) continue;
                    if (!best || x->speedup > best->speedup) best = x;
                }
                char cell[40];
                if (best && best->speedup > 0) {
                    char sh[16] = "";
                    if (best->level == LEVEL_DRAM && best->roof_share > 0) snprintf(sh, sizeof sh, " %.0f%%", 100 * best->roof_share);
                    snprintf(cell, sizeof cell, "%.1fx %s%s", best->speedup, row_backend_name(best), sh);
                } else snprintf(cell, sizeof cell, "-");
                fprintf(f, " %18s", cell);
            }
            fprintf(f, "\n");
        }
    }
    fprintf(f, "  (DRAM cells add the row's share of the STREAM roof.)\n");
}

void report_compare_table(FILE *f, const bench_report *r)
{
    if (!r->n_cmp) return;
    int fails = 0;
    for (int i = 0; i < r->n_cmp; i++) fails += !r->cmp[i].pass && !r->cmp[i].peer;
    long long per = 0;
    for (int i = 0; i < r->n_cmp; i++)
        if (r->cmp[i].elements > per) per = r->cmp[i].elements;
    fprintf(f, "\nAccuracy%s: every backend and peer on the same inputs of every input class, against a long-double "
               "oracle (%zu elements per class; HIGH also with t in [-1, 2]). ulp: max distance from the scalar backend.\n",
            r->cmp_compact ? " (compact: --compare for more elements)" : "", r->cfg.cmp_n);
    fprintf(f, "%-12s %-4s %-11s %10s %10s %10s %10s %10s %9s  %-22s %s\n", "operation", "acc", "backend", "max |err|",
            "mean |err|", "angle rad", "norm drift", "ulp vs sc", "bound", "worst class", "verdict");
    for (int i = 0; i < r->n_cmp; i++) {
        const bench_cmp *e = &r->cmp[i];
        char be[48], ulp[16], ang[16], nrm[16], wc[40];
        if (e->peer) snprintf(be, sizeof be, "peer:%s", e->peer->name);
        else snprintf(be, sizeof be, "%s", qb_backend_name((qb_backend)e->backend));
        if (e->max_ulp == UINT32_MAX) snprintf(ulp, sizeof ulp, "NaN");
        else snprintf(ulp, sizeof ulp, "%u", e->max_ulp);
        if (e->op->out_quat) snprintf(ang, sizeof ang, "%.2e", e->max_angle), snprintf(nrm, sizeof nrm, "%.2e", e->max_norm);
        else snprintf(ang, sizeof ang, "-"), snprintf(nrm, sizeof nrm, "-");
        snprintf(wc, sizeof wc, "%s%s", e->worst_class, e->worst_extrap ? " t[-1,2]" : "");
        const char *v = e->peer ? (e->pass ? "within (info)" : "exceeds (info)") : (e->pass ? "PASS" : "FAIL");
        fprintf(f, "%-12s %-4s %-11s %10.2e %10.2e %10s %10s %10s %9.1e  %-22s %s\n", e->op->name, acc_name(e->acc), be,
                e->max_abs, e->mean_abs, ang, nrm, ulp, e->bound, wc, v);
    }
    fprintf(f, "accuracy verdict: %s\n", fails ? "FAIL: some qbatch backend exceeds its documented bound (exit status 1)"
                                               : "all qbatch backends within their documented bounds");
    (void)per;
}

/*
 * The ISA floor: on compute-bound rows (one thread, in cache) a narrower backend's speed over
 * the widest one measured is at most the ratio of their lane rates (bench_lane_rates, this
 * run); each such ratio should reach 0.9 of it. Prints PASS, or the rows that miss.
 */
static void print_isa_check(FILE *f, const bench_report *r)
{
    static const int isa[3] = {QB_BACKEND_SSE41, QB_BACKEND_AVX2, QB_BACKEND_AVX512};
    int top = -1;
    for (int w = 0; w < 3; w++)
        if (r->lane_rate[w] > 0)
            for (int i = 0; i < r->n_rows; i++)
                if (r->rows[i].backend == isa[w] && r->rows[i].done && r->rows[i].ok) top = w;
    if (top < 1) return;
    int checked = 0, missed = 0;
    for (int i = 0; i < r->n_rows; i++) {
        const bench_row *x = &r->rows[i];
        int w = x->backend == isa[0] ? 0 : x->backend == isa[1] ? 1 : -1;
        if (w < 0 || w >= top || !x->done || !x->ok || x->threads != 1 || x->level == LEVEL_DRAM || r->lane_rate[w] <= 0)
            continue;
        for (int j = 0; j < r->n_rows; j++) {
            const bench_row *y = &r->rows[j];
            if (y->backend != isa[top] || y->op != x->op || y->acc != x->acc || y->n != x->n || y->threads != 1 || !y->done ||
                !y->ok)
                continue;
            double ratio = y->med_s / x->med_s, lane = r->lane_rate[w] / r->lane_rate[top];
            checked++;
            if (ratio < 0.9 * lane) {
                if (!missed++)
                    fprintf(f, "\nISA floor (speed over %s at least 0.9 x the lane-rate ratio of this run; one thread, "
                               "in cache): rows that miss it\n", qb_backend_name((qb_backend)isa[top]));
                fprintf(f, "  %-12s %-4s n=%-8zu %s/%s %.2f, lane ratio %.2f, floor %.2f\n", x->op->name,
                        x->acc >= 0 ? acc_name(x->acc) : "-", x->n, qb_backend_name((qb_backend)x->backend),
                        qb_backend_name((qb_backend)isa[top]), ratio, lane, 0.9 * lane);
            }
        }
    }
    if (checked && !missed)
        fprintf(f, "\nISA floor: PASS (%d rows, each at least 0.9 x its lane-rate ratio to %s, measured in this run)\n",
                checked, qb_backend_name((qb_backend)isa[top]));
    else if (checked)
        fprintf(f, "ISA floor: %d of %d rows miss it (lane rates, floats/ns: sse %.1f, avx2 %.1f, avx512 %.1f)\n", missed,
                checked, r->lane_rate[0], r->lane_rate[1], r->lane_rate[2]);
}

void report_table(FILE *f, const bench_report *r)
{
    print_header(f, r);
    if (r->n_rows) {
        print_rows(f, r);
        print_summary(f, r);
        print_isa_check(f, r);
    }
    report_compare_table(f, r);
    if (r->n_notes) fprintf(f, "\nNotes:\n");
    for (int i = 0; i < r->n_notes; i++) fprintf(f, "  - %s\n", r->notes[i]);
    if (r->wall_s > 0) fprintf(f, "\ntotal wall time %.1f s\n", r->wall_s);
}
