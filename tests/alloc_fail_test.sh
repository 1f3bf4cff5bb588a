#!/bin/sh
# Allocation failure in the command-line tools (TAP): under tests/alloc_fail_shim.c, the k-th
# allocation of the tool's own code (QBT_ALLOC_FROM=exe) or of libqbatch's
# (QBT_ALLOC_FROM=libqbatch) fails, for k = 1, 2, ... until the run goes through. Each failed
# run must exit 2 with "out of memory" on standard error and leave the output file as it was
# (a file with earlier contents, kept intact); the run that goes through must exit 0 and write
# the same file as a run without the shim.
#
# usage: alloc_fail_test.sh SHIM QBATCH_TRAJ [QBATCH_ANIM ASSET]
set -u
shim=$1 traj=$2 anim=${3:-} asset=${4:-}
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
n=0 failed=0

# walk NAME FROM COMMAND...: COMMAND writes $tmp/out (its -o)
walk() {
    name=$1 from=$2
    shift 2
    rm -f "$tmp/out"
    "$@" >/dev/null 2>"$tmp/err.ref" || { echo "not ok $((n += 1)) - $name: fails without the shim"; failed=1; return; }
    mv "$tmp/out" "$tmp/ref"
    k=1 why=
    while [ "$k" -le 2000 ]; do
        printf 'earlier contents\n' >"$tmp/out"
        LD_PRELOAD=$shim QBT_ALLOC_FAIL=$k QBT_ALLOC_FROM=$from "$@" >/dev/null 2>"$tmp/err"
        rc=$?
        if grep -q "alloc_fail_shim: k=$k reached=0" "$tmp/err"; then
            [ "$rc" -eq 0 ] || why="k=$k: nothing failed but exit $rc"
            [ -z "$why" ] && ! cmp -s "$tmp/out" "$tmp/ref" && why="k=$k: the output differs from a run without the shim"
            break
        fi
        if ! grep -q "alloc_fail_shim: k=$k reached=1" "$tmp/err"; then why="k=$k: the shim did not run: $(head -c 300 "$tmp/err")"; break; fi
        if [ "$rc" -ne 2 ]; then why="k=$k: exit $rc, not 2: $(head -c 300 "$tmp/err")"; break; fi
        if ! grep -q "out of memory" "$tmp/err"; then why="k=$k: no 'out of memory' message: $(head -c 300 "$tmp/err")"; break; fi
        if [ "$(cat "$tmp/out")" != "earlier contents" ]; then why="k=$k: the earlier output was not kept"; break; fi
        k=$((k + 1))
    done
    n=$((n + 1))
    if [ -n "$why" ]; then
        echo "not ok $n - $name: $why"
        failed=1
    else
        echo "ok $n - $name: $((k - 1)) allocations, each failure exit 2, the output kept"
    fi
}

printf '# timestamp tx ty tz qx qy qz qw\n1.0 0 0 0 0 0 0 1\n2.0 1 0 0 0 0 0.6 0.8\n3.0 2 1 0 0.6 0 0 0.8\n4.0 3 1 1 0 0 0 1\n' >"$tmp/in.txt"
printf '1.5\n3.25\n2.0\n' >"$tmp/at.txt"
echo "1..6"
walk "qbatch-traj, its own allocations" exe "$traj" "$tmp/in.txt" --rate 20 -o "$tmp/out"
walk "qbatch-traj, libqbatch's allocations" libqbatch "$traj" "$tmp/in.txt" --rate 20 -o "$tmp/out"
walk "qbatch-traj --at --interp spline, its own allocations" exe "$traj" "$tmp/in.txt" --at "$tmp/at.txt" --interp spline -o "$tmp/out"
walk "qbatch-traj --at --interp spline, libqbatch's allocations" libqbatch "$traj" "$tmp/in.txt" --at "$tmp/at.txt" --interp spline -o "$tmp/out"
if [ -n "$anim" ] && [ -x "$anim" ] && [ -r "$asset" ]; then
    walk "qbatch-anim sample, its own allocations" exe "$anim" sample "$asset" --fps 10 -o "$tmp/out"
    walk "qbatch-anim sample, libqbatch's allocations" libqbatch "$anim" sample "$asset" --fps 10 -o "$tmp/out"
else
    echo "ok 5 # SKIP qbatch-anim or its test model not here"
    echo "ok 6 # SKIP qbatch-anim or its test model not here"
fi
exit $failed
