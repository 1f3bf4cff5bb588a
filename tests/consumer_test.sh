#!/bin/sh
# The installed library as other builds find it (README, "Using qbatch from another build"):
# `meson install` into a temporary DESTDIR, then tests/consumer.c built by a CMake project
# (find_package(qbatch 0.1 REQUIRED), qbatch::qbatch) and by pkg-config's flags, and run.
# TAP; a consumer whose tool (cmake, pkg-config) is missing is skipped.
#
#   consumer_test.sh BUILD_ROOT SOURCE_ROOT PREFIX LIBDIR CC
set -u
build=$1 src=$2 prefix=$3 libdir=$4 cc=$5
case $libdir in /*) ;; *) libdir=$prefix/$libdir ;; esac
tmp=$(mktemp -d "${TMPDIR:-/tmp}/qbatch-consumer.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
dest=$tmp/dest
echo "1..4"
if ! DESTDIR=$dest meson install -C "$build" --no-rebuild --quiet >"$tmp/install.log" 2>&1; then
    sed 's/^/# /' "$tmp/install.log"
    echo "not ok 1 - meson install into DESTDIR"
    for k in 2 3 4; do echo "not ok $k - nothing installed to consume"; done
    exit 0
fi
echo "ok 1 - meson install into DESTDIR (qbatchConfig.cmake, qbatchConfigVersion.cmake, qbatch.pc)"
for f in "$dest$libdir/cmake/qbatch/qbatchConfig.cmake" "$dest$libdir/cmake/qbatch/qbatchConfigVersion.cmake" \
         "$dest$libdir/pkgconfig/qbatch.pc"; do
    [ -f "$f" ] || echo "# missing: $f"
done

if command -v cmake >/dev/null 2>&1; then
    mkdir -p "$tmp/cmake"
    cp "$src/tests/consumer.c" "$tmp/cmake/"
    cat > "$tmp/cmake/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.13)
project(qbatch_consumer C)
if(NOT QB_WANT)
  set(QB_WANT 0.1)
endif()
find_package(qbatch ${QB_WANT} REQUIRED)
add_executable(consumer consumer.c)
target_link_libraries(consumer PRIVATE qbatch::qbatch m)
CMAKE
    if CC=$cc cmake -S "$tmp/cmake" -B "$tmp/cmake/build" -DCMAKE_PREFIX_PATH="$dest$prefix" \
            >"$tmp/cmake.log" 2>&1 \
        && cmake --build "$tmp/cmake/build" >>"$tmp/cmake.log" 2>&1 \
        && LD_LIBRARY_PATH=$dest$libdir "$tmp/cmake/build/consumer" >>"$tmp/cmake.log" 2>&1; then
        grep "^qbatch" "$tmp/cmake.log" | sed 's/^/# /'
        echo "ok 2 - CMake: find_package(qbatch 0.1 REQUIRED), qbatch::qbatch, built and run"
    else
        sed 's/^/# /' "$tmp/cmake.log"
        echo "not ok 2 - CMake: find_package(qbatch 0.1 REQUIRED), qbatch::qbatch, built and run"
    fi
    # a version this package does not satisfy is refused
    if CC=$cc cmake -S "$tmp/cmake" -B "$tmp/cmake/build9" -DCMAKE_PREFIX_PATH="$dest$prefix" -DQB_WANT=9.0 \
            >"$tmp/cmake9.log" 2>&1; then
        echo "not ok 3 - CMake: find_package(qbatch 9.0) refused"
    else
        echo "ok 3 - CMake: find_package(qbatch 9.0) refused"
    fi
else
    echo "ok 2 - CMake consumer # SKIP cmake not found"
    echo "ok 3 - CMake version check # SKIP cmake not found"
fi

if command -v pkg-config >/dev/null 2>&1; then
    if flags=$(PKG_CONFIG_PATH=$dest$libdir/pkgconfig PKG_CONFIG_SYSROOT_DIR=$dest \
               pkg-config --cflags --libs qbatch 2>"$tmp/pc.log") \
        && $cc "$src/tests/consumer.c" -o "$tmp/consumer-pc" $flags -lm >>"$tmp/pc.log" 2>&1 \
        && LD_LIBRARY_PATH=$dest$libdir "$tmp/consumer-pc" >>"$tmp/pc.log" 2>&1; then
        echo "# pkg-config --cflags --libs qbatch: $flags"
        echo "ok 4 - pkg-config: built and run"
    else
        sed 's/^/# /' "$tmp/pc.log"
        echo "not ok 4 - pkg-config: built and run"
    fi
else
    echo "ok 4 - pkg-config consumer # SKIP pkg-config not found"
fi
