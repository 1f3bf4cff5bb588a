#!/bin/sh
# tests/lsan_retry.sh PROGRAM [ARGS...]: runs a test program, and once more where
# LeakSanitizer's own tracer failed at the program's exit (its "fatal error", seen under load
# with many threads just ended) rather than finding a leak: that failure is the tool's, not
# the program's. A leak report, or any other failure, stands. The output printed is that of
# the run that counts (test counts are read from it), with the first run's error lines noted.
set -u
o=$(mktemp) e=$(mktemp)
trap 'rm -f "$o" "$e"' EXIT
"$@" >"$o" 2>"$e"
rc=$?
if [ "$rc" -ne 0 ] && grep -q "LeakSanitizer has encountered a fatal error" "$e" &&
    ! grep -q "LeakSanitizer: detected memory leaks" "$e"; then
    sed 's/^/lsan_retry.sh: first run: /' "$e" | tail -n 5 >&2
    echo "lsan_retry.sh: LeakSanitizer's tracer failed at exit (its own error): running again" >&2
    "$@" >"$o" 2>"$e"
    rc=$?
fi
cat "$o"
cat "$e" >&2
exit "$rc"
