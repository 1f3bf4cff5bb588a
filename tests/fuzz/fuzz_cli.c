/*
 * libFuzzer harness for the tools' command lines (tools/cli.c: qbatch-traj's and qbatch-anim's
 * parsers). The input, split at NUL bytes, is the argument vector (argv[0] first, at most 64
 * arguments, each in an exact-size allocation so ASan sees any read past it). Each parser must
 * return one of its four answers; an error must leave a message, a parsed line options that
 * hold their invariants, and nothing may be leaked. A broken invariant aborts.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tools/cli.h"

#define FUZZ_NAME "fuzz_cli"
#include "fuzz_util.h"

static void check_traj(int argc, char *const *argv)
{
    qb_traj_args o;
    char err[256];
    int r = qb_traj_parse_args(argc, argv, &o, err, sizeof err);
    CHECK(r == QB_CLI_RUN || r == QB_CLI_HELP || r == QB_CLI_VERSION || r == QB_CLI_ERROR);
    if (r == QB_CLI_ERROR) CHECK(err[0] && strlen(err) < sizeof err);
    if (r != QB_CLI_RUN) return;
    CHECK(o.in && fuzz_is_arg(o.in, argv, argc) && o.out && fuzz_is_arg(o.out, argv, argc));
    CHECK(!o.at != !(o.rate > 0));
    CHECK(!o.at || fuzz_is_arg(o.at, argv, argc));
    CHECK(o.at || isfinite(o.rate));
    int be = qb_backend_from_name(o.backend);
    CHECK(be >= 0 && be != QB_BACKEND_OPENCL);
    CHECK(o.progress >= -1 && o.progress <= 1);
}

static void check_anim(int argc, char *const *argv)
{
    qb_anim_args o;
    char err[256];
    int r = qb_anim_parse_args(argc, argv, &o, err, sizeof err);
    CHECK(r == QB_CLI_RUN || r == QB_CLI_HELP || r == QB_CLI_VERSION || r == QB_CLI_ERROR);
    if (r == QB_CLI_ERROR) CHECK(err[0] && strlen(err) < sizeof err);
    if (r != QB_CLI_RUN) {
        CHECK(o.times == NULL);
        return;
    }
    CHECK(o.cmd && (!strcmp(o.cmd, "info") || !strcmp(o.cmd, "sample") || !strcmp(o.cmd, "skin") ||
                    !strcmp(o.cmd, "render")));
    CHECK(o.file && fuzz_is_arg(o.file, argv, argc));
    CHECK(!o.times == !o.time_count);
    for (size_t i = 0; i < o.time_count; i++) CHECK(isfinite(o.times[i]));
    CHECK(o.fps == 0 || (o.fps > 0 && o.fps <= 1e6));
    CHECK(!o.have_time || isfinite(o.time));
    CHECK(isfinite(o.yaw) && isfinite(o.pitch));
    qb_anim_args_free(&o);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t n)
{
    char *argv[FUZZ_MAX_ARGS + 1];
    int argc = fuzz_argv(data, n, argv);
    check_traj(argc, argv);
    check_anim(argc, argv);
    fuzz_argv_free(argv, argc);
    return 0;
}
