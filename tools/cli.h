/*
 * The command lines of qbatch-traj and qbatch-anim, parsed without side effects (no output, no
 * exit), so that the tools and the fuzz harness (tests/fuzz/fuzz_cli.c) share them.
 */
#ifndef QBATCH_TOOLS_CLI_H
#define QBATCH_TOOLS_CLI_H

#include <stddef.h>

#include "qbatch/qbatch_anim.h"

/* what a parse found: options to run, --help, --version, or an error (message in err) */
enum { QB_CLI_RUN = 0, QB_CLI_HELP = 1, QB_CLI_VERSION = 2, QB_CLI_ERROR = -1 };

typedef struct {
    const char *in, *at, *out, *backend; /* backend: a CPU backend's name, checked */
    double rate;                         /* > 0 unless at is given */
    int clamp, quiet, progress;          /* progress: -1 unless --progress or --no-progress */
    qb_interp interp;
} qb_traj_args;

int qb_traj_parse_args(int argc, char *const *argv, qb_traj_args *o, char *err, size_t errlen);

typedef struct {
    const char *cmd, *file, *out, *clip, *backend; /* cmd: info, sample, skin or render */
    double *times; /* --times, owned: qb_anim_args_free */
    size_t time_count;
    double fps, time;
    int have_time, progress; /* progress: -1 unless given */
    qb_interp interp;
    int dqs;
    float yaw, pitch;
} qb_anim_args;

int qb_anim_parse_args(int argc, char *const *argv, qb_anim_args *o, char *err, size_t errlen);
void qb_anim_args_free(qb_anim_args *o);

#endif /* QBATCH_TOOLS_CLI_H */
