/* Output files that never lie and never destroy (outfile.h). */
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "outfile.h"

/* target = path with its symlinks followed (a dangling link names the file it would create) */
static int resolve(const char *path, char *target, size_t len)
{
    char cur[4096], link[4096];
    if (snprintf(cur, sizeof cur, "%s", path) >= (int)sizeof cur) return errno = ENAMETOOLONG, -1;
    for (int hops = 0; hops < 40; hops++) {
        struct stat st;
        if (lstat(cur, &st) != 0 || !S_ISLNK(st.st_mode)) {
            if (snprintf(target, len, "%s", cur) >= (int)len) return errno = ENAMETOOLONG, -1;
            return 0;
        }
        ssize_t n = readlink(cur, link, sizeof link - 1);
        if (n < 0) return -1;
        link[n] = 0;
        if (link[0] == '/') {
            memcpy(cur, link, (size_t)n + 1);
        } else { /* relative to the link's own directory */
            char *slash = strrchr(cur, '/');
            size_t dir = slash ? (size_t)(slash - cur) + 1 : 0;
            if (dir + (size_t)n + 1 > sizeof cur) return errno = ENAMETOOLONG, -1;
            memmove(cur + dir, link, (size_t)n + 1);
        }
    }
    return errno = ELOOP, -1;
}

int qb_outfile_open(qb_outfile *o, const char *path, char *err, size_t len)
{
    memset(o, 0, sizeof *o);
    o->path = path;
    if (!strcmp(path, "-")) {
        o->f = stdout, o->direct = 1;
        return 0;
    }
    if (resolve(path, o->target, sizeof o->target) != 0) {
        snprintf(err, len, "%s: %s", path, strerror(errno));
        return -1;
    }
    struct stat st;
    int exists = stat(o->target, &st) == 0;
    if (exists && !S_ISREG(st.st_mode)) { /* a device, a FIFO: written in place */
        if (S_ISDIR(st.st_mode)) {
            snprintf(err, len, "%s: is a directory", path);
            return -1;
        }
        o->f = fopen(o->target, "wb");
        if (!o->f) {
            snprintf(err, len, "%s: %s", path, strerror(errno));
            return -1;
        }
        o->direct = 1;
        return 0;
    }
    o->keep_mode = exists, o->mode = exists ? (unsigned)(st.st_mode & 07777) : 0;
    snprintf(o->tmp, sizeof o->tmp, "%s.tmp.%ld", o->target, (long)getpid());
    int fd = open(o->tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 || !(o->f = fdopen(fd, "wb"))) {
        int e = errno;
        if (fd >= 0) close(fd), unlink(o->tmp);
        o->tmp[0] = 0;
        snprintf(err, len, "%s: %s", path, strerror(e));
        return -1;
    }
    return 0;
}

int qb_outfile_commit(qb_outfile *o, char *err, size_t len)
{
    const char *shown = o->f == stdout ? "standard output" : o->path;
    errno = 0; /* a stream error from an earlier write has no errno left: "write error" */
    int bad = fflush(o->f) != 0 || ferror(o->f);
    int e = errno;
    if (!bad && !o->direct && fsync(fileno(o->f)) != 0) bad = 1, e = errno;
    if (!bad && o->keep_mode && fchmod(fileno(o->f), o->mode) != 0) bad = 1, e = errno;
    if (o->f != stdout && fclose(o->f) != 0 && !bad) bad = 1, e = errno;
    o->f = NULL;
    if (!bad && o->tmp[0] && rename(o->tmp, o->target) != 0) bad = 1, e = errno;
    if (bad) {
        snprintf(err, len, "%s: %s", shown, e ? strerror(e) : "write error");
        qb_outfile_abort(o);
        return -1;
    }
    o->tmp[0] = 0;
    return 0;
}

void qb_outfile_abort(qb_outfile *o)
{
    if (o->tmp[0]) unlink(o->tmp), o->tmp[0] = 0;
}
