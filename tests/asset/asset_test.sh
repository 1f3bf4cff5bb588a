#!/bin/sh
# qbatch-anim against asset-oracle on real files, and the bad-input behaviour.
#
# usage: asset_test.sh QBATCH_ANIM ORACLE MODELS [CROSSCHECK]
#   QBATCH_ANIM  the qbatch-anim binary; "-" runs the oracle's self-checks alone (exit 0/1); a
#                path that is not there runs them and then skips the rest (exit 77)
#   ORACLE       asset-oracle (tests/asset/oracle.c)
#   MODELS       assimp's test models (Debian: /usr/share/assimp/models); missing: exit 77
#   CROSSCHECK   asset-crosscheck (tests/asset/crosscheck.c), for the self-checks; without it
#                they are skipped
# environment: PYTHON (python3 by default) runs compare.py and make_bad.py, found next to this
#   script; QBATCH_ANIM_BACKENDS overrides the backends read from `qbatch-anim --help`.
#
# One line per check: PASS name / FAIL name / SKIP name (and "# ..." notes); exit 1 on any
# FAIL. Tolerances: sample entries within 1e-5 x the skeleton's extent (the largest distance
# of a joint from the scene root over the clip), the 3x3 part also within 1e-5 x max(1, its
# largest entry); skinned positions within 1e-5 x the bind-pose bounding-box diagonal,
# normals within 0.01 degree.
set -u
ANIM=$1
ORACLE=$2
MODELS=$3
CROSS=${4:-}
PY=${PYTHON:-python3}
HERE=$(cd "$(dirname "$0")" && pwd)
CMP="$HERE/compare.py"

D=$(mktemp -d "${TMPDIR:-/tmp}/qbasset.XXXXXX") || exit 1
trap 'rm -rf "$D"' EXIT
fails=0
pass() { echo "PASS $1"; }
fail() { fails=$((fails + 1)); echo "FAIL $1"; }
skip() { echo "SKIP $1"; }
note() { echo "# $1"; }
# show a failing command's output as notes, so the log says why
explain() { sed 's/^/#   /' "$1"; }

FILES="BVH/01_01.bvh BVH/01_03.bvh X/BCN_Epileptic.X FBX/animation_with_skeleton.fbx glTF2/simple_skin/simple_skin.gltf"
for f in $FILES; do
    if [ ! -f "$MODELS/$f" ]; then
        echo "SKIP assets: $MODELS/$f not found (Debian: assimp-testmodels)"
        exit 77
    fi
done

calc() { awk "BEGIN { printf \"%.17g\", $1 }"; }
# per-file facts from the oracle: extent, bbox diagonal, duration, the times sampled
facts() { # facts FILE -> sets E B DUR TIMES MAXINF
    F=$1
    E=$("$ORACLE" extent "$F") || return 1
    B=$("$ORACLE" bbox "$F") || return 1
    "$ORACLE" info "$F" > "$D/info" || return 1
    DUR=$(awk '$1 == "duration" { print $2 }' "$D/info")
    MAXINF=$(awk '$1 == "max_influences" { print $2 }' "$D/info")
    # the start, an odd time between keys, past the middle, the end, past the end
    TIMES="0,0.0123,$(calc "$DUR * 0.61"),$DUR,$(calc "$DUR + 5")"
    STOL=$(calc "1e-5 * $E")
    PTOL=$(calc "1e-5 * $B")
}
# cmp_sample NAME A B / cmp_skin NAME A B: one check from compare.py's verdict
cmp_sample() {
    if "$PY" "$CMP" sample "$2" "$3" --tol "$STOL" --lin-rel 1e-5 --duration "$DUR" > "$D/cmp" 2>&1; then
        pass "$1"
    else
        fail "$1"
    fi
    explain "$D/cmp"
}
cmp_skin() {
    if "$PY" "$CMP" skin "$2" "$3" --pos-tol "$PTOL" --normal-deg 0.01 > "$D/cmp" 2>&1; then
        pass "$1"
    else
        fail "$1"
    fi
    explain "$D/cmp"
}

