/* --ab's reports: the table (default), CSV (one line a row) and JSON (the run, the rows with
 * every pair's values, the notes). Ratios are time_A / time_B: above 1, B is faster. */
#include "bench.h"

#include <math.h>
#include <string.h>

static const char *kind_name(ab_kind k)
{
    return k == AB_BUILD ? "build" : k == AB_PREFIX ? "prefix" : k == AB_BACKEND ? "backend" : k == AB_ACCURACY ? "accuracy"
                                                                                        : "check";
}

/* "BINARY [--backend avx2]" */
static void side_command(const ab_side *s, char *buf, size_t len)
{
    snprintf(buf, len, "%s%s%s%s%s", s->binary, s->setting[0][0] ? " " : "", s->setting[0], s->setting[0][0] ? " " : "",
             s->setting[1]);
}

static const char *interval_words(void)
{
    return "Hodges-Lehmann interval of the per-pair log ratios (Walsh averages cut at the exact Wilcoxon "
           "signed-rank quantiles)";
}

void report_ab_table(FILE *f, const ab_run *run)
{
    char cmd[2][4400];
    for (int s = 0; s < 2; s++) side_command(&run->side[s], cmd[s], sizeof cmd[s]);
    fprintf(f, "qbatch-bench --ab: A = %s, B = %s; %d pairs in ABBA order (A first in pairs 1, 3, 5, ...)\n",
            run->side[0].spec, run->side[1].spec, run->pairs);
    fprintf(f, "A         %s (%s)\n", cmd[0], run->side[0].version);
    fprintf(f, "B         %s (%s)\n", cmd[1], run->side[1].version);
    fprintf(f, "children  %s --format csv --no-roof --no-compare --no-progress\n", run->child_args);
    fprintf(f, "machine   %s, %d cores online, ISA: %s\n", run->machine.cpu_model, run->machine.cores_online,
            run->machine.isa);
    fprintf(f, "pinning   %s\n", run->pinning);
    if (run->wait_s > 0)
        fprintf(f, "idle      before each pair, every core under %.0f%% busy over %.1f s (/proc/stat), waiting up to "
                   "%.3g s: met before %d of %d pairs\n", 100 * AB_IDLE_SHARE, AB_IDLE_WINDOW_S, run->wait_s,
                run->idle_met, run->pairs);
    else fprintf(f, "idle      no idle check (--ab-wait 0)\n");
    fprintf(f, "date      %s on %s\n", run->machine.date, run->machine.host);
    fprintf(f, "ratio     time_A / time_B in each pair (> 1: B is faster), its median over the pairs, and the\n"
               "          %.0f%% %s\n", 100 * AB_CONFIDENCE, interval_words());
    int wname = 24;
    for (int i = 0; i < run->n_rows; i++)
        if ((int)strlen(run->rows[i].name) > wname) wname = (int)strlen(run->rows[i].name);
    fprintf(f, "\n%-*s %-18s %5s %11s %11s %9s %20s  %s\n", wname, "row", "unit", "pairs", "A median", "B median",
            "A/B", "95% interval", "verdict");
    double level_min = 1, level_max = 0;
    for (int i = 0; i < run->n_rows; i++) {
        const ab_row *r = &run->rows[i];
        char iv[48] = "-", ratio[24] = "-", a[24] = "-", b[24] = "-";
        if (r->pairs) {
            snprintf(a, sizeof a, "%.4g", r->med[0]), snprintf(b, sizeof b, "%.4g", r->med[1]);
            snprintf(ratio, sizeof ratio, "%.3f", r->ratio);
        }
        if (r->level > 0) {
            snprintf(iv, sizeof iv, "[%.3f, %.3f]", r->lo, r->hi);
            if (r->level < level_min) level_min = r->level;
            if (r->level > level_max) level_max = r->level;
        }
        fprintf(f, "%-*s %-18s %5d %11s %11s %9s %20s  %s\n", wname, r->name, r->unit, r->pairs, a, b, ratio, iv,
                ab_verdict_name(r->verdict));
    }
    fprintf(f, "\nNotes:\n");
    if (level_max > 0) {
        char cov[48];
        if (level_max > level_min) snprintf(cov, sizeof cov, "%.1f%% to %.1f%%", 100 * level_min, 100 * level_max);
        else snprintf(cov, sizeof cov, "%.1f%%", 100 * level_min);
        fprintf(f, "  - the intervals' exact coverage is %s (the signed-rank distribution is discrete: the nearest cut "
                   "at or above %.0f%%); 'faster' or 'slower' means the interval excludes 1\n", cov, 100 * AB_CONFIDENCE);
    }
    int rates = 0;
    for (int i = 0; i < run->n_rows; i++) rates |= run->rows[i].rate;
    if (rates) fprintf(f, "  - a rate (a unit per second) compares as its inverse: the ratio stays time_A / time_B\n");
    for (int i = 0; i < run->n_notes; i++) fprintf(f, "  - %s\n", run->notes[i]);
    fprintf(f, "\ntotal wall time %.1f s\n", run->wall_s);
}

static void csv_num(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, ",%.6g", v);
    else fprintf(f, ",");
}

