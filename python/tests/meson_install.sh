#!/bin/sh
# `meson install` of the Python package, TAP output: the python-runtime install tag of this
# build into a scratch DESTDIR, then the package imported from there (not from the build tree).
# usage: meson_install.sh BUILD_DIR PYTHON
B=$1
PY=$2
D=$(mktemp -d "${TMPDIR:-/tmp}/qbinst.XXXXXX")
trap 'rm -rf "$D"' EXIT
meson install -C "$B" --no-rebuild --destdir "$D" --tags python-runtime >"$D/log" 2>&1
st=$?
[ $st = 0 ] && echo "ok 1 - meson install --tags python-runtime" || echo "not ok 1 - meson install --tags python-runtime ($(tail -n 2 "$D/log" | tr '\n' ' '))"
init=$(find "$D" -path '*/qbatch/__init__.py' | head -n 1)
site=$(dirname "$(dirname "$init")")
ls "$site"/qbatch/_qbatch*.so >/dev/null 2>&1 && echo "ok 2 - the extension is installed beside __init__.py" \
    || echo "not ok 2 - the extension is installed beside __init__.py (in $site: $(ls "$site/qbatch" 2>&1 | tr '\n' ' '))"
cd "$D" && PYTHONPATH="$site" "$PY" -c '
import sys, qbatch
assert qbatch.__file__.startswith(sys.argv[1]), qbatch.__file__
assert abs(float(qbatch.slerp([0, 0, 0, 1], [0, 0, 1, 0], 0.5)[3]) - 2 ** -0.5) < 3e-7
' "$site" >"$D/imp" 2>&1 && echo "ok 3 - the installed package imports and runs" \
    || echo "not ok 3 - the installed package imports and runs ($(tail -n 1 "$D/imp"))"
echo "1..3"