# ---- the oracle's self-checks ---------------------------------------------------------------
# asset-crosscheck computes the same things another way (float, assimp's aiMultiplyMatrix4,
# aiQuaternionInterpolate, aiMatrix4FromScalingQuaternionPosition, aiDecomposeMatrix, a
# linear key scan): the rest pose, the clip at TIMES, LBS and DQS. At the rest pose, where
# every bone of a mesh skins by one matrix (a rest pose that is a bind pose), the skinned
# mesh must be that matrix times the vertices whatever the weights; for BVH that matrix is
# the mesh node's transform.
for f in $FILES; do
    F="$MODELS/$f"
    if ! facts "$F"; then
        fail "oracle-facts $f"
        continue
    fi
    note "$f: extent $E, bbox diagonal $B, duration $DUR s, max influences $MAXINF"
    if [ -z "$CROSS" ]; then
        skip "oracle-selfcheck $f (no asset-crosscheck)"
        continue
    fi
    if "$ORACLE" sample "$F" --rest --times 0 > "$D/o.csv" \
        && "$CROSS" sample "$F" --rest --times 0 > "$D/c.csv"; then
        cmp_sample "oracle-rest-pose $f" "$D/o.csv" "$D/c.csv"
    else
        fail "oracle-rest-pose $f (a program failed)"
    fi
    # every node's transform through the oracle's decomposition into T R S and back
    if "$ORACLE" sample "$F" --rest-trs --times 0 > "$D/o.csv" \
        && "$CROSS" sample "$F" --rest --times 0 > "$D/c.csv"; then
        cmp_sample "oracle-decompose $f" "$D/o.csv" "$D/c.csv"
    else
        fail "oracle-decompose $f (a program failed)"
    fi
    if "$ORACLE" sample "$F" --clip 0 --times "$TIMES" > "$D/o.csv" \
        && "$CROSS" sample "$F" --clip 0 --times "$TIMES" > "$D/c.csv"; then
        cmp_sample "oracle-sample $f" "$D/o.csv" "$D/c.csv"
    else
        fail "oracle-sample $f (a program failed)"
    fi
    "$CROSS" bind "$F" > "$D/c.csv" 2> "$D/err"
    rc=$?
    sed "s|^$F: |# $f: |" "$D/err"
    if [ $rc = 3 ]; then
        skip "oracle-bind-pose $f (the rest pose is not a bind pose)"
    elif [ $rc = 0 ] && "$ORACLE" skin "$F" --rest --time 0 > "$D/o.csv"; then
        cmp_skin "oracle-bind-pose $f" "$D/o.csv" "$D/c.csv"
    else
        fail "oracle-bind-pose $f (a program failed)"
    fi
    T=$(calc "$DUR * 0.61")
    if "$ORACLE" skin "$F" --clip 0 --time "$T" > "$D/o.csv" \
        && "$CROSS" skin "$F" --clip 0 --time "$T" > "$D/c.csv"; then
        cmp_skin "oracle-skin-lbs $f" "$D/o.csv" "$D/c.csv"
    else
        fail "oracle-skin-lbs $f (a program failed)"
    fi
    "$ORACLE" skin "$F" --clip 0 --time "$T" --method dqs > "$D/o.csv" 2> "$D/err"
    rc=$?
    if [ $rc = 3 ]; then
        skip "oracle-skin-dqs $f (skinning matrices not rigid)"
    elif [ $rc = 0 ] && "$CROSS" skin "$F" --clip 0 --time "$T" --method dqs > "$D/c.csv"; then
        cmp_skin "oracle-skin-dqs $f" "$D/o.csv" "$D/c.csv"
        # one influence a vertex: DQS is the rigid matrix itself, so it must equal LBS
        if [ "$MAXINF" = 1 ]; then
            if "$ORACLE" skin "$F" --clip 0 --time "$T" > "$D/c.csv"; then
                cmp_skin "oracle-dqs-is-lbs $f" "$D/o.csv" "$D/c.csv"
            else
                fail "oracle-dqs-is-lbs $f (a program failed)"
            fi
        fi
    else
        fail "oracle-skin-dqs $f (a program failed)"
        explain "$D/err"
    fi