void report_ab_csv(FILE *f, const ab_run *run)
{
    fprintf(f, "row,unit,pairs,a_median,b_median,ratio_a_over_b,ci_low,ci_high,ci_level,hodges_lehmann,verdict,"
               "a_samples_redone,b_samples_redone,a_busy_samples_kept,b_busy_samples_kept\n");
    for (int i = 0; i < run->n_rows; i++) {
        const ab_row *r = &run->rows[i];
        bench_csv_field(f, r->name);
        fputc(',', f);
        bench_csv_field(f, r->unit);
        fprintf(f, ",%d", r->pairs);
        csv_num(f, r->med[0]), csv_num(f, r->med[1]), csv_num(f, r->ratio);
        csv_num(f, r->level > 0 ? r->lo : NAN), csv_num(f, r->level > 0 ? r->hi : NAN);
        csv_num(f, r->level > 0 ? r->level : NAN), csv_num(f, r->hl);
        fprintf(f, ",%s,%d,%d,%d,%d\n", ab_verdict_name(r->verdict), r->redone[0], r->redone[1], r->busy_kept[0],
                r->busy_kept[1]);
    }
}

static void json_side(FILE *f, const ab_side *s)
{
    fprintf(f, "{\"spec\": "), bench_json_str(f, s->spec);
    fprintf(f, ", \"kind\": "), bench_json_str(f, kind_name(s->kind));
    fprintf(f, ", \"binary\": "), bench_json_str(f, s->binary);
    fprintf(f, ", \"setting\": ");
    if (s->setting[0][0]) fprintf(f, "["), bench_json_str(f, s->setting[0]), fprintf(f, ", "), bench_json_str(f, s->setting[1]), fprintf(f, "]");
    else fprintf(f, "[]");
    fprintf(f, ", \"ld_library_path\": "), bench_json_str(f, s->libpath);
    fprintf(f, ", \"version\": "), bench_json_str(f, s->version);
    fprintf(f, "}");
}

void report_ab_json(FILE *f, const ab_run *run)
{
    const bench_machine *m = &run->machine;
    fprintf(f, "{\n  \"context\": {\"date\": "), bench_json_str(f, m->date);
    fprintf(f, ", \"host_name\": "), bench_json_str(f, m->host);
    fprintf(f, ", \"num_cpus\": %d, \"qb_cpu_model\": ", m->cores_online), bench_json_str(f, m->cpu_model);
    fprintf(f, ", \"qb_isa\": "), bench_json_str(f, m->isa);
    fprintf(f, ", \"qb_pinning\": "), bench_json_str(f, run->pinning);
    fprintf(f, ", \"qb_child_args\": "), bench_json_str(f, run->child_args);
    fprintf(f, ",\n    \"idle_check\": {\"wait_s\": "), bench_json_num(f, run->wait_s);
    fprintf(f, ", \"threshold\": "), bench_json_num(f, AB_IDLE_SHARE);
    fprintf(f, ", \"window_s\": "), bench_json_num(f, AB_IDLE_WINDOW_S);
    fprintf(f, ", \"met_pairs\": %d, \"missed_pairs\": [%s]}},\n", run->idle_met, run->idle_missed);
    fprintf(f, "  \"a\": "), json_side(f, &run->side[0]);
    fprintf(f, ",\n  \"b\": "), json_side(f, &run->side[1]);
    fprintf(f, ",\n  \"pairs\": %d,\n  \"order\": \"ABBA\",\n  \"ratio\": \"time_A / time_B\",\n", run->pairs);
    fprintf(f, "  \"confidence\": "), bench_json_num(f, AB_CONFIDENCE);
    fprintf(f, ",\n  \"interval\": "), bench_json_str(f, interval_words());
    fprintf(f, ",\n  \"rows\": [");
    for (int i = 0; i < run->n_rows; i++) {
        const ab_row *r = &run->rows[i];
        fprintf(f, "%s\n    {\"name\": ", i ? "," : ""), bench_json_str(f, r->name);
        fprintf(f, ", \"unit\": "), bench_json_str(f, r->unit);
        fprintf(f, ", \"pairs\": %d, \"a_median\": ", r->pairs), bench_json_num(f, r->med[0]);
        fprintf(f, ", \"b_median\": "), bench_json_num(f, r->med[1]);
        fprintf(f, ", \"ratio\": "), bench_json_num(f, r->ratio);
        fprintf(f, ", \"ci_low\": "), bench_json_num(f, r->level > 0 ? r->lo : NAN);
        fprintf(f, ", \"ci_high\": "), bench_json_num(f, r->level > 0 ? r->hi : NAN);
        fprintf(f, ", \"ci_level\": "), bench_json_num(f, r->level > 0 ? r->level : NAN);
        fprintf(f, ", \"hodges_lehmann\": "), bench_json_num(f, r->hl);
        fprintf(f, ", \"verdict\": "), bench_json_str(f, ab_verdict_name(r->verdict));
        for (int s = 0; s < 2; s++) {
            fprintf(f, ",\n     \"%c_values\": [", s ? 'b' : 'a');
            for (int p = 0; p < run->pairs; p++) {
                if (p) fprintf(f, ", ");
                if (r->have[s][p]) bench_json_num(f, r->v[s][p]);
                else fprintf(f, "null");
            }
            fprintf(f, "]");
        }
        fprintf(f, ",\n     \"a_samples_redone\": %d, \"b_samples_redone\": %d, \"a_busy_samples_kept\": %d, "
                   "\"b_busy_samples_kept\": %d}", r->redone[0], r->redone[1], r->busy_kept[0], r->busy_kept[1]);
    }
    fprintf(f, "\n  ],\n  \"notes\": [");
    for (int i = 0; i < run->n_notes; i++) fprintf(f, "%s\n    ", i ? "," : ""), bench_json_str(f, run->notes[i]);
    fprintf(f, "\n  ],\n  \"wall_s\": "), bench_json_num(f, run->wall_s);
    fprintf(f, "\n}\n");
}
