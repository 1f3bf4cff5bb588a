/*
 * Output files that never lie and never destroy (qbatch-traj): a regular
 * file, or a path that does not exist yet, is written through a temporary file in the same
 * directory, flushed, fsync'ed and renamed over it (keeping an existing file's permissions),
 * so a failed write leaves the previous contents untouched; a symlink is resolved and its
 * target replaced; anything else (a device, a FIFO, "-" for standard output) is written
 * directly, every write checked. Messages name the path the user gave.
 */
#ifndef QBATCH_TOOLS_OUTFILE_H
#define QBATCH_TOOLS_OUTFILE_H

#include <stddef.h>
#include <stdio.h>

typedef struct {
    FILE *f;
    const char *path;  /* as the user gave it */
    char target[4096]; /* the file that gets replaced (symlinks resolved) */
    char tmp[4200];    /* its temporary sibling; "" when writing directly */
    int direct;
    int keep_mode;     /* an existing regular file: its permissions are kept */
    unsigned mode;
} qb_outfile;

/* 0, or -1 with a message ("PATH: reason") in err. */
int qb_outfile_open(qb_outfile *o, const char *path, char *err, size_t len);
/* Flushes, checks every write, syncs and renames into place; 0, or -1 with a message, the
 * temporary file removed and the previous contents of the output untouched. */
int qb_outfile_commit(qb_outfile *o, char *err, size_t len);
/* Gives up: the temporary file removed (safe from a signal handler's exit path too). */
void qb_outfile_abort(qb_outfile *o);

#endif /* QBATCH_TOOLS_OUTFILE_H */
