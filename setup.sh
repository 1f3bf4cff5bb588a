#!/usr/bin/env bash
# qbatch's one entry point on a fresh Debian 12 machine: installs what is missing (as root, from
# Debian's archive), configures and builds with meson, then runs the main job.
#
#   ./setup.sh bench [qbatch-bench options]   build, then run the benchmark (default suite)
#   ./setup.sh test                           build, then run the whole test suite: the release
#                                             build, an ASan+UBSan build, a clang build and
#                                             the stress test under ThreadSanitizer;
#                                             last line 'N passed, N failed, N skipped'
#   ./setup.sh build                          install and build only
set -euo pipefail
cd "$(dirname "$0")"

# Why each package is here: README.md, "Dependencies".
PKGS_BUILD=(meson ninja-build gcc g++ pkg-config python3 libc6-dev libpng-dev libassimp-dev python3-dev python3-numpy)
PKGS_OPENCL=(ocl-icd-opencl-dev opencl-headers pocl-opencl-icd clinfo)
PKGS_TEST=(libcmocka-dev libbenchmark-tools python3-scipy python3-pytest python3-mesonpy python3-pip patchelf clang
           assimp-testmodels cmake)
PKGS_BENCH=(gnuplot-nox libcglm-dev libeigen3-dev)

ensure_packages() {
    local missing=() p
    for p in "$@"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
    done
    [ ${#missing[@]} -eq 0 ] && return 0
    if [ "$(id -u)" -ne 0 ]; then
        echo "setup.sh: missing Debian packages: ${missing[*]}" >&2
        echo "setup.sh: run as root, or: sudo apt-get install ${missing[*]}" >&2
        exit 1
    fi
    echo "setup.sh: installing ${missing[*]}" >&2
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >&2
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
}

configure() { # dir, meson options...
    local dir=$1
    shift
    if [ -f "$dir/build.ninja" ]; then
        meson setup --reconfigure "$dir" "$@" >/dev/null
    else
        meson setup "$dir" "$@" >/dev/null
    fi
}

# PoCL compiles kernels into a cache; keep it inside the build tree (writable, and shared by
# the test runs) unless the caller chose one.
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$PWD/build/pocl-cache}
mkdir -p "$POCL_CACHE_DIR"

cmd=${1:-}
[ $# -gt 0 ] && shift
case "$cmd" in
bench)
    ensure_packages "${PKGS_BUILD[@]}" "${PKGS_OPENCL[@]}" "${PKGS_TEST[@]}" "${PKGS_BENCH[@]}"
    configure build --buildtype=release -Dassets=enabled
    ninja -C build >&2
    exec ./build/bench/qbatch-bench "$@"
    ;;
build)
    ensure_packages "${PKGS_BUILD[@]}" "${PKGS_OPENCL[@]}" "${PKGS_TEST[@]}" "${PKGS_BENCH[@]}"
    configure build --buildtype=release -Dassets=enabled
    ninja -C build
    ;;
test)
    ensure_packages "${PKGS_BUILD[@]}" "${PKGS_OPENCL[@]}" "${PKGS_TEST[@]}" "${PKGS_BENCH[@]}"
    configure build --buildtype=release -Dassets=enabled
    ninja -C build
    meson test -C build --print-errorlogs --num-processes 2 || true
    # the same suite under AddressSanitizer and UndefinedBehaviorSanitizer
    configure build-san --buildtype=debugoptimized -Dassets=enabled -Db_sanitize=address,undefined \
        -Db_lundef=false -Dc_args=-fno-sanitize-recover=all -Dcpp_args=-fno-sanitize-recover=all \
        -Dbench=false -Dpython=disabled
    ninja -C build-san
    ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} \
    LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/lsan.supp:print_suppressions=0} \
        meson test -C build-san --print-errorlogs --num-processes 2 --timeout-multiplier 3 || true
    # the same suite built by clang (the library must build and pass with either compiler)
    CC=clang CXX=clang++ configure build-clang --buildtype=release -Dassets=enabled -Dbench=false
    ninja -C build-clang
    meson test -C build-clang --print-errorlogs --num-processes 2 || true
    # the stress test (16 threads on one context) under ThreadSanitizer: a debug build of that
    # test alone, OpenMP off (libgomp is not instrumented), PoCL's kernels from the release
    # build's cache
    configure build-tsan --buildtype=debug -Db_sanitize=thread -Dopenmp=disabled -Disas=avx2 \
        -Dassets=disabled -Dbench=false -Dtools=false -Dpython=disabled
    ninja -C build-tsan tests/test_stress
    mkdir -p build-tsan/tests/pocl-cache
    cp -r build/tests/pocl-cache/. build-tsan/tests/pocl-cache/ 2>/dev/null || true
    meson test -C build-tsan --no-rebuild --print-errorlogs stress || true
    echo
    echo "release build, ASan+UBSan build, clang build and ThreadSanitizer stress (per test case):"
    exec python3 tests/count_results.py build build-san build-clang build-tsan
    ;;
*)
    sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'
    [ -z "$cmd" ] && exit 2
    echo "setup.sh: unknown command '$cmd' (use bench, test or build)" >&2
    exit 2
    ;;
esac
