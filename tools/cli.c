/* The tools' command lines (tools/cli.h): each option checked as it is read, the first problem
 * reported in err as the tool prints it (without the tool's name). */
#include "cli.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fail(char *err, size_t n, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int fail(char *err, size_t n, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, n, fmt, ap);
    va_end(ap);
    return QB_CLI_ERROR;
}

/* the value after option a, or NULL at the end of the line */
#define ARG() (i + 1 < argc ? argv[++i] : NULL)
#define NEED(v) \
    if (!(v)) return fail(err, errlen, "%s needs a value (see --help)", a)

static int parse_interp(const char *v, qb_interp *out)
{
    if (!strcmp(v, "slerp")) *out = QB_INTERP_SLERP;
    else if (!strcmp(v, "nlerp")) *out = QB_INTERP_NLERP;
    else if (!strcmp(v, "spline")) *out = QB_INTERP_SPLINE;
    else return -1;
    return 0;
}

int qb_traj_parse_args(int argc, char *const *argv, qb_traj_args *o, char *err, size_t errlen)
{
    memset(o, 0, sizeof *o);
    o->backend = "auto", o->progress = -1, o->interp = QB_INTERP_SLERP;
    err[0] = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) return QB_CLI_HELP;
        else if (!strcmp(a, "--version")) return QB_CLI_VERSION;
        else if (!strcmp(a, "--at")) {
            NEED(v = ARG());
            o->at = v;
        } else if (!strcmp(a, "--rate")) {
            NEED(v = ARG());
            char *e;
            o->rate = strtod(v, &e);
            if (e == v || *e || !(o->rate > 0) || !isfinite(o->rate))
                return fail(err, errlen, "--rate %s: not a positive number of poses per second", v);
        } else if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
            NEED(v = ARG());
            o->out = v;
        } else if (!strcmp(a, "--interp")) {
            NEED(v = ARG());
            if (parse_interp(v, &o->interp)) return fail(err, errlen, "--interp %s: expected slerp, nlerp or spline", v);
        } else if (!strcmp(a, "--clamp")) o->clamp = 1;
        else if (!strcmp(a, "-q") || !strcmp(a, "--quiet")) o->quiet = 1;
        else if (!strcmp(a, "--backend")) {
            NEED(v = ARG());
            o->backend = v;
        } else if (!strcmp(a, "--progress")) o->progress = 1;
        else if (!strcmp(a, "--no-progress")) o->progress = 0;
        else if (a[0] == '-' && a[1]) return fail(err, errlen, "unknown option %s (see --help)", a);
        else if (!o->in) o->in = a;
        else return fail(err, errlen, "more than one input file (%s, %s)", o->in, a);
    }
    if (!o->in) return fail(err, errlen, "no input file (see --help)");
    if (!o->out) return fail(err, errlen, "no output file: give -o FILE (or -o - for standard output)");
    if (!o->at == !(o->rate > 0)) return fail(err, errlen, "give exactly one of --at FILE and --rate HZ");
    int be = qb_backend_from_name(o->backend);
    if (be < 0 || be == QB_BACKEND_OPENCL)
        return fail(err, errlen, "--backend %s: expected auto, scalar, sse41, avx2 or avx512", o->backend);
    return QB_CLI_RUN;
}

/* seconds separated by commas into a new array; -1 on a malformed list or no memory */
static int parse_times(const char *s, double **out, size_t *n)
{
    size_t cap = 1;
    for (const char *p = s; *p; p++) cap += *p == ',';
    double *t = malloc(cap * sizeof *t);
    if (!t) return -2;
    *n = 0;
    for (const char *p = s;;) {
        char *e;
        double v = strtod(p, &e);
        if (e == p || !isfinite(v) || (*e && *e != ',') || *n >= cap) {
            free(t);
            return -1;
        }
        t[(*n)++] = v;
        if (!*e) break;
        p = e + 1;
    }
    *out = t;
    return 0;
}

