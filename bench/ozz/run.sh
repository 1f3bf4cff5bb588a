#!/usr/bin/env bash
# bench/ozz/run.sh: ozz-animation 0.16 beside qbatch-bench --suite skinning, row by row, on one
# pinned CPU; see bench/ozz/README.md. Not part of qbatch's build or CI.
set -eu -o pipefail

prog=run.sh
usage() {
    cat <<'EOF'
usage: bench/ozz/run.sh OZZ_SRC [options]

Builds ozz-animation from the checkout OZZ_SRC (CMake, Release, -march=native, no samples,
tests, howtos or tools) and bench/ozz/ozz_bench.cpp against it, then runs N pairs of the ozz
driver and `qbatch-bench --suite skinning --format csv`, both pinned to one CPU, and prints
per row: ozz's median, qbatch's median, and the median, min and max over the pairs of
ozz time / qbatch time (above 1: qbatch is faster).

options:
  --pairs N           pairs of runs (default 10); the order alternates (ozz first in odd pairs)
  --rows REGEX        POSIX extended regex over row names, given to both programs (default:
                      the rows ozz_bench mirrors, exactly)
  --qbatch-build DIR  qbatch's meson build folder holding bench/qbatch-bench
                      (default: the repository's build/)
  --backend B         qbatch-bench's --backend (default: the best of avx512, avx2, sse41,
                      scalar that this CPU has)
  --out FILE          also write the summary as CSV to FILE
  --work DIR          where ozz is built (DIR/ozz), the driver (DIR/ozz_bench) and the runs'
                      raw CSV (DIR/runs/STAMP) go (default: QBATCH_BUILD/ozz-bench)
  --cpu N             the CPU both programs are pinned to (default: the last one)
  --repeat N          samples a row, both programs (default 15)
  --sample-time S     seconds of calls a sample (default 0.01); qbatch-bench gets
                      --min-time N*S, its time over all samples
  --idle-wait S       before each run, wait up to S seconds (default 10) for the other CPUs
  --idle-max PCT      to be under PCT % busy (default 10); a warning when they never are
  --jobs N            parallel build jobs for ozz (default 2)
  --help              this text

Exit status: 0 done, 2 bad arguments, 1 a build or a run failed.
EOF
}
die2() { echo "$prog: $*" >&2; echo "($prog --help for the options)" >&2; exit 2; }
die() { echo "$prog: $*" >&2; exit 1; }
is_uint() { case $1 in '' | *[!0-9]*) return 1 ;; *) return 0 ;; esac; }
is_pos() { is_uint "$1" && [ "$1" -ge 1 ]; }
is_seconds() { is_num "$1" && awk -v s="$1" 'BEGIN { exit !(s > 0 && s <= 60) }'; }
is_num() { case $1 in '' | *[!0-9.]* | *.*.*) return 1 ;; *) return 0 ;; esac; }

here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)

ozz_src='' pairs=10 rows='' qb_build="$repo/build" backend='' out='' work='' cpu=''
repeat=15 sample_time=0.01 idle_wait=10 idle_max=10 jobs=2
while [ $# -gt 0 ]; do
    case $1 in
    --help | -h) usage; exit 0 ;;
    --pairs | --rows | --qbatch-build | --backend | --out | --work | --cpu | --repeat | --sample-time | \
        --idle-wait | --idle-max | --jobs)
        [ $# -ge 2 ] || die2 "$1 needs a value"
        opt=$1 val=$2
        shift 2
        case $opt in
        --pairs) is_pos "$val" || die2 "bad --pairs '$val' (a whole number >= 1)"; pairs=$val ;;
        --rows) [ -n "$val" ] || die2 "--rows needs a non-empty regex"; rows=$val ;;
        --qbatch-build) qb_build=$val ;;
        --backend) [ -n "$val" ] || die2 "--backend needs a value"; backend=$val ;;
        --out) [ -n "$val" ] || die2 "--out needs a file name"; out=$val ;;
        --work) [ -n "$val" ] || die2 "--work needs a folder"; work=$val ;;
        --cpu) is_uint "$val" || die2 "bad --cpu '$val' (a CPU number)"; cpu=$val ;;
        --repeat) is_pos "$val" || die2 "bad --repeat '$val' (a whole number >= 1)"; repeat=$val ;;
        --sample-time) is_seconds "$val" || die2 "bad --sample-time '$val' (seconds, > 0, <= 60)"; sample_time=$val ;;
        --idle-wait) is_num "$val" || die2 "bad --idle-wait '$val' (seconds)"; idle_wait=$val ;;
        --idle-max) is_uint "$val" || die2 "bad --idle-max '$val' (a whole percentage)"; idle_max=$val ;;
        --jobs) is_pos "$val" || die2 "bad --jobs '$val' (a whole number >= 1)"; jobs=$val ;;
        esac
        ;;
    --*) die2 "unknown option '$1'" ;;
    *)
        [ -z "$ozz_src" ] || die2 "one OZZ_SRC only (got '$ozz_src' and '$1')"
        ozz_src=$1
        shift
        ;;
    esac