done

# compare.py notices what it must: an entry off, a row gone, a wrong header, a lost normal
F="$MODELS/glTF2/simple_skin/simple_skin.gltf"
facts "$F"
"$ORACLE" sample "$F" --times "$TIMES" > "$D/a.csv"
expect_rc() { # expect_rc NAME RC command...
    name=$1 want=$2
    shift 2
    "$@" > "$D/cmp" 2>&1
    got=$?
    if [ "$got" = "$want" ]; then pass "$name"; else fail "$name (exit $got, expected $want)"; explain "$D/cmp"; fi
}
expect_rc "compare-identical" 0 "$PY" "$CMP" sample "$D/a.csv" "$D/a.csv" --tol 0
awk -F, -v OFS=, 'NR == 3 { $7 = $7 + 1e-3 } { print }' "$D/a.csv" > "$D/b.csv"
expect_rc "compare-entry-off" 1 "$PY" "$CMP" sample "$D/a.csv" "$D/b.csv" --tol 1e-4
sed '3d' "$D/a.csv" > "$D/b.csv"
expect_rc "compare-row-missing" 2 "$PY" "$CMP" sample "$D/a.csv" "$D/b.csv" --tol 1
sed '1s/m00/m0/' "$D/a.csv" > "$D/b.csv"
expect_rc "compare-bad-header" 2 "$PY" "$CMP" sample "$D/a.csv" "$D/b.csv" --tol 1
# a writer that prints the clamped time matches with --duration, and only with it
awk -F, -v OFS=, -v d="$DUR" 'NR > 1 && $1 + 0 > d + 0 { $1 = d } { print }' "$D/a.csv" > "$D/b.csv"
expect_rc "compare-clamped-times" 0 "$PY" "$CMP" sample "$D/a.csv" "$D/b.csv" --tol 0 --duration "$DUR"
expect_rc "compare-unclamped-times" 2 "$PY" "$CMP" sample "$D/a.csv" "$D/b.csv" --tol 0
F="$MODELS/BVH/01_01.bvh"
"$ORACLE" skin "$F" --time 1 > "$D/a.csv"
awk -F, -v OFS=, 'NR == 5 { $5 = $5 + 1e-3 } { print }' "$D/a.csv" > "$D/b.csv"
expect_rc "compare-normal-off" 1 "$PY" "$CMP" skin "$D/a.csv" "$D/b.csv" --pos-tol 1 --normal-deg 0.01
awk -F, -v OFS=, 'NR == 5 { $5 = ""; $6 = ""; $7 = "" } { print }' "$D/a.csv" > "$D/b.csv"
expect_rc "compare-normal-lost" 2 "$PY" "$CMP" skin "$D/a.csv" "$D/b.csv" --pos-tol 1 --normal-deg 1

# the bad files; what assimp makes of each (the oracle reports assimp's own reason)
BAD="$D/bad"
"$PY" "$HERE/make_bad.py" "$BAD" "$MODELS" > "$D/badlist" || fail "make_bad.py"
mkdir "$BAD/directory.fbx"
BADFILES="$(cut -f1 "$D/badlist") directory.fbx missing.fbx"
for b in $BADFILES; do
    if "$ORACLE" info "$BAD/$b" > /dev/null 2> "$D/err"; then
        note "assimp accepts $b: the library has to catch it itself"
    else
        note "assimp on $b: $(sed "s|^$BAD/||" "$D/err" | head -n 1)"
    fi
done

# ---- qbatch-anim ----------------------------------------------------------------------------
if [ "$ANIM" = - ]; then
    [ $fails = 0 ] && exit 0
    exit 1
fi
if [ ! -x "$ANIM" ]; then
    skip "qbatch-anim: $ANIM not built"
    [ $fails = 0 ] && exit 77
    exit 1
fi

