#!/bin/sh
# qbatch as a meson subproject of a debug parent build (README, "Using qbatch from another
# build"): a parent project in a temporary folder takes this source tree (a symlink under
# subprojects/) through dependency('qbatch', fallback : ...), configures with
# --buildtype=debug and builds. Checks: no compiler warning, no test/bench/tool target of
# qbatch's, the kernels compiled at -O3 (the backend AUTO picks here only), and tests/slerp_time.c built there within 1.2x of the
# same program against this build's library (best of three runs of each, interleaved; compared
# only where this build is optimised and unsanitised). Exit 77 without meson or ninja.
#
#   subproject_test.sh SOURCE_ROOT REFERENCE_SLERP_TIME CC COMPARE(yes|no)
set -eu
src=$1 ref=$2 cc=$3 compare=$4
for tool in meson ninja; do
    command -v $tool >/dev/null 2>&1 || { echo "$tool not found: skipped"; exit 77; }
done
tmp=$(mktemp -d "${TMPDIR:-/tmp}/qbatch-subproject.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/parent/subprojects"
ln -s "$(cd "$src" && pwd)" "$tmp/parent/subprojects/qbatch"
cp "$src/tests/slerp_time.c" "$tmp/parent/"
cat > "$tmp/parent/meson.build" <<'MESON'
project('parent', 'c', default_options : ['buildtype=debug', 'warning_level=2'])
qbatch_dep = dependency('qbatch', fallback : ['qbatch', 'qbatch_dep'])
executable('slerp_time', 'slerp_time.c', dependencies : [qbatch_dep, meson.get_compiler('c').find_library('m')])
MESON
cd "$tmp/parent"
# the parent builds the one x86 backend AUTO picks here (-Dqbatch:isas), to keep this short;
# forcefallback: an installed qbatch.pc must not be taken instead of the subproject
backend=$("$ref" 1 | cut -d' ' -f2)
case $backend in
sse41 | avx2 | avx512) isas=-Dqbatch:isas=$backend ;;
*) isas=-Dqbatch:simd=disabled ;;
esac
if ! CC=$cc meson setup --buildtype=debug --wrap-mode=forcefallback "$isas" build >"$tmp/setup.log" 2>&1; then
    cat "$tmp/setup.log"; echo "FAIL: parent configure"; exit 1
fi
if ! ninja -C build >"$tmp/build.log" 2>&1; then
    cat "$tmp/build.log"; echo "FAIL: parent build"; exit 1
fi
status=0
if grep -q "warning:" "$tmp/build.log"; then
    grep -A3 "warning:" "$tmp/build.log" | head -40
    echo "FAIL: $(grep -c 'warning:' "$tmp/build.log") compiler warning(s) in the parent's debug build"
    status=1
fi
if grep -q "^WARNING" "$tmp/setup.log"; then
    grep "^WARNING" "$tmp/setup.log"; echo "FAIL: meson warnings configuring the parent"; status=1
fi
# nothing of qbatch's tests, benchmark or tools is configured in a parent
for t in checkasm qbatch-bench qbatch-traj qbatch-anim; do
    if meson introspect --targets build | grep -q "\"name\": \"$t\""; then
        echo "FAIL: target $t built in the parent"; status=1
    fi
done
if ! grep '"file".*simd/slerp\.c' -B3 build/compile_commands.json >/dev/null \
   || grep -B3 '"file".*simd/slerp\.c' build/compile_commands.json | grep '"command"' | grep -q -- ' -O0 '; then
    echo "FAIL: the kernels are not compiled optimised in the parent"; status=1
fi
grep -B3 '"file".*simd/slerp\.c' build/compile_commands.json | grep -q -- '-O3' \
    || { echo "FAIL: no -O3 on the kernels in the parent"; status=1; }
[ $status -eq 0 ] || exit $status
echo "parent debug build: $(grep -c '^\[' "$tmp/build.log") steps, no warnings, kernels at -O3"

best() { # program: prints its best time
    "$1" 30 | cut -d' ' -f1
}
# One attempt: three interleaved rounds, the best of each side. A shared machine can load one
# side through a whole attempt (another test or tenant on the other core), so an attempt over
# the limit is taken again, up to three in all: a build that is really slower fails every one.
measure() {
    d=1e30 r=1e30
    for round in 1 2 3; do
        x=$(best build/slerp_time); d=$(awk -v a="$d" -v b="$x" 'BEGIN { print (b < a ? b : a) }')
        x=$(best "$ref"); r=$(awk -v a="$r" -v b="$x" 'BEGIN { print (b < a ? b : a) }')
    done
    echo "qb_slerp n = 100000 ($backend, best of 3 x 30): subproject in a debug parent $d s, this build $r s"
}
if [ "$compare" = yes ]; then
    for attempt in 1 2 3; do
        measure
        if awk -v d="$d" -v r="$r" 'BEGIN { printf "ratio %.3f (limit 1.2)\n", d / r; exit !(d <= 1.2 * r) }'; then
            exit 0
        fi
        [ $attempt -lt 3 ] && echo "over the limit: measured again"
    done
    echo "FAIL: the subproject's slerp is more than 1.2x slower in three attempts"
    exit 1
else
    measure
    echo "this build is not an optimised, unsanitised one: times not compared"
fi