done
[ -n "$ozz_src" ] || die2 "OZZ_SRC (an ozz-animation 0.16 checkout) is required"
{ [ -f "$ozz_src/CMakeLists.txt" ] && [ -f "$ozz_src/include/ozz/animation/runtime/sampling_job.h" ]; } ||
    die2 "'$ozz_src' is not an ozz-animation checkout (no CMakeLists.txt and include/ozz/animation/runtime/sampling_job.h)"
ozz_src=$(cd "$ozz_src" && pwd)
qb_bench="$qb_build/bench/qbatch-bench"
[ -x "$qb_bench" ] || die2 "no qbatch-bench at '$qb_bench' (build qbatch first, or give --qbatch-build DIR)"
[ -n "$work" ] || work="$qb_build/ozz-bench"
command -v taskset >/dev/null || die "taskset (util-linux) is needed to pin the runs"
command -v cmake >/dev/null || die "cmake is needed to build ozz-animation"
py=/usr/bin/python3
[ -x "$py" ] || py=$(command -v python3) || die "python3 is needed for the summary"
ncpu=$(getconf _NPROCESSORS_ONLN)
[ -n "$cpu" ] || cpu=$((ncpu - 1))
[ "$cpu" -lt "$ncpu" ] || die2 "--cpu $cpu: this machine has CPUs 0 to $((ncpu - 1))"
if [ -z "$backend" ]; then
    flags=$(grep -m1 '^flags' /proc/cpuinfo || true)
    case " $flags " in
    *" avx512f "*) backend=avx512 ;;
    *" avx2 "*) backend=avx2 ;;
    *" sse4_1 "*) backend=sse41 ;;
    *) backend=scalar ;;
    esac
fi
if [ -n "$out" ]; then
    out_dir=$(dirname "$out")
    { [ -d "$out_dir" ] && [ -w "$out_dir" ]; } || die2 "--out '$out': folder '$out_dir' is not writable"
