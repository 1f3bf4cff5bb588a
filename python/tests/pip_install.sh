#!/bin/sh
# `pip install --no-build-isolation .` from a copy of the source tree, TAP output
# (tests/count_results.py counts 'ok' / 'not ok' / '# SKIP'). The wheel is built by
# meson-python through the project's meson.build, installed into a scratch directory
# (--target: Debian's own python refuses installs into the system), imported from elsewhere,
# and checked to be self-contained: the extension needs no libqbatch.so and exports only its
# module's init function.
# usage: pip_install.sh SOURCE_DIR PYTHON
SRC=$1
PY=$2
D=$(mktemp -d "${TMPDIR:-/tmp}/qbpip.XXXXXX")
trap 'rm -rf "$D"' EXIT
n=0
ok() { n=$((n + 1)); echo "ok $n - $1"; }
notok() { n=$((n + 1)); echo "not ok $n - $1"; }
check() { if [ "$1" = 0 ]; then ok "$2"; else notok "$2"; fi; }

if ! "$PY" -c 'import mesonpy' 2>/dev/null || ! "$PY" -m pip --version >/dev/null 2>&1; then
    echo "ok 1 - pip install # SKIP $PY lacks pip or meson-python (apt-get install python3-pip python3-mesonpy)"
    exit 0
fi
# the tracked files only (no build directories), as a release tarball would hold them
mkdir "$D/src"
(cd "$SRC" && tar cf - --exclude='./build*' --exclude='./.git' --exclude='./.mesonpy*' .) | (cd "$D/src" && tar xf -)
(cd "$D/src" && "$PY" -m pip wheel --no-build-isolation --no-deps --no-index -w "$D/wheel" . >"$D/log" 2>&1)
st=$?
check $st "pip wheel --no-build-isolation . builds a wheel$( [ $st = 0 ] || printf ' (%s)' "$(tail -n 3 "$D/log" | tr '\n' ' ')")"
whl=$(ls "$D"/wheel/qbatch-*.whl 2>/dev/null | head -n 1)
"$PY" -m pip install --no-deps --no-index --target "$D/site" "$whl" >>"$D/log" 2>&1
check $? "the wheel installs"
cd "$D"
PYTHONPATH="$D/site" "$PY" -c '
import numpy as np, qbatch, sys
assert qbatch.__file__.startswith(sys.argv[1]), qbatch.__file__
q = qbatch.slerp([0, 0, 0, 1], [0, 0, 1, 0], 0.5)
assert np.allclose(q, [0, 0, 2 ** -0.5, 2 ** -0.5], atol=3e-7), q
assert qbatch.backends()[-1] in ("scalar", "opencl")
' "$D/site" >"$D/imp" 2>&1
check $? "the installed package imports and interpolates ($(tail -n 1 "$D/imp"))"
ext=$(ls "$D"/site/qbatch/_qbatch*.so 2>/dev/null | head -n 1)
if command -v ldd >/dev/null && [ -n "$ext" ]; then
    ! ldd "$ext" | grep -q libqbatch
    check $? "the extension links qbatch in (no libqbatch.so needed)"
else
    ok "the extension links qbatch in # SKIP no ldd"
fi
if command -v nm >/dev/null && [ -n "$ext" ]; then
    syms=$(nm -D --defined-only "$ext" | awk '{print $3}' | grep -v '^_' | tr '\n' ' ')
    [ "$syms" = "PyInit__qbatch " ]
    check $? "the extension exports only PyInit__qbatch (got: $syms)"
else
    ok "the extension exports only PyInit__qbatch # SKIP no nm"
fi
echo "1..$n"
