/*
 * libFuzzer harness for qbatch-bench's command line (bench/args.c, bench_parse_args). The
 * input, split at NUL bytes, is the argument vector (at most 64 arguments, each in an
 * exact-size allocation); the parser must answer 0, usage (2), help or version, and a parsed
 * line must hold the invariants the benchmark relies on (tables within their sizes, values
 * in their ranges, --ab's two values from argv). The peers and the backends' reasons come
 * from small stand-ins here (the benchmark's own live with its timing code), so peer names
 * are all unknown to this parser. Run it with -close_fd_mask=2: the parser's usage messages
 * are not the harness's (libFuzzer still reports crashes).
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "bench/bench.h"

#define FUZZ_NAME "fuzz_bench_args"
#include "fuzz_util.h"

int bench_peers(const bench_peer **out)
{
    *out = NULL;
    return 0;
}
const char *bench_peer_names(void) { return ""; }
const char *backend_unavailable_reason(qb_backend b) { return qb_backend_available(b) ? NULL : "unavailable"; }

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t n)
{
    char *argv[FUZZ_MAX_ARGS + 1];
    int argc = fuzz_argv(data, n, argv);
    static bench_config c;
    int r = bench_parse_args(argc, argv, &c);
    CHECK(r == 0 || r == EXIT_BENCH_USAGE || r == BENCH_ARGS_HELP || r == BENCH_ARGS_VERSION);
    if (r == 0) {
        CHECK(c.n_ops >= 0 && c.n_ops <= BENCH_MAX_OPS * 2);
        for (int i = 0; i < c.n_ops; i++) CHECK(c.ops[i].op && !c.ops[i].op->test_only);
        CHECK(c.n_sizes >= 0 && c.n_sizes <= BENCH_MAX_SIZES);
        for (int i = 0; i < c.n_sizes; i++) CHECK(c.sizes[i] >= 1);
        CHECK(c.n_threads >= 0 && c.n_threads <= BENCH_MAX_THREADS);
        CHECK(c.n_backends >= 0 && c.n_backends <= QB_BACKEND_COUNT);
        CHECK(c.n_peers == 0);
        CHECK(c.min_time > 0 && c.min_time <= 60 && c.repeat >= 1 && c.repeat <= 1000);
        CHECK(suite_known(c.suite));
        CHECK(!c.ab[0] || (fuzz_is_arg(c.ab[0], argv, argc) && fuzz_is_arg(c.ab[1], argv, argc)));
        CHECK(!c.out_path || fuzz_is_arg(c.out_path, argv, argc));
        CHECK(c.align == 4 || c.align == 8 || c.align == 16 || c.align == 32 || c.align == 64);
    }
    fuzz_argv_free(argv, argc);
    return 0;
}
