#!/bin/sh
# qbatch-traj tests, TAP output (tests/count_results.py counts 'ok' / 'not ok' / '# SKIP').
# usage: traj_test.sh QBATCH_TRAJ [sanitized]
#   round trips, a closed-form constant-angular-velocity trajectory, every error class (message
#   with file and line, exit status 2, no output file left), outputs to a device, a symlink, a
#   FIFO, a missing directory and standard output, --clamp, and a million poses resampled whole
#   (its time reported; skipped under sanitizers).
TRAJ=$1
SAN=${2:-none}
D=$(mktemp -d "${TMPDIR:-/tmp}/qbtraj.XXXXXX")
trap 'rm -rf "$D"' EXIT
n=0
fails=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
notok() { n=$((n + 1)); fails=$((fails + 1)); echo "not ok $n - $1"; }
check() { if [ "$1" = 0 ]; then ok "$2"; else notok "$2"; fi; }

# constant angular velocity w about a fixed unit axis, linear motion: exact poses at time t
# q(t) = (sin(w t / 2) a, cos(w t / 2)), p(t) = p0 + v t
gen() { # gen T0 DT COUNT > file
    awk -v t0="$1" -v dt="$2" -v n="$3" 'BEGIN {
        ax = 0.48; ay = -0.6; az = 0.64; w = 0.9;
        print "# closed-form trajectory";
        for (i = 0; i < n; i++) {
            t = i * dt; h = w * t / 2; s = sin(h);
            printf "%.6f %.7f %.7f %.7f %.9f %.9f %.9f %.9f\n", t0 + t, 1 + 0.5 * t, -2 + 0.25 * t, 0.1 * t,
                   s * ax, s * ay, s * az, cos(h);
        }
    }'
}
# compare OUT against the closed form at its own timestamps; prints the max error
maxerr() {
    awk -v t0="$2" 'BEGIN { ax = 0.48; ay = -0.6; az = 0.64; w = 0.9; m = 0 }
        /^#/ { next }
        { t = $1 - t0; h = w * t / 2; s = sin(h);
          e[1] = 1 + 0.5 * t; e[2] = -2 + 0.25 * t; e[3] = 0.1 * t;
          e[4] = s * ax; e[5] = s * ay; e[6] = s * az; e[7] = cos(h);
          sg = ($8 * e[7] + $5 * e[4] + $6 * e[5] + $7 * e[6]) < 0 ? -1 : 1;
          for (k = 1; k <= 7; k++) { d = $(k + 1) - (k >= 4 ? sg * e[k] : e[k]); if (d < 0) d = -d; if (d > m) m = d } }
        END { printf "%.3g\n", m }' "$1"
}
# a round trip's largest difference from its input, line by line ('stamp' if a timestamp moved)
rterr() {
    paste -d' ' "$1" "$2" | awk '/^#/ { next } { if ($1 != $9) bad = 1;
        sg = ($5 * $13 + $6 * $14 + $7 * $15 + $8 * $16) < 0 ? -1 : 1;
        for (k = 2; k <= 8; k++) { d = $k - (k >= 5 ? sg : 1) * $(k + 8); if (d < 0) d = -d; if (d > m) m = d } }
        END { if (bad) print "stamp"; else printf "%.3g\n", m }'
}
lt() { [ -n "$1" ] && awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 < b + 0) }'; }

"$TRAJ" --help > "$D/help" 2>&1
check $? "--help exits 0"
grep -q -- "--clamp" "$D/help"; check $? "--help documents --clamp"
"$TRAJ" --version | grep -qE '^qbatch-traj [0-9]+\.[0-9]+\.[0-9]+$'
check $? "--version prints the project's version"

gen 1305031102.175304 0.05 400 > "$D/in.txt"
# round trip: resampling at the original timestamps returns the input
"$TRAJ" "$D/in.txt" --at "$D/in.txt" -o "$D/rt.txt" 2> "$D/err"
check $? "round trip runs"
e=$(rterr "$D/in.txt" "$D/rt.txt")
lt "$e" 2e-7 && check 0 "round trip returns the input (max error $e)" || check 1 "round trip returns the input (max error $e)"
"$TRAJ" "$D/in.txt" --at "$D/in.txt" --interp nlerp -o "$D/rt2.txt" 2> /dev/null
check $? "round trip with nlerp runs"