# the backends: QBATCH_ANIM_BACKENDS, or the list in the --backend line of --help
BACKENDS=${QBATCH_ANIM_BACKENDS:-$("$ANIM" --help 2>&1 | sed -n 's/.*--backend[^(]*(\([^)]*\)).*/\1/p' | head -n 1 | tr ',|' '  ')}
BACKENDS=$(for b in scalar $BACKENDS; do [ "$b" = auto ] || [ "$b" = or ] || echo "$b"; done | awk '!seen[$0]++')
note "backends: $(printf '%s' "$BACKENDS" | tr '\n' ' ')"

O="$D/out"
# run_anim NAME command...: the command must exit 0 and leave exactly out.csv in $O
run_anim() {
    name=$1
    shift
    rm -rf "$O" && mkdir "$O"
    if "$@" > "$D/stdout" 2> "$D/stderr"; then
        left=$(ls -A "$O")
        if [ "$left" = out.csv ]; then return 0; fi
        fail "$name (the output directory holds: $(printf '%s' "$left" | tr '\n' ' '))"
        return 1
    fi
    return 2
}
for f in $FILES; do
    F="$MODELS/$f"
    facts "$F" || continue
    "$ORACLE" sample "$F" --clip 0 --times "$TIMES" > "$D/ref.csv"
    for be in $BACKENDS; do
        name="sample-slerp-$be $f"
        run_anim "$name" "$ANIM" sample "$F" --clip 0 --times "$TIMES" --interp slerp --backend "$be" -o "$O/out.csv"
        case $? in
        0) cmp_sample "$name" "$D/ref.csv" "$O/out.csv" ;;
        1) ;;
        *)  # a backend this machine cannot run is a skip, any other failure a failure
            if [ "$be" != scalar ] && grep -qiE 'backend.*(not available|unavailable|unsupported|not built|cannot run|not runnable)' "$D/stderr"; then
                skip "$name ($(head -n 1 "$D/stderr"))"
            else
                fail "$name (exit status)"
                explain "$D/stderr"
            fi ;;
        esac
    done
    for T in $(calc "$DUR * 0.61") $(calc "$DUR + 5"); do
        for method in lbs dqs; do
            name="skin-$method $f t=$(awk "BEGIN { printf \"%.6g\", $T }")"
            "$ORACLE" skin "$F" --clip 0 --time "$T" --method $method > "$D/ref.csv" 2> "$D/err"
            rc=$?
            if [ $rc = 3 ]; then
                # dual quaternions cannot carry the scale: qbatch-anim must refuse, leaving nothing
                skip "$name (skinning matrices not rigid: $(sed "s|^$F: ||" "$D/err" | head -n 1))"
                rm -rf "$O" && mkdir "$O"
                "$ANIM" skin "$F" --clip 0 --time "$T" --method dqs -o "$O/out.csv" > "$D/stdout" 2> "$D/stderr"
                rc=$?
                left=$(ls -A "$O")
                if [ $rc != 0 ] && [ -z "$left" ] && grep -q "^$F: ." "$D/stderr"; then
                    pass "$name refused"
                    note "  $(head -n 1 "$D/stderr")"
                else
                    fail "$name refused (exit $rc; stderr: '$(head -n 1 "$D/stderr")'; left: '$left')"
                fi
                continue
            elif [ $rc != 0 ]; then
                fail "$name (oracle)"
                explain "$D/err"
                continue
            fi
            # every backend at the first time, the default one after
            bes=auto
            [ "$T" = "$(calc "$DUR * 0.61")" ] && bes=$BACKENDS
            sname=$name # run_anim sets name (sh functions share variables)
            for be in $bes; do
                bname="$sname $be"
                run_anim "$bname" "$ANIM" skin "$F" --clip 0 --time "$T" --method $method --backend "$be" -o "$O/out.csv"
                case $? in
                0) cmp_skin "$bname" "$D/ref.csv" "$O/out.csv" ;;
                1) ;;
                *)  if [ "$be" != scalar ] && [ "$be" != auto ] && grep -qiE 'backend.*(cannot run|not available)' "$D/stderr"; then
                        skip "$bname ($(head -n 1 "$D/stderr"))"
                    else
                        fail "$bname (exit status)"
                        explain "$D/stderr"
                    fi ;;
                esac
            done
        done
    done