static int parse_num(const char *v, double *x)
{
    char *e;
    *x = strtod(v, &e);
    return e == v || *e || !isfinite(*x) ? -1 : 0;
}

void qb_anim_args_free(qb_anim_args *o)
{
    free(o->times);
    o->times = NULL, o->time_count = 0;
}

static int anim_parse(int argc, char *const *argv, qb_anim_args *o, char *err, size_t errlen)
{
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) return QB_CLI_HELP;
        else if (!strcmp(a, "--version")) return QB_CLI_VERSION;
        else if (!strcmp(a, "--clip")) {
            NEED(v = ARG());
            o->clip = v;
        } else if (!strcmp(a, "--times")) {
            NEED(v = ARG());
            qb_anim_args_free(o);
            int r = parse_times(v, &o->times, &o->time_count);
            if (r == -2) return fail(err, errlen, "out of memory");
            if (r) return fail(err, errlen, "--times %s: expected seconds separated by commas", v);
        } else if (!strcmp(a, "--fps")) {
            NEED(v = ARG());
            if (parse_num(v, &o->fps)) return fail(err, errlen, "%s %s: not a number", a, v);
            if (!(o->fps > 0) || o->fps > 1e6) return fail(err, errlen, "--fps %g: expected 0 < F <= 1e6", o->fps);
        } else if (!strcmp(a, "--time")) {
            NEED(v = ARG());
            if (parse_num(v, &o->time)) return fail(err, errlen, "%s %s: not a number", a, v);
            o->have_time = 1;
        } else if (!strcmp(a, "--interp")) {
            NEED(v = ARG());
            if (parse_interp(v, &o->interp)) return fail(err, errlen, "--interp %s: expected slerp, nlerp or spline", v);
        } else if (!strcmp(a, "--method")) {
            NEED(v = ARG());
            if (!strcmp(v, "lbs")) o->dqs = 0;
            else if (!strcmp(v, "dqs")) o->dqs = 1;
            else return fail(err, errlen, "--method %s: expected lbs or dqs", v);
        } else if (!strcmp(a, "--backend")) {
            NEED(v = ARG());
            o->backend = v;
        } else if (!strcmp(a, "--view")) {
            NEED(v = ARG());
            if (sscanf(v, "%f,%f", &o->yaw, &o->pitch) != 2 || !isfinite(o->yaw) || !isfinite(o->pitch))
                return fail(err, errlen, "--view %s: expected YAW,PITCH in degrees", v);
        } else if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
            NEED(v = ARG());
            o->out = v;
        } else if (!strcmp(a, "--progress")) o->progress = 1;
        else if (!strcmp(a, "--no-progress")) o->progress = 0;
        else if (a[0] == '-' && a[1]) return fail(err, errlen, "unknown option %s (see --help)", a);
        else if (!o->cmd) o->cmd = a;
        else if (!o->file) o->file = a;
        else return fail(err, errlen, "more than one input file (%s, %s)", o->file, a);
    }
    if (!o->cmd) return fail(err, errlen, "no command (info, sample, skin or render; see --help)");
    if (strcmp(o->cmd, "info") && strcmp(o->cmd, "sample") && strcmp(o->cmd, "skin") && strcmp(o->cmd, "render"))
        return fail(err, errlen, "unknown command %s (info, sample, skin or render; see --help)", o->cmd);
    if (!o->file) return fail(err, errlen, "%s: no input file (see --help)", o->cmd);
    return QB_CLI_RUN;
}

int qb_anim_parse_args(int argc, char *const *argv, qb_anim_args *o, char *err, size_t errlen)
{
    memset(o, 0, sizeof *o);
    o->backend = "auto", o->interp = QB_INTERP_SLERP, o->yaw = 30, o->pitch = 15, o->progress = -1;
    err[0] = 0;
    int r = anim_parse(argc, argv, o, err, errlen);
    if (r != QB_CLI_RUN) qb_anim_args_free(o);
    return r;
}