# closed form: slerp of constant angular velocity is exact between keys
"$TRAJ" "$D/in.txt" --rate 37 -o "$D/cf.txt" 2> /dev/null
check $? "--rate 37 runs"
e=$(maxerr "$D/cf.txt" 1305031102.175304)
lt "$e" 2e-5 && check 0 "constant angular velocity at 37 Hz: max error $e" || check 1 "constant angular velocity at 37 Hz: max error $e"
c=$(grep -vc '^#' "$D/cf.txt")
[ "$c" = 739 ]; check $? "--rate 37 over 19.95 s gives 739 poses (got $c)"
# the spline (QB_INTERP_SPLINE): through the poses, and exact for constant angular velocity
# and linear motion (its control rotations then lie on the one geodesic)
"$TRAJ" "$D/in.txt" --at "$D/in.txt" --interp spline -o "$D/rts.txt" 2> "$D/err"
check $? "round trip with the spline runs"
e=$(rterr "$D/in.txt" "$D/rts.txt")
lt "$e" 2e-6 && check 0 "spline round trip returns the input (max error $e)" || check 1 "spline round trip returns the input (max error $e)"
"$TRAJ" "$D/in.txt" --rate 37 --interp spline -o "$D/cfs.txt" 2> /dev/null
check $? "--rate 37 --interp spline runs"
e=$(maxerr "$D/cfs.txt" 1305031102.175304)
lt "$e" 2e-5 && check 0 "spline, constant angular velocity at 37 Hz: max error $e" || check 1 "spline, constant angular velocity at 37 Hz: max error $e"
grep -q "spline of" "$D/cfs.txt"; check $? "the spline's output header says spline"
# queries in random order
awk '!/^#/ { printf "%.6f\n", $1 + 0.013 }' "$D/in.txt" | sed '$d' | sort -r > "$D/q.txt"
"$TRAJ" "$D/in.txt" --at "$D/q.txt" -o "$D/cq.txt" 2> /dev/null
check $? "queries in decreasing order run"
e=$(maxerr "$D/cq.txt" 1305031102.175304)
lt "$e" 2e-5 && check 0 "decreasing queries: max error $e" || check 1 "decreasing queries: max error $e"

# errors: message with file:line, status 2, no output left behind
expect_fail() { # expect_fail NAME PATTERN ARGS...
    name=$1; pat=$2; shift 2
    rm -f "$D/o.txt"
    "$TRAJ" "$@" -o "$D/o.txt" > /dev/null 2> "$D/err"
    st=$?
    if [ $st = 2 ] && grep -q -- "$pat" "$D/err" && [ ! -e "$D/o.txt" ] && ! ls "$D"/o.txt.tmp.* > /dev/null 2>&1; then
        ok "$name"
    else
        notok "$name (status $st, stderr: $(head -c 200 "$D/err"))"
    fi
}
printf '# x\n0 0 0 0 0 0 0 1\n1 0 0 oops 0 0 0 1\n' > "$D/bad1.txt"
expect_fail "malformed line" "bad1.txt:3: malformed" "$D/bad1.txt" --rate 10
printf '0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n' > "$D/bad2.txt"
expect_fail "duplicate timestamp" "bad2.txt:3: timestamp" "$D/bad2.txt" --rate 10
printf '0 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n' > "$D/bad3.txt"
expect_fail "decreasing timestamp" "bad3.txt:3: timestamp" "$D/bad3.txt" --rate 10
printf '0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 0\n' > "$D/bad4.txt"
expect_fail "zero quaternion" "bad4.txt:2: zero quaternion" "$D/bad4.txt" --rate 10
printf '0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1.5\n' > "$D/bad5.txt"
expect_fail "non-unit quaternion" "bad5.txt:2: quaternion norm 1.5" "$D/bad5.txt" --rate 10
printf '0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1 7\n' > "$D/bad6.txt"
expect_fail "extra field" "bad6.txt:2: malformed" "$D/bad6.txt" --rate 10
printf '0 0 0 0 0 0 0 1\n1 0 0 0 nan 0 0 1\n' > "$D/bad7.txt"
expect_fail "NaN field" "bad7.txt:2: malformed" "$D/bad7.txt" --rate 10
printf '0 0 0 0 0 0 0 1\n1 0 1e400 0 0 0 0 1\n' > "$D/bad8.txt"
expect_fail "infinite field" "bad8.txt:2: field 3 is not a finite number" "$D/bad8.txt" --rate 10
printf '# c\n0 0 0 0 0 0 0 1\n\n  # c\n\r\n1 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n' > "$D/bad9.txt"
expect_fail "line numbers count comments and blank lines" \
    "bad9.txt:7: timestamp 0.500000000 is not after the previous pose's 1.000000000 (line 6)" "$D/bad9.txt" --rate 10