done

# every bad input: exit 2, "FILE: message" on stderr, no output file and nothing else left
for b in $BADFILES; do
    P="$BAD/$b"
    for cmd in info sample skin; do
        name="bad-$cmd $b"
        rm -rf "$O" && mkdir "$O"
        case $cmd in
        info) "$ANIM" info "$P" > "$D/stdout" 2> "$D/stderr" ;;
        sample) "$ANIM" sample "$P" --times 0 -o "$O/out.csv" > "$D/stdout" 2> "$D/stderr" ;;
        skin) "$ANIM" skin "$P" --time 0 -o "$O/out.csv" > "$D/stdout" 2> "$D/stderr" ;;
        esac
        rc=$?
        left=$(ls -A "$O")
        msg=$(head -n 1 "$D/stderr")
        case $msg in
        "$P: "?*) msgok=1 ;;
        *) msgok=0 ;;
        esac
        if [ $rc = 2 ] && [ $msgok = 1 ] && [ -z "$left" ]; then
            pass "$name"
            note "  $msg"
        else
            fail "$name (exit $rc, expected 2; stderr: '$msg'; left in the output directory: '$(printf '%s' "$left" | tr '\n' ' ')')"
        fi
    done
done

# the other outputs: PLY and OBJ hold every vertex of every mesh (as many as the CSV's rows)
# and the triangles; render writes a PNG of one 480 x 640 panel a time
F="$MODELS/X/BCN_Epileptic.X"
rm -rf "$O" && mkdir "$O"
if "$ANIM" skin "$F" --time 1 -o "$O/a.csv" && "$ANIM" skin "$F" --time 1 -o "$O/a.ply" &&
    "$ANIM" skin "$F" --time 1 -o "$O/a.obj"; then
    rows=$(($(wc -l < "$O/a.csv") - 1))
    plyv=$(sed -n 's/^element vertex //p' "$O/a.ply")
    plyf=$(sed -n 's/^element face //p' "$O/a.ply")
    plylines=$(($(wc -l < "$O/a.ply") - $(grep -n '^end_header' "$O/a.ply" | cut -d: -f1)))
    objv=$(grep -c '^v ' "$O/a.obj")
    objf=$(grep -c '^f ' "$O/a.obj")
    if [ "$rows" = 15378 ] && [ "$plyv" = "$rows" ] && [ "$objv" = "$rows" ] && [ "$plyf" = "$objf" ] &&
        [ "$plyf" = 5126 ] && [ "$plylines" = $((plyv + plyf)) ]; then
        pass "skin-ply-obj X/BCN_Epileptic.X ($rows vertices, $plyf triangles)"
    else
        fail "skin-ply-obj X/BCN_Epileptic.X (csv $rows, ply $plyv/$plyf ($plylines lines), obj $objv/$objf)"
    fi
else
    fail "skin-ply-obj X/BCN_Epileptic.X (exit status)"
fi
if "$ANIM" render "$F" --times 0,1.5,3 --no-progress -o "$O/r.png" 2> "$D/stderr" &&
    "$PY" - "$O/r.png" <<'PY'
import struct, sys
d = open(sys.argv[1], "rb").read(24)
ok = d[:8] == b"\x89PNG\r\n\x1a\n" and d[12:16] == b"IHDR" and struct.unpack(">II", d[16:24]) == (3 * 480, 640)
sys.exit(0 if ok else 1)
PY
then
    pass "render X/BCN_Epileptic.X (a 1440 x 640 PNG)"
else
    fail "render X/BCN_Epileptic.X"
    explain "$D/stderr"
fi
rm -rf "$O" && mkdir "$O"
if "$ANIM" render "$F" --times 0 -o "$O/r.jpg" 2> "$D/stderr"; then
    fail "render -o r.jpg (accepted)"
elif [ -z "$(ls -A "$O")" ]; then
    pass "render -o r.jpg refused, nothing written"
else
    fail "render -o r.jpg (left $(ls -A "$O"))"
fi

[ $fails = 0 ]
