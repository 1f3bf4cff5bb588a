#!/bin/sh
# Fuzzes one harness for longer than the meson tests do (tests/fuzz/meson.build), from its seed
# corpus, with new inputs kept in a scratch corpus: tests/fuzz/run.sh BUILDDIR HARNESS [SECONDS]
#   e.g. tests/fuzz/run.sh build-fz fuzz_tum 180
# (a clang build with -Db_sanitize=address,undefined; -Dc_args=-fsanitize=fuzzer-no-link adds
# coverage of libqbatch itself for fuzz_api). Crashes are written to BUILDDIR/tests/fuzz/.
set -eu
# a UBSan report is a failure, not a line in the log
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:abort_on_error=1:print_stacktrace=1}
build=$1 h=$2 secs=${3:-180}
src=$(cd "$(dirname "$0")" && pwd)
work=$build/tests/fuzz/$h-long
mkdir -p "$work"
exec "$build/tests/fuzz/$h" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
  -print_final_stats=1 -artifact_prefix="$build/tests/fuzz/$h-" "$work" "$src/corpus/$h"