printf '1305031102.2\n# c\nabc\n' > "$D/qbad.txt"
expect_fail "malformed query" "qbad.txt:3: malformed line: expected a timestamp" "$D/in.txt" --at "$D/qbad.txt"
printf '# queries\n1305031102.2\n1305031200\n' > "$D/qout.txt"
expect_fail "query outside the trajectory" "qout.txt:3: time" "$D/in.txt" --at "$D/qout.txt"
expect_fail "missing input file" "nosuch" "$D/nosuch.txt" --rate 10
expect_fail "unknown option" "unknown option" "$D/in.txt" --rate 10 --frobnicate
printf '0 0 0 0 0 0 0 1\n1000 0 0 0 0 0 0 1\n1000.00001 0 0 0 0 0 0 1\n' > "$D/close.txt"
expect_fail "spline: poses too close for float times" "close.txt:3: --interp spline" "$D/close.txt" --rate 10 --interp spline
# an existing output file survives a failed run untouched
echo keep > "$D/keep.txt"
"$TRAJ" "$D/bad1.txt" --rate 10 -o "$D/keep.txt" 2> /dev/null
[ $? = 2 ] && [ "$(cat "$D/keep.txt")" = keep ]; check $? "a failed run leaves an existing output untouched"

# outputs that never lie or destroy (tools/outfile.h)
if [ -w /dev/full ]; then
    "$TRAJ" "$D/in.txt" --rate 10 -o /dev/full 2> "$D/err"
    [ $? = 2 ] && grep -q "^qbatch-traj: /dev/full: No space left on device" "$D/err" && [ -c /dev/full ]
    check $? "-o /dev/full fails with exit 2 naming it, and stays a device"
else
    n=$((n + 1)); echo "ok $n - -o /dev/full # SKIP no writable /dev/full"
fi
printf 'old\n' > "$D/target.txt"; chmod 640 "$D/target.txt"; ln -s target.txt "$D/link.txt"
"$TRAJ" "$D/in.txt" --rate 10 -o "$D/link.txt" 2> /dev/null
[ $? = 0 ] && [ -L "$D/link.txt" ] && grep -q "^# timestamp" "$D/target.txt" &&
    [ "$(stat -c %a "$D/target.txt")" = 640 ]
check $? "a symlink output replaces its target (permissions kept), the link stays"
"$TRAJ" "$D/in.txt" --rate 10 -o "$D/nodir/out.txt" 2> "$D/err"
[ $? = 2 ] && grep -q "^qbatch-traj: $D/nodir/out.txt: No such file or directory" "$D/err"
check $? "an output in a missing directory is named as given"
if mkfifo "$D/fifo" 2> /dev/null; then
    cat "$D/fifo" > "$D/fromfifo" &
    "$TRAJ" "$D/in.txt" --rate 10 -o "$D/fifo" 2> /dev/null
    st=$?
    wait
    [ $st = 0 ] && [ -p "$D/fifo" ] && grep -q "^# timestamp" "$D/fromfifo"
    check $? "a FIFO output is written through, not replaced"
else
    n=$((n + 1)); echo "ok $n - FIFO output # SKIP no mkfifo"
fi
"$TRAJ" "$D/in.txt" --rate 10 -o - > "$D/stdout.txt" 2> /dev/null
[ $? = 0 ] && grep -q "^# timestamp" "$D/stdout.txt"; check $? "-o - writes standard output"

"$TRAJ" "$D/in.txt" --at "$D/qout.txt" --clamp -o "$D/cl.txt" 2> /dev/null
check $? "--clamp accepts times outside"
last=$(tail -n 1 "$D/cl.txt" | cut -d' ' -f2-)
want=$(tail -n 1 "$D/in.txt" | awk '{ printf "%.7g %.7g %.7g", $2, $3, $4 }')
got=$(echo "$last" | awk '{ printf "%.7g %.7g %.7g", $1, $2, $3 }')
[ "$got" = "$want" ]; check $? "--clamp after the end gives the last pose ($got)"

