/*
 * JSON in Google Benchmark's schema, so that its tools/compare.py reads it: "context" (the
 * machine) and "benchmarks" (one entry per row: name, run_name, run_type, iterations,
 * real_time and cpu_time per iteration, time_unit, items_per_second, bytes_per_second, plus
 * qbatch's own fields prefixed qb_). One iteration is one call over n elements; real_time is
 * the median sample. Extra top-level keys (qbatch_roof, qbatch_compare) are ignored by
 * Google Benchmark's tools.
 */
#include "bench.h"

#include <math.h>
#include <string.h>

/* a JSON string (quoted, escaped) and number (null where not finite); bench.h */
void bench_json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') fprintf(f, "\\%c", c);
        else if (c < 0x20) fprintf(f, "\\u%04x", c);
        else fputc(c, f);
    }
    fputc('"', f);
}

void bench_json_num(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, "%.9g", v);
    else fprintf(f, "null");
}

static void kv_s(FILE *f, const char *k, const char *v, int comma)
{
    fprintf(f, "      ");
    bench_json_str(f, k);
    fprintf(f, ": ");
    bench_json_str(f, v);
    fprintf(f, comma ? ",\n" : "\n");
}

static void kv_i(FILE *f, const char *k, long long v, int comma)
{
    fprintf(f, "      ");
    bench_json_str(f, k);
    fprintf(f, ": %lld%s", v, comma ? ",\n" : "\n");
}

static void kv_n(FILE *f, const char *k, double v, int comma)
{
    fprintf(f, "      ");
    bench_json_str(f, k);
    fprintf(f, ": ");
    bench_json_num(f, v);
    fprintf(f, comma ? ",\n" : "\n");
}

/* One entry of "benchmarks": t is its time a call (a sample's, an aggregate's or the median);
 * rep the repetition index, or -1 for the aggregate named agg (cv is a ratio, not a time) */
static void row_entry(FILE *f, const bench_report *r, const bench_row *w, const char *name, int family, int reps,
                      int rep, const char *agg, double t)
{
    double n = (double)w->n;
    int is_cv = agg && !strcmp(agg, "cv");
    char full[200];
    snprintf(full, sizeof full, "%s%s%s", name, agg ? "_" : "", agg ? agg : "");
    kv_s(f, "name", full, 1);
    kv_i(f, "family_index", family, 1);
    kv_i(f, "per_family_instance_index", 0, 1);
    kv_s(f, "run_name", name, 1);
    kv_s(f, "run_type", agg ? "aggregate" : "iteration", 1);
    kv_i(f, "repetitions", reps, 1);
    if (!agg) kv_i(f, "repetition_index", rep, 1);
    kv_i(f, "threads", w->threads, 1);
    if (agg) kv_s(f, "aggregate_name", agg, 1), kv_s(f, "aggregate_unit", is_cv ? "percentage" : "time", 1);
    kv_i(f, "iterations", agg ? reps : (reps > 1 ? w->calls_per_sample : w->iterations), 1);
    /* cpu_time: the process CPU time of the median sample, scaled like the wall time */
    double cpu = w->med_s > 0 ? t * w->cpu_s / w->med_s : 0;
    kv_n(f, "real_time", is_cv ? t : t * 1e9, 1);
    kv_n(f, "cpu_time", is_cv ? t : cpu * 1e9, 1);
    kv_s(f, "time_unit", "ns", 1);
    if (!is_cv) {
        kv_n(f, "items_per_second", n / t, 1);
        kv_n(f, "bytes_per_second", n * (double)w->op->bytes / t, 1);
    }
    kv_s(f, "qb_operation", w->op->name, 1);
    kv_s(f, "qb_accuracy", acc_name(w->acc), 1);
    kv_s(f, "qb_backend", row_backend_name(w), 1);
    kv_i(f, "qb_n", (long long)w->n, 1);
    kv_s(f, "qb_level", level_name(w->level), 1);
    kv_n(f, "qb_ns_per_elem", w->med_s * 1e9 / n, 1);
    kv_n(f, "qb_min_ns_per_elem", w->min_s * 1e9 / n, 1);
    kv_n(f, "qb_max_ns_per_elem", w->max_s * 1e9 / n, 1);
    kv_i(f, "qb_samples", w->samples, 1);
    kv_i(f, "qb_calls_per_sample", w->calls_per_sample, 1);
    kv_i(f, "qb_samples_redone", w->samples_redone, 1);
    kv_i(f, "qb_busy_samples_kept", w->busy_kept, 1);
    kv_n(f, "qb_speedup_vs_scalar", w->speedup > 0 ? w->speedup : NAN, 1);
    kv_i(f, "qb_bytes_per_elem", (long long)w->op->bytes, 1);
    kv_n(f, "qb_gb_per_s", w->gbps, 1);
    kv_n(f, "qb_roof_gb_per_s", roof_gbps(&r->roof, w->threads) > 0 ? roof_gbps(&r->roof, w->threads) : NAN, 1);
    kv_n(f, "qb_roof_share", w->roof_share > 0 ? w->roof_share : NAN, 1);
    kv_s(f, "qb_bound", w->bound == 1 ? "memory" : w->bound == 2 ? "compute" : "", 1);
    if (w->has_cl) {
        kv_n(f, "qb_cl_kernel_time", w->cl_kernel_s * 1e9, 1);
        kv_n(f, "qb_cl_total_time", w->cl_total_s * 1e9, 1);
        kv_n(f, "qb_cl_build_seconds", w->cl_build_s, 1);
    }
    kv_n(f, "qb_max_abs_err_vs_scalar", w->ref_checked ? w->max_err : NAN, 1);
    kv_n(f, "qb_max_ulp_vs_scalar", w->ref_checked ? (double)w->max_ulp : NAN, 0);
}

