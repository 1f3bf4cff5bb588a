/* CSV: one header line, one line per timed row (or per compare entry with --compare). */
#include "bench.h"

#include <math.h>
#include <string.h>

static void num(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, ",%.6g", v);
    else fprintf(f, ",");
}

/* a CSV field, quoted (RFC 4180) where it holds a comma, a quote or a line break; bench.h */
void bench_csv_field(FILE *f, const char *s)
{
    if (!strpbrk(s, ",\"\r\n")) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"') fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

void report_csv(FILE *f, const bench_report *r)
{
    if (r->cfg.compare_only) {
        fprintf(f, "operation,accuracy,backend,max_abs_err,mean_abs_err,max_angle_rad,max_norm_drift,max_ulp_vs_scalar,"
                   "bound,worst_class,verdict,elements\n");
        for (int i = 0; i < r->n_cmp; i++) {
            const bench_cmp *e = &r->cmp[i];
            fprintf(f, "%s,%s,", e->op->name, acc_name(e->acc));
            if (e->peer) fprintf(f, "peer:%s", e->peer->name);
            else fprintf(f, "%s", qb_backend_name((qb_backend)e->backend));
            num(f, e->max_abs), num(f, e->mean_abs), num(f, e->op->out_quat ? e->max_angle : NAN);
            num(f, e->op->out_quat ? e->max_norm : NAN);
            fprintf(f, ",%u", e->max_ulp);
            num(f, e->bound);
            fprintf(f, ",%s%s,%s,%lld\n", e->worst_class, e->worst_extrap ? " t[-1;2]" : "",
                    e->peer ? (e->pass ? "within" : "exceeds") : (e->pass ? "pass" : "fail"), e->elements);
        }
        return;
    }
    fprintf(f, "name,operation,accuracy,backend,n,level,threads,ns_per_elem,min_ns_per_elem,max_ns_per_elem,"
               "melem_per_s,speedup_vs_scalar,bytes_per_elem,gb_per_s,roof_gb_per_s,roof_share,bound,"
               "max_abs_err_vs_scalar,max_ulp_vs_scalar,samples,calls_per_sample,samples_redone,busy_samples_kept,"
               "cpu_ns_per_elem,"
               "cl_kernel_ns_per_elem,cl_total_ns_per_elem,cl_build_s,error\n");
    for (int i = 0; i < r->n_rows; i++) {
        const bench_row *w = &r->rows[i];
        if (w->hidden || !w->done) continue;
        char name[160];
        row_name(w, name, sizeof name);
        double n = (double)w->n;
        fprintf(f, "%s,%s,%s,%s,%zu,%s,%d", name, w->op->name, acc_name(w->acc), row_backend_name(w), w->n,
                level_name(w->level), w->threads);
        if (!w->ok) {
            fprintf(f, ",,,,,,%zu,,,,,,,,,,,,,,,%s\n", w->op->bytes, w->error);
            continue;
        }
        num(f, w->med_s * 1e9 / n), num(f, w->min_s * 1e9 / n), num(f, w->max_s * 1e9 / n);
        num(f, n / w->med_s * 1e-6);
        num(f, w->speedup > 0 ? w->speedup : NAN);
        fprintf(f, ",%zu", w->op->bytes);
        num(f, w->gbps), num(f, roof_gbps(&r->roof, w->threads) > 0 ? roof_gbps(&r->roof, w->threads) : NAN);
        num(f, w->roof_share > 0 ? w->roof_share : NAN);
        fprintf(f, ",%s", w->bound == 1 ? "memory" : w->bound == 2 ? "compute" : "");
        if (w->ref_checked) num(f, w->max_err), fprintf(f, ",%u", w->max_ulp);
        else fprintf(f, ",,");
        fprintf(f, ",%d,%d,%d,%d", w->samples, w->calls_per_sample, w->samples_redone, w->busy_kept);
        num(f, w->cpu_s * 1e9 / n);
        if (w->has_cl) num(f, w->cl_kernel_s * 1e9 / n), num(f, w->cl_total_s * 1e9 / n), num(f, w->cl_build_s);
        else fprintf(f, ",,,");
        fprintf(f, ",\n");
    }
}
