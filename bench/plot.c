/* --plot DIR: per operation, throughput (Melem/s) against batch size on log axes, one line
 * per backend and thread count and the STREAM roof as a horizontal line per thread count.
 * Writes DIR/<op>.dat and DIR/<op>.gp always, and renders DIR/<op>.png and .svg when gnuplot
 * is installed (Debian's gnuplot-nox); otherwise `gnuplot DIR/<op>.gp` renders them later. */
#include "bench.h"
#include "outfile.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int have_gnuplot(void)
{
    const char *path = getenv("PATH");
    if (!path) return 0;
    char buf[4096];
    snprintf(buf, sizeof buf, "%s", path);
    for (char *d = strtok(buf, ":"); d; d = strtok(NULL, ":")) {
        char p[4200];
        snprintf(p, sizeof p, "%s/gnuplot", d);
        if (access(p, X_OK) == 0) return 1;
    }
    return 0;
}

typedef struct {
    char label[48];
    int backend;
    const bench_peer *peer;
    int threads;
} series;

int plot_write(const bench_report *r, const char *dir, FILE *msg)
{
    if (mkdir(dir, 0777) && errno != EEXIST) {
        fprintf(msg, "qbatch-bench: --plot %s: %s\n", dir, strerror(errno));
        return -1;
    }
    int gp = have_gnuplot(), written = 0;
    const qbt_op *done_op[64];
    int done_acc[64], n_done = 0;
    for (int i = 0; i < r->n_rows; i++) {
        const bench_row *w0 = &r->rows[i];
        int dup = 0;
        for (int k = 0; k < n_done; k++) dup |= done_op[k] == w0->op && done_acc[k] == w0->acc;
        if (dup || n_done >= 64) continue;
        done_op[n_done] = w0->op, done_acc[n_done++] = w0->acc;
        /* the series and the sizes of this (op, accuracy) */
        series s[32];
        int ns = 0;
        size_t sizes[BENCH_MAX_SIZES];
        int nz = 0;
        for (int j = 0; j < r->n_rows; j++) {
            const bench_row *w = &r->rows[j];
            if (w->op != w0->op || w->acc != w0->acc || w->hidden || !w->done || !w->ok) continue;
            int found = 0;
            for (int k = 0; k < ns; k++) found |= s[k].backend == w->backend && s[k].peer == w->peer && s[k].threads == w->threads;
            if (!found && ns < 32) {
                s[ns].backend = w->backend, s[ns].peer = w->peer, s[ns].threads = w->threads;
                snprintf(s[ns].label, sizeof s[ns].label, "%s, %d thr", row_backend_name(w), w->threads);
                ns++;
            }
            found = 0;
            for (int k = 0; k < nz; k++) found |= sizes[k] == w->n;
            if (!found && nz < BENCH_MAX_SIZES) sizes[nz++] = w->n;
        }
        if (!ns) continue;
        for (int a = 0; a < nz; a++) /* sort sizes */
            for (int b = a + 1; b < nz; b++)
                if (sizes[b] < sizes[a]) {
                    size_t t = sizes[a];
                    sizes[a] = sizes[b], sizes[b] = t;
                }
        char base[64], path[4200];
        snprintf(base, sizeof base, "%s%s%s", w0->op->name, w0->acc >= 0 ? "-" : "", w0->acc >= 0 ? acc_name(w0->acc) : "");
        snprintf(path, sizeof path, "%s/%s.dat", dir, base);
        qb_outfile of;
        char err[4400];
        if (qb_outfile_open(&of, path, err, sizeof err)) {
            fprintf(msg, "qbatch-bench: %s\n", err);
            return -1;
        }
        FILE *f = of.f;
        fprintf(f, "# %s: Melem/s per series; ? = not measured\n# n", base);
        for (int k = 0; k < ns; k++) fprintf(f, "\t\"%s\"", s[k].label);
        fprintf(f, "\n");
        for (int z = 0; z < nz; z++) {
            fprintf(f, "%zu", sizes[z]);
            for (int k = 0; k < ns; k++) {
                double v = -1;
                for (int j = 0; j < r->n_rows; j++) {
                    const bench_row *w = &r->rows[j];
                    if (w->op == w0->op && w->acc == w0->acc && w->n == sizes[z] && w->backend == s[k].backend &&
                        w->peer == s[k].peer && w->threads == s[k].threads && w->done && w->ok && !w->hidden)
                        v = (double)w->n / w->med_s * 1e-6;
                }
                if (v > 0) fprintf(f, "\t%.6g", v);
                else fprintf(f, "\t?");
            }
            fprintf(f, "\n");
        }
        if (qb_outfile_commit(&of, err, sizeof err)) {
            fprintf(msg, "qbatch-bench: %s\n", err);
            return -1;
        }
        snprintf(path, sizeof path, "%s/%s.gp", dir, base);
        if (qb_outfile_open(&of, path, err, sizeof err)) {
            fprintf(msg, "qbatch-bench: %s\n", err);
            return -1;
        }
        f = of.f;
        fprintf(f, "# gnuplot script written by qbatch-bench; run it from any directory: gnuplot %s.gp\n", base);
        fprintf(f, "cd '%s'\nset datafile missing '?'\nset logscale x 10\nset logscale y 10\n", dir);
        fprintf(f, "set xlabel 'batch size n (elements)'\nset ylabel 'throughput (Melem/s)'\n");
        fprintf(f, "set title '%s: throughput against batch size (%s)' noenhanced\n", base, r->machine.cpu_model);
        fprintf(f, "set key outside right top noenhanced\nset grid\nset xrange [%g:%g]\n", sizes[0] / 1.5, sizes[nz - 1] * 1.5);
        int thr_seen[2] = {0, 0};
        for (int k = 0; k < ns; k++) thr_seen[s[k].threads > 1] = s[k].threads;
        for (int t = 0; t < 2; t++) {
            if (!thr_seen[t] || !r->roof.done) continue;
            fprintf(f, "roof%d = %.6g\n", t, roof_gbps(&r->roof, thr_seen[t]) * 1e3 / (double)w0->op->bytes);
        }
        for (int out = 0; out < 2; out++) {
            if (out == 0) fprintf(f, "set terminal pngcairo size 1200,700 noenhanced\nset output '%s.png'\n", base);
            else fprintf(f, "set terminal svg size 1200,700 noenhanced\nset output '%s.svg'\n", base);
            fprintf(f, "plot ");
            for (int k = 0; k < ns; k++)
                fprintf(f, "%s'%s.dat' using 1:%d with linespoints lw 2 dt %d title '%s'", k ? ", \\\n     " : "", base,
                        k + 2, s[k].threads > 1 ? 2 : 1, s[k].label);
            for (int t = 0; t < 2; t++)
                if (thr_seen[t] && r->roof.done)
                    fprintf(f, ", \\\n     roof%d with lines lw 3 lc rgb '%s' title 'STREAM roof, %d thr (%zu B/elem)'", t,
                            t ? "#555555" : "#000000", thr_seen[t], w0->op->bytes);
            fprintf(f, "\n");
        }
        if (qb_outfile_commit(&of, err, sizeof err)) {
            fprintf(msg, "qbatch-bench: %s\n", err);
            return -1;
        }
        written++;
        if (gp) {
            char cmd[4400];
            snprintf(cmd, sizeof cmd, "gnuplot '%s' 2>&1", path);
            if (system(cmd) != 0) fprintf(msg, "qbatch-bench: gnuplot failed on %s\n", path);
        }
    }
    fprintf(msg, "plots: %d operation(s) in %s (%s)\n", written, dir,
            gp ? "PNG and SVG rendered with gnuplot" : "gnuplot not found: .dat and .gp written; run gnuplot on each .gp");
    return 0;
}