void report_json(FILE *f, const bench_report *r)
{
    const bench_machine *m = &r->machine;
    fprintf(f, "{\n  \"context\": {\n");
    fprintf(f, "    \"date\": "), bench_json_str(f, m->date), fprintf(f, ",\n");
    fprintf(f, "    \"host_name\": "), bench_json_str(f, m->host), fprintf(f, ",\n");
    fprintf(f, "    \"executable\": \"qbatch-bench\",\n");
    fprintf(f, "    \"num_cpus\": %d,\n    \"mhz_per_cpu\": 0,\n    \"cpu_scaling_enabled\": false,\n", m->cores_online);
    fprintf(f, "    \"caches\": [\n");
    fprintf(f, "      {\"type\": \"Data\", \"level\": 1, \"size\": %ld, \"num_sharing\": 1},\n", m->l1d);
    fprintf(f, "      {\"type\": \"Unified\", \"level\": 2, \"size\": %ld, \"num_sharing\": 1},\n", m->l2);
    fprintf(f, "      {\"type\": \"Unified\", \"level\": 3, \"size\": %ld, \"num_sharing\": %d}\n    ],\n", m->l3, m->cores_online);
    fprintf(f, "    \"library_build_type\": "), bench_json_str(f, m->build_type), fprintf(f, ",\n");
    fprintf(f, "    \"qb_cpu_model\": "), bench_json_str(f, m->cpu_model), fprintf(f, ",\n");
    fprintf(f, "    \"qb_isa\": "), bench_json_str(f, m->isa), fprintf(f, ",\n");
    fprintf(f, "    \"qb_l3_effective\": %ld,\n", m->l3_effective);
    fprintf(f, "    \"qb_l3_note\": "), bench_json_str(f, m->l3_note), fprintf(f, ",\n");
    fprintf(f, "    \"qb_compiler\": "), bench_json_str(f, m->compiler), fprintf(f, ",\n");
    fprintf(f, "    \"qb_flags\": "), bench_json_str(f, m->flags), fprintf(f, ",\n");
    fprintf(f, "    \"qb_library\": "), bench_json_str(f, m->library), fprintf(f, ",\n");
    fprintf(f, "    \"qb_backends\": "), bench_json_str(f, m->backends_built), fprintf(f, ",\n");
    fprintf(f, "    \"qb_opencl\": "), bench_json_str(f, m->opencl), fprintf(f, ",\n");
    fprintf(f, "    \"qb_peers\": "), bench_json_str(f, m->peers), fprintf(f, ",\n");
    fprintf(f, "    \"qb_pinning\": "), bench_json_str(f, m->pinning), fprintf(f, ",\n");
    fprintf(f, "    \"qb_suite\": "), bench_json_str(f, r->cfg.suite), fprintf(f, ",\n");
    fprintf(f, "    \"qb_min_time\": "), bench_json_num(f, r->cfg.min_time), fprintf(f, ",\n");
    fprintf(f, "    \"qb_calls_per_sample_floor\": %d,\n", TIMER_CALLS_FLOOR);
    fprintf(f, "    \"qb_repeat\": %d,\n    \"qb_seed\": %llu,\n    \"qb_align\": %d\n  },\n", r->cfg.repeat,
            (unsigned long long)r->cfg.seed, r->cfg.align);

    fprintf(f, "  \"benchmarks\": [");
    int first = 1, family = 0;
    for (int i = 0; i < r->n_rows; i++) {
        const bench_row *w = &r->rows[i];
        if (w->hidden || !w->done || !w->ok) continue;
        char name[160];
        row_name(w, name, sizeof name);
        /* Google Benchmark's shape with --benchmark_repetitions: one iteration entry a sample,
         * then the mean, median, stddev and cv aggregates (what compare.py's U test reads);
         * else one entry a row, its median */
        int reps = r->cfg.gb_repetitions && w->samples > 1 ? (w->samples < 64 ? w->samples : 64) : 1;
        double mean = 0, var = 0;
        for (int k = 0; k < reps; k++) mean += w->sample_s[k] / reps;
        for (int k = 0; k < reps; k++) var += (w->sample_s[k] - mean) * (w->sample_s[k] - mean) / (reps > 1 ? reps - 1 : 1);
        static const char *const agg[4] = {"mean", "median", "stddev", "cv"};
        for (int e = 0; e < reps + (reps > 1 ? 4 : 0); e++) {
            int is_agg = e >= reps;
            double t = reps == 1 ? w->med_s : !is_agg ? w->sample_s[e] : e - reps == 0 ? mean : e - reps == 1 ? w->med_s
                                                              : e - reps == 2 ? sqrt(var) : sqrt(var) / mean;
            fprintf(f, "%s\n    {\n", first ? "" : ",");
            first = 0;
            row_entry(f, r, w, name, family, reps, is_agg ? -1 : e, is_agg ? agg[e - reps] : NULL, t);
            fprintf(f, "    }");
        }
        family++;
    }
    fprintf(f, "\n  ],\n  \"qbatch_roof\": {");
    if (r->roof.done) {
        fprintf(f, "\"bytes\": %zu, \"threads_all\": %d, \"copy_gb_per_s\": [", r->roof.bytes, r->roof.threads_all);
        bench_json_num(f, r->roof.copy_gbps[0]), fprintf(f, ", "), bench_json_num(f, r->roof.copy_gbps[1]);
        fprintf(f, "], \"triad_gb_per_s\": [");
        bench_json_num(f, r->roof.triad_gbps[0]), fprintf(f, ", "), bench_json_num(f, r->roof.triad_gbps[1]);
        fprintf(f, "], \"copy_nontemporal_gb_per_s\": [");
        bench_json_num(f, r->roof.copy_nt_gbps[0]), fprintf(f, ", "), bench_json_num(f, r->roof.copy_nt_gbps[1]);
        fprintf(f, "]");
    }
    fprintf(f, "},\n  \"qbatch_compare\": [");
    for (int i = 0; i < r->n_cmp; i++) {
        const bench_cmp *e = &r->cmp[i];
        char be[48];
        if (e->peer) snprintf(be, sizeof be, "peer:%s", e->peer->name);
        else snprintf(be, sizeof be, "%s", qb_backend_name((qb_backend)e->backend));
        fprintf(f, "%s\n    {\"operation\": ", i ? "," : "");
        bench_json_str(f, e->op->name), fprintf(f, ", \"accuracy\": "), bench_json_str(f, acc_name(e->acc));
        fprintf(f, ", \"backend\": "), bench_json_str(f, be);
        fprintf(f, ", \"max_abs_err\": "), bench_json_num(f, e->max_abs);
        fprintf(f, ", \"mean_abs_err\": "), bench_json_num(f, e->mean_abs);
        fprintf(f, ", \"max_angle_rad\": "), bench_json_num(f, e->op->out_quat ? e->max_angle : NAN);
        fprintf(f, ", \"max_norm_drift\": "), bench_json_num(f, e->op->out_quat ? e->max_norm : NAN);
        fprintf(f, ", \"max_ulp_vs_scalar\": %u, \"bound\": ", e->max_ulp), bench_json_num(f, e->bound);
        fprintf(f, ", \"worst_class\": "), bench_json_str(f, e->worst_class);
        fprintf(f, ", \"pass\": %s, \"informational\": %s, \"elements\": %lld}", e->pass ? "true" : "false",
                e->peer ? "true" : "false", e->elements);
    }
    fprintf(f, "\n  ]\n}\n");
}
