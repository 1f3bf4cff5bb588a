/* What the libFuzzer harnesses share: CHECK (abort with the harness's name, FUZZ_NAME, and the
 * failed condition) and, for the command-line harnesses, the input as an argument vector. */
#ifndef QBATCH_FUZZ_UTIL_H
#define QBATCH_FUZZ_UTIL_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CHECK(c)                                                                                 \
    do {                                                                                         \
        if (!(c)) {                                                                              \
            fprintf(stderr, "%s: %s:%d: check failed: %s\n", FUZZ_NAME, __FILE__, __LINE__, #c); \
            abort();                                                                             \
        }                                                                                        \
    } while (0)

#define FUZZ_MAX_ARGS 64

/* data split at NUL bytes into argv (at most FUZZ_MAX_ARGS arguments, each in an exact-size
 * allocation so ASan sees any read past it; argv[argc] = NULL); returns argc */
static inline int fuzz_argv(const uint8_t *data, size_t n, char **argv)
{
    int argc = 0;
    size_t b = 0;
    for (size_t i = 0; i <= n && argc < FUZZ_MAX_ARGS; i++)
        if (i == n || data[i] == 0) {
            argv[argc] = malloc(i - b + 1);
            CHECK(argv[argc]);
            memcpy(argv[argc], data + b, i - b);
            argv[argc][i - b] = 0;
            argc++, b = i + 1;
        }
    argv[argc] = NULL;
    return argc;
}

static inline void fuzz_argv_free(char **argv, int argc)
{
    for (int i = 0; i < argc; i++) free(argv[i]);
}

/* s points into one of the arguments (parsers keep pointers into argv, never copies) */
static inline int fuzz_is_arg(const char *s, char *const *argv, int argc)
{
    for (int i = 0; i < argc; i++)
        if (s >= argv[i] && s <= argv[i] + strlen(argv[i])) return 1;
    return 0;
}

#endif /* QBATCH_FUZZ_UTIL_H */