printf '0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1.0005\n' > "$D/warn.txt"
"$TRAJ" "$D/warn.txt" --rate 2 -o "$D/w.txt" 2> "$D/err"
[ $? = 0 ] && grep -q "warn.txt:2: warning: quaternion norm" "$D/err"; check $? "near-unit quaternion normalised with a warning"
# a read-only directory, as a user without the right to write there (root may write anyway:
# the test then runs as nobody through setpriv)
mkdir "$D/ro" && cp "$D/warn.txt" "$D/ro.in" && chmod 555 "$D/ro" && chmod 755 "$D" && chmod 644 "$D/ro.in"
if [ "$(id -u)" != 0 ]; then AS=""; elif command -v setpriv >/dev/null; then AS="setpriv --reuid=65534 --regid=65534 --clear-groups"; else AS=none; fi
if [ "$AS" != none ] && [ -n "$AS" ] && ! $AS "$TRAJ" --version >/dev/null 2>&1; then
    AS=unreachable # the build tree (or its library) is not readable by nobody, e.g. under mktemp -d
fi
if [ "$AS" = none ]; then
    n=$((n + 1)); echo "ok $n - read-only directory # SKIP root without setpriv"
elif [ "$AS" = unreachable ]; then
    n=$((n + 1)); echo "ok $n - read-only directory # SKIP qbatch-traj cannot run as nobody from this build tree"
else
    $AS "$TRAJ" "$D/ro.in" --rate 2 -o "$D/ro/out.txt" 2> "$D/err"
    st=$?
    [ $st = 2 ] && grep -q "$D/ro/out.txt" "$D/err" && [ -z "$(ls -A "$D/ro")" ]
    check $? "an output in a read-only directory: exit 2 naming it, nothing left (status $st: $(head -c 160 "$D/err"))"
fi
chmod 755 "$D/ro"
# a thousand near-unit quaternions (four decimals): five warnings, then one count line
awk 'BEGIN { for (i = 0; i < 1000; i++) printf "%d 0 0 0 0.6 0 0 0.8001\n", i }' > "$D/warn4.txt"
"$TRAJ" "$D/warn4.txt" --rate 2 -o "$D/w4.txt" 2> "$D/err"
st=$?
[ $st = 0 ] && [ "$(grep -c 'warning: quaternion norm' "$D/err")" = 5 ] && grep -q "warn4.txt: 995 more quaternions normalised" "$D/err" \
    && [ "$(wc -l < "$D/err")" = 6 ]
check $? "a thousand near-unit quaternions: five warnings and a count line (status $st, $(wc -l < "$D/err") lines)"
"$TRAJ" "$D/warn4.txt" --rate 2 -o "$D/w5.txt" --quiet 2> "$D/err"
[ $? = 0 ] && [ ! -s "$D/err" ] && cmp -s "$D/w4.txt" "$D/w5.txt"; check $? "--quiet: no warnings, the same output"

"$TRAJ" "$D/in.txt" --rate 50 --progress -o "$D/pg.txt" 2> "$D/err"
[ $? = 0 ] && grep -q "resampling" "$D/err" && grep -q "100%" "$D/err"; check $? "--progress draws the bar on stderr"

# a million poses (timed only for the report)
if [ "$SAN" != none ] && [ -n "$SAN" ]; then
    n=$((n + 1)); echo "ok $n - a million poses # SKIP under sanitizer $SAN"
else
    gen 1305031102.175304 0.001 1000000 > "$D/big.txt"
    # CPU seconds (user + system): this machine is shared, so wall time also counts waiting
    if [ -x /usr/bin/time ]; then
        /usr/bin/time -f "%U %S %e" -o "$D/time" "$TRAJ" "$D/big.txt" --at "$D/big.txt" -o "$D/bigout.txt" --no-progress 2> /dev/null
        st=$?
        t=$(awk '{ printf "%.3f", $1 + $2 }' "$D/time"); w=$(awk '{ print $3 }' "$D/time")
    else
        s=$(date +%s.%N)
        "$TRAJ" "$D/big.txt" --at "$D/big.txt" -o "$D/bigout.txt" --no-progress 2> /dev/null
        st=$?
        t=$(awk -v a="$s" -v b="$(date +%s.%N)" 'BEGIN { printf "%.3f", b - a }'); w=$t
    fi
    # speed is the benchmark's business (README: under a second here); the test checks that
    # the million-pose file goes through whole, and reports the time
    [ $st = 0 ] && [ "$(grep -vc '^#' "$D/bigout.txt")" = 1000000 ]
    check $? "a million poses resampled ($t s of CPU, wall $w s)"
fi
echo "1..$n"
[ $fails = 0 ]