fi
mkdir -p "$work" || die "cannot make --work folder '$work'"
work=$(cd "$work" && pwd)
case "$work/" in "$ozz_src"/*) die2 "--work '$work' is inside the ozz source; give a folder outside it" ;; esac

# ---- build ozz-animation (its runtime and offline libraries only) ----
ozz_version=$(sed -n 's/^set(OZZ_VERSION_\(MAJOR\|MINOR\|PATCH\) \([0-9]*\))$/\2/p' "$ozz_src/CMakeLists.txt" | paste -sd. -)
[ "$ozz_version" = 0.16.0 ] || echo "$prog: warning: OZZ_SRC is ozz-animation '$ozz_version', not 0.16.0" >&2
ozz_build="$work/ozz"
echo "$prog: building ozz-animation $ozz_version from $ozz_src in $ozz_build (-j$jobs; log $work/ozz-build.log)" >&2
t0=$(date +%s)
if ! { cmake -S "$ozz_src" -B "$ozz_build" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_CXX_FLAGS=-march=native -DCMAKE_C_FLAGS=-march=native \
    -Dozz_build_samples=OFF -Dozz_build_tests=OFF -Dozz_build_howtos=OFF -Dozz_build_tools=OFF \
    -Dozz_build_fbx=OFF -Dozz_build_gltf=OFF -Dozz_build_data=OFF -Dozz_build_postfix=OFF \
    -DBUILD_SHARED_LIBS=OFF &&
    cmake --build "$ozz_build" -j "$jobs" --target ozz_base ozz_animation ozz_geometry ozz_animation_offline; } \
    >"$work/ozz-build.log" 2>&1; then
    tail -20 "$work/ozz-build.log" >&2
    die "building ozz-animation failed (log: $work/ozz-build.log)"
fi
echo "$prog: ozz-animation built in $(($(date +%s) - t0)) s" >&2
libs=''
for l in ozz_animation_offline ozz_animation ozz_geometry ozz_base; do
    f=$(find "$ozz_build/src" -name "lib$l.a" -print -quit)
    [ -n "$f" ] || die "lib$l.a not found under $ozz_build/src"
    libs="$libs $f"
done

# ---- build the driver ----
driver="$work/ozz_bench"
cxx=${CXX:-g++}
stale=0
[ -x "$driver" ] && [ "$driver" -nt "$here/ozz_bench.cpp" ] || stale=1
for f in $libs; do [ "$stale" = 1 ] || [ "$driver" -nt "$f" ] || stale=1; done
if [ "$stale" = 1 ]; then
    echo "$prog: building $driver ($cxx)" >&2
    # shellcheck disable=SC2086
    "$cxx" -std=c++17 -O3 -DNDEBUG -march=native -Wall -Wno-ignored-attributes -I "$ozz_src/include" \
        "$here/ozz_bench.cpp" $libs -o "$driver.tmp" || die "building the driver failed"
    mv -f "$driver.tmp" "$driver"
fi

# ---- which rows ----
if [ -z "$rows" ]; then
    # the mirrored rows, each escaped and anchored, for qbatch; ozz runs all of its rows
    rows_qb=$("$driver" --list | grep -v '^ozz only' | sed 's/[][\\.^$*+?(){}|]/\\&/g' | paste -sd'|' -)
    rows_qb="^($rows_qb)\$"
    ozz_rows=()
else
    "$driver" --list --rows "$rows" >/dev/null || die2 "--rows '$rows': refused by ozz_bench (a bad regex, or no row of its --list)"
    rows_qb=$rows
    ozz_rows=(--rows "$rows")
fi
min_time=$(awk -v r="$repeat" -v s="$sample_time" 'BEGIN { printf "%.6g", r * s }')

# ---- idle check: the other CPUs' busy share over half a second, from /proc/stat ----
busy_others() {
    { awk -v me="cpu$cpu" '$1 ~ /^cpu[0-9]+$/ && $1 != me { b += $2 + $3 + $4 + $7 + $8 + $9; t += $2 + $3 + $4 + $5 + $6 + $7 + $8 + $9 } END { print b, t }' /proc/stat
      sleep 0.5
      awk -v me="cpu$cpu" '$1 ~ /^cpu[0-9]+$/ && $1 != me { b += $2 + $3 + $4 + $7 + $8 + $9; t += $2 + $3 + $4 + $5 + $6 + $7 + $8 + $9 } END { print b, t }' /proc/stat
    } | awk 'NR == 1 { b = $1; t = $2 } NR == 2 { d = $2 - t; printf "%.0f\n", (d > 0 ? 100 * ($1 - b) / d : 0) }'
}
warnings=0
wait_idle() { # $1: what is about to run
    [ "$ncpu" -gt 1 ] || { last_busy=n/a; return; }
    local start busy
    start=$(date +%s.%N)
    while :; do
        busy=$(busy_others)
        if [ "$busy" -lt "$idle_max" ]; then last_busy=$busy; return; fi
        if awk -v a="$start" -v b="$(date +%s.%N)" -v w="$idle_wait" 'BEGIN { exit !(b - a >= w) }'; then
            echo "$prog: warning: the other CPUs stayed ${busy} % busy for ${idle_wait} s; timing $1 anyway" >&2
            warnings=$((warnings + 1)) last_busy=$busy
            return
        fi
    done
}

# ---- the pairs ----
runs="$work/runs/$(date +%Y%m%d-%H%M%S)"
mkdir -p "$runs"
echo "$prog: $pairs pairs on CPU $cpu; ozz: $driver; qbatch: $qb_bench --backend $backend; raw CSV in $runs" >&2
run_ozz() {
    wait_idle "ozz (pair $1)"
    echo "$1 ozz $last_busy" >>"$runs/busy.txt"
    taskset -c "$cpu" "$driver" --repeat "$repeat" --sample-time "$sample_time" ${ozz_rows[@]+"${ozz_rows[@]}"} \
        >"$runs/ozz-$1.csv" 2>"$runs/ozz-$1.err" || { cat "$runs/ozz-$1.err" >&2; die "ozz_bench failed in pair $1"; }
}
run_qb() {
    wait_idle "qbatch (pair $1)"
    echo "$1 qbatch $last_busy" >>"$runs/busy.txt"
    taskset -c "$cpu" "$qb_bench" --suite skinning --format csv --benchmark_filter "$rows_qb" --backend "$backend" \
        --repeat "$repeat" --min-time "$min_time" --no-progress \
        >"$runs/qbatch-$1.csv" 2>"$runs/qbatch-$1.err" || { cat "$runs/qbatch-$1.err" >&2; die "qbatch-bench failed in pair $1"; }
    local first=''
    IFS= read -r first <"$runs/qbatch-$1.csv" || true
    case $first in row,*) ;; *) die "qbatch-bench printed no CSV header 'row,...' (does it have --suite skinning --format csv?): $runs/qbatch-$1.csv" ;;
    esac
}
for i in $(seq 1 "$pairs"); do
    echo "$prog: pair $i of $pairs" >&2
    if [ $((i % 2)) = 1 ]; then run_ozz "$i"; run_qb "$i"; else run_qb "$i"; run_ozz "$i"; fi
done

# ---- the summary ----
"$py" - "$runs" "$pairs" "$out" "$warnings" <<'EOF'
import csv, os, statistics, sys

runs, pairs, out, warnings = sys.argv[1], int(sys.argv[2]), sys.argv[3], int(sys.argv[4])

def load(path):
    """{(row, backend): (unit, median, min)} of one run's CSV (header row,backend,unit,median,min,...)"""
    with open(path, newline="") as f:
        lines = f.read().splitlines()
    start = next((i for i, l in enumerate(lines) if l.startswith("row,")), None)
    if start is None:
        sys.exit(f"run.sh: {path}: no CSV header 'row,backend,unit,median,min'")
    res = {}
    for r in csv.DictReader(lines[start:]):
        if r.get("threads", "1") not in ("1", ""):
            continue  # only one-thread rows pair with ozz
        try:
            res[(r["row"], r["backend"])] = (r["unit"], float(r["median"]), float(r["min"]))
        except (KeyError, ValueError):
            sys.exit(f"run.sh: {path}: bad line {r}")
    return res

ozz = [load(os.path.join(runs, f"ozz-{i}.csv")) for i in range(1, pairs + 1)]
qb = [load(os.path.join(runs, f"qbatch-{i}.csv")) for i in range(1, pairs + 1)]

order = []  # ozz's rows in its order, then qbatch's rows that ozz lacks
for (row, _b) in ozz[0]:
    order.append(row)
qb_backends = []
for run in qb:
    for (row, b) in run:
        if b not in qb_backends:
            qb_backends.append(b)
        if row not in order:
            order.append(row)

def med(xs):
    return statistics.median(xs) if xs else None

summary = []
for row in order:
    o = [run[(row, "ozz")] for run in ozz if (row, "ozz") in run]
    for b in qb_backends or ["-"]:
        q = [run[(row, b)] for run in qb if (row, b) in run]
        if not o and not q:
            continue
        unit = (o or q)[0][0]
        if o and q and o[0][0] != q[0][0]:
            unit = f"{o[0][0]} vs {q[0][0]}"
        ratios = [run_o[(row, "ozz")][1] / run_q[(row, b)][1] for run_o, run_q in zip(ozz, qb)
                  if (row, "ozz") in run_o and (row, b) in run_q and run_q[(row, b)][1] > 0]
        best = min(x[2] for x in o) / min(x[2] for x in q) if o and q and min(x[2] for x in q) > 0 else None
        summary.append((row, unit, b if q else "-", len(ratios), med([x[1] for x in o]), med([x[1] for x in q]),
                        med(ratios), min(ratios) if ratios else None, max(ratios) if ratios else None, best))
        if not q:
            break  # an ozz-only row: once

def fmt(x, p=2):
    return "-" if x is None else f"{x:.{p}f}"

w = max(len(s[0]) for s in summary) if summary else 10
print(f"ozz-animation against qbatch-bench --suite skinning, one CPU, {pairs} pair{'s' if pairs != 1 else ''}; "
      "medians over the pairs of each run's median;")
print("ratio = ozz time / qbatch time in the same pair (above 1: qbatch faster): median, min, max over the pairs;")
print("best = ozz's fastest sample of all pairs / qbatch's fastest (the least disturbed figures on a busy machine)")
print()
print(f"{'row':<{w}}  {'unit':<17} {'qbatch':>7} {'ozz':>9} {'qbatch':>9} {'ratio':>7} {'min':>7} {'max':>7} {'best':>7}")
for s in summary:
    row, unit, b, n, om, qm, rm, rmin, rmax, best = s
    print(f"{row:<{w}}  {unit:<17} {b:>7} {fmt(om):>9} {fmt(qm):>9} {fmt(rm):>7} {fmt(rmin):>7} {fmt(rmax):>7} {fmt(best):>7}"
          + ("" if n in (0, pairs) else f"  ({n} pairs)"))
if warnings:
    print(f"\n{warnings} of {2 * pairs} runs started while the other CPUs were busy (see the warnings above, "
          f"and {runs}/busy.txt): the figures are noisy")
if out:
    tmp = out + ".tmp"
    with open(tmp, "w", newline="") as f:
        cw = csv.writer(f, lineterminator="\n")
        cw.writerow(["row", "unit", "qbatch_backend", "pairs", "ozz_median", "qbatch_median", "ratio_median",
                     "ratio_min", "ratio_max", "ratio_of_best"])
        for s in summary:
            cw.writerow([s[0], s[1], s[2], s[3]] + ["" if x is None else f"{x:.4g}" for x in s[4:]])
    os.replace(tmp, out)
EOF
