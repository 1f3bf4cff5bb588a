# cmocka's own report format; tests/count_results.py reads it (per case) from meson's log
test_env = {}

checkasm = executable('checkasm', 'checkasm.c',
  dependencies : [qbatch_dep, qbt_dep, cmocka_dep, m_dep])
test('checkasm', checkasm, env : test_env, timeout : 900)

test_api = executable('test_api', 'test_api.c', dependencies : [qbt_dep, cmocka_dep, m_dep])
# the API and property tests run once per backend, forced through QBATCH_BACKEND (the CPU
# backends of the public enum: tests/support/meson.build)
foreach be : ['auto'] + qbt_cpu_backends
  test('api-' + be, test_api, env : test_env + {'QBATCH_BACKEND' : be})
endforeach

test_properties = executable('test_properties', 'test_properties.c',
  dependencies : [qbt_dep, cmocka_dep, m_dep])
foreach be : qbt_cpu_backends
  test('properties-' + be, test_properties, env : test_env + {'QBATCH_BACKEND' : be})
endforeach

# the strided interleaved forms against the SoA calls, on every backend (OpenCL: the staged path)
test_strided = executable('test_strided', 'test_strided.c', dependencies : [qbt_test_dep, m_dep])
test('strided', test_strided, env : test_env, timeout : 300)

# docs/accuracy.md's sweeps (run by hand: accuracy_sweep OP BACKEND N [fast])
executable('accuracy_sweep', 'accuracy_sweep.c', dependencies : [qbt_dep])
# the AoS entry points against converting to SoA and back (README's speed section)
executable('aos_vs_soa', 'aos_vs_soa.c', dependencies : [qbatch_dep, m_dep])

test_guard = executable('test_guard', 'test_guard.c', dependencies : [qbt_test_dep])
test('guard', test_guard, env : test_env, timeout : 300)

# Euler angles and rotation vectors through the API on every backend: all 24 sequences against
# rotation matrices, round trips, scipy's answers (tests/euler_scipy.h, from euler_scipy.py),
# identities and in-place calls (tests/test_euler.c); again on OpenCL's discrete-device path
test_euler = executable('test_euler', 'test_euler.c', dependencies : [qbt_test_dep, m_dep])
test('euler', test_euler, env : test_env, timeout : 300)

# concurrency: 16 threads on one context per backend (OpenCL included), mixed calls for
# QBT_STRESS_SECONDS (default 1 s) a backend, every output bit-identical to a single-threaded run
# (tests/test_stress.c); setup.sh runs it again under ThreadSanitizer. LeakSanitizer's own
# tracer can fail at exit under load, every case passed: lsan_retry.sh runs the program again
# for that error alone (a leak report still fails)
test_stress = executable('test_stress', 'test_stress.c', dependencies : [qbt_test_dep, thread_dep, m_dep])
test('stress', find_program('sh'), args : [files('lsan_retry.sh'), test_stress.full_path()], depends : test_stress,
  env : test_env + {'POCL_CACHE_DIR' : meson.current_build_dir() / 'pocl-cache'}, timeout : 300)

# the README's example compiles against the public header alone and runs
example = executable('example', '../docs/example.c', dependencies : [qbatch_dep])
test('readme-example', example)

if add_languages('cpp', required : false, native : false)
  header_cxx = executable('header_cxx', 'header_cxx.cpp', dependencies : [qbatch_dep])
  test('header-cxx', header_cxx)
endif

# ---- OpenCL backend (src/opencl, docs/opencl.md) ----------------------------------------------
# Failure behaviours, device choice, concurrent calls, cl_mem interop and stats; each failure
# mode runs in its own process, with the environment that provokes it. PoCL keeps its kernel
# cache in the build tree. The tests skip (not pass) where no OpenCL device exists.
# (they call OpenCL themselves: they link the loader, opencl_dep)
if have_opencl and opencl_dep.found()
  cl_cache_dir = meson.current_build_dir() / 'pocl-cache'
  cl_test_env = test_env + {'POCL_CACHE_DIR' : cl_cache_dir}
  test_opencl = executable('test_opencl', 'test_opencl.c',
    dependencies : [qbt_dep, cmocka_dep, opencl_dep, thread_dep],
    c_args : ['-DCL_TARGET_OPENCL_VERSION=120'])
  test('opencl', test_opencl, env : cl_test_env, timeout : 300)
  test('opencl-no-device', test_opencl, args : ['nodevice'],
    env : cl_test_env + {'OCL_ICD_VENDORS' : meson.current_build_dir() / 'no-icd-vendors'})
  test('opencl-bad-cache', test_opencl, args : ['badcache'],
    env : test_env + {'POCL_CACHE_DIR' : '/dev/null/pocl-cache'})
  test('opencl-bad-home', test_opencl, args : ['badhome'], env : test_env)
  # OpenCL against the CPU backends at n = 8e6 (docs/opencl.md's table); run by hand
  opencl_timing = executable('opencl_timing', 'opencl_timing.c', dependencies : [qbt_dep, m_dep])
  # every OpenCL object created is released (an LD_PRELOAD counter; valgrind cannot see these;
  # not under the sanitizers, whose runtime must come first)
  cl_leak_env = cl_test_env
  cl_leak_deps = []
  if get_option('b_sanitize') == 'none'
    cl_leak_shim = shared_module('cl_leak_shim', 'cl_leak_shim.c',
      dependencies : [opencl_dep, cc.find_library('dl', required : false)])
    cl_leak_env = cl_test_env + {'LD_PRELOAD' : cl_leak_shim.full_path()}
    cl_leak_deps = [cl_leak_shim]
    test('opencl-leaks', test_opencl, env : cl_leak_env, depends : cl_leak_deps, timeout : 300)
  endif
  test('euler-opencl-copy-path', test_euler, args : ['*opencl'],
    env : cl_test_env + {'QBATCH_OPENCL_FORCE_COPY' : '1'}, timeout : 300)
  # checkasm's OpenCL rows again, on the discrete-device path (staged copies, not zero-copy)
  test('opencl-copy-path', checkasm, args : ['--only=/opencl/'], depends : cl_leak_deps,
    env : cl_leak_env + {'QBATCH_OPENCL_FORCE_COPY' : '1'}, timeout : 900)
endif

# ---- animation: clips, sampling, local to model, palettes, LBS and DQS skinning -----------------
# One program a job (tests/test_<job>.c): every (case, backend) against a long-double oracle,
# tails, misaligned and guarded arrays, validation messages, the bent two-bone tube; backends
# missing here skip. A job with OpenCL cases runs them again on the discrete-device path
# (staged copies).
foreach job : [['clip', false], ['sample', true], ['l2m', true], ['palette', true], ['affine', true], ['blend', true],
               ['skin', true]]
  anim_exe = executable('test_' + job[0], 'test_' + job[0] + '.c', dependencies : [qbt_test_dep, m_dep])
  test('anim-' + job[0], anim_exe, env : test_env, timeout : 300)
  if have_opencl and job[1]
    test('anim-' + job[0] + '-opencl-copy-path', anim_exe, args : ['*opencl'],
      env : cl_test_env + {'QBATCH_OPENCL_FORCE_COPY' : '1'}, timeout : 300)
  endif
endforeach

# qbatch-bench's command line: options, formats (JSON against Google Benchmark's schema), the
# --compare exit status, bad input, --plot, calibration, --ab (tests/test_bench.py, TAP; tiny
# sizes, no timings; the build directory for --ab BUILD BUILD).
# bench/ is configured after tests/, so the binary is named by path (meson test builds first).
bench_python = find_program('python3', required : false)
if build_bench and bench_python.found()
  test('bench-cli', bench_python,
    args : [files('test_bench.py'), meson.project_build_root() / 'bench' / 'qbatch-bench',
            meson.project_build_root()],
    protocol : 'tap', timeout : 300)
endif

# qbatch-traj (tools/): round trips, closed-form trajectory, errors and the million-pose timing
if build_tools
  test('traj', find_program('sh'), args : [files('traj_test.sh'), qbatch_traj.full_path(),
    get_option('b_sanitize')], depends : qbatch_traj, timeout : 120)
endif

# tools/render.c (qbatch-anim render's drawing): cubes and quads drawn and read back with libpng,
# bad paths and arguments, non-finite inputs; only where libpng is found
if png_dep.found()
  render_test = executable('render_test', 'render_test.c', render_src,
    include_directories : include_directories('..'), dependencies : [cmocka_dep, png_dep, m_dep])
  test('render', render_test, env : test_env)
endif

# ---- assets: real files (glTF, FBX, X, BVH) against an independent oracle (tests/asset/) -----
# The oracle needs assimp itself, whether or not the library was built with the assets feature.
asset_assimp_dep = dependency('assimp', required : false)
if asset_assimp_dep.found()
  subdir('asset')
endif

# docs/skinning.md's per-frame example compiles against the public headers alone and runs
skinning_example = executable('skinning_example', '../docs/skinning_example.c', dependencies : [qbatch_dep])
test('skinning-example', skinning_example)
# the README's blending example likewise
blend_example = executable('blend_example', '../docs/blend_example.c', dependencies : [qbatch_dep, m_dep])
test('blend-example', blend_example)

# ---- assets (src/asset/, qbatch-anim): Debian's assimp-testmodels -------------------------------
# The loader's cases (tests/test_asset.c) skip where the models are not installed.
if have_assets
  test_asset = executable('test_asset', 'test_asset.c', dependencies : [qbatch_dep, cmocka_dep, m_dep])
  test('asset-load', test_asset, args : ['/usr/share/assimp/models'], env : test_env, timeout : 300)
endif

# ---- qbatch inside other builds (README, "Using qbatch from another build") -------------------
# subproject-debug: a debug parent project takes this tree as a subproject: it builds without
# warnings, without qbatch's tests and tools, with the kernels optimised (slerp within 1.2x of
# this build's, compared where this build is optimised and unsanitised)
slerp_time = executable('slerp_time', 'slerp_time.c', dependencies : [qbatch_dep, m_dep])
# (the parent build is unsanitised whatever this one is: the sanitised build leaves it to the
# release and clang builds, which run it with their own compilers)
if get_option('b_sanitize') == 'none'
  test('subproject-debug', find_program('sh'),
    args : [files('subproject_test.sh'), meson.project_source_root(), slerp_time.full_path(),
            cc.cmd_array()[0], get_option('optimization') == '3' ? 'yes' : 'no'],
    depends : slerp_time, timeout : 300)
endif
# cmake-consumer: `meson install` into a temporary DESTDIR, then a CMake project
# (find_package(qbatch), qbatch::qbatch) and a pkg-config build of tests/consumer.c; in the
# unsanitised builds (a consumer of a sanitised library would need the sanitiser's runtime
# linked first, which is the consumer's choice, not the package's)
if get_option('b_sanitize') == 'none'
  test('cmake-consumer', find_program('sh'),
    args : [files('consumer_test.sh'), meson.project_build_root(), meson.project_source_root(),
            get_option('prefix'), get_option('libdir'), cc.cmd_array()[0]],
    depends : libqbatch, protocol : 'tap', timeout : 120)
endif

# ---- the OpenCL loader, opened at run time (src/opencl/loader.c) -----------------------------
# libqbatch has no NEEDED entry for libOpenCL and qbatch.pc no OpenCL requirement; with the
# loader missing (QBATCH_OPENCL_LIBRARY naming a file that is not there) or not an OpenCL
# loader at all (libm), OPENCL is unavailable with a message saying why, in a program that
# links no OpenCL itself
if have_opencl
  test_cl_loader = executable('test_opencl_loader', 'test_opencl_loader.c', dependencies : [qbatch_dep])
  test('opencl-no-loader', test_cl_loader, args : ['missing'],
    env : {'QBATCH_OPENCL_LIBRARY' : '/nonexistent/libOpenCL.so.1',
           'LD_LIBRARY_PATH' : '/nonexistent'})
  test('opencl-not-a-loader', test_cl_loader, args : ['nosymbols'],
    env : {'QBATCH_OPENCL_LIBRARY' : 'libm.so.6'})
endif
# allocation failure: the k-th of libqbatch's allocations fails, k = 1, 2, ... through each
# call that allocates, until it succeeds (tests/alloc_fail_shim.c, an LD_PRELOAD library; not
# under the sanitizers, whose runtime must come first)
if get_option('b_sanitize') == 'none' and host_machine.system() == 'linux'
  alloc_fail_shim = shared_module('alloc_fail_shim', 'alloc_fail_shim.c',
    dependencies : [cc.find_library('dl', required : false), dependency('threads')])
  test_alloc_fail = executable('test_alloc_fail', 'test_alloc_fail.c',
    dependencies : [qbatch_dep, cc.find_library('dl', required : false)])
  test('alloc-fail', test_alloc_fail, args : ['/usr/share/assimp/models/glTF2/simple_skin/simple_skin.gltf'],
    env : (have_opencl ? cl_test_env : test_env) + {'LD_PRELOAD' : alloc_fail_shim.full_path()}, depends : alloc_fail_shim,
    protocol : 'tap', timeout : 300)
  if build_tools
    test('alloc-fail-tools', find_program('sh'),
      args : [files('alloc_fail_test.sh'), alloc_fail_shim.full_path(), qbatch_traj.full_path(),
              have_qbatch_anim ? qbatch_anim.full_path() : '',
              '/usr/share/assimp/models/glTF2/simple_skin/simple_skin.gltf'],
      depends : have_qbatch_anim ? [alloc_fail_shim, qbatch_traj, qbatch_anim] : [alloc_fail_shim, qbatch_traj],
      protocol : 'tap', timeout : 300)
  endif
endif
readelf = find_program('readelf', required : false)
if readelf.found() and get_option('default_library') != 'static'
  # the shared library exports qb_* alone, each at the version node QBATCH_0 (src/libqbatch.ver)
  test('exported-symbols', find_program('sh'),
    args : ['-c', 'syms=$("$1" --dyn-syms -W "$2" | awk \'$1 ~ /^[0-9]+:$/ && $5 != "LOCAL" && $7 != "UND" && $8 != "" {print $8}\' | grep -v "^QBATCH_0\(@@QBATCH_0\)\?$"); ' +
            'n=$(echo "$syms" | grep -c .); bad=$(echo "$syms" | grep -v "^qb_[a-z0-9_]*@@QBATCH_0$"); ' +
            'echo "$n exported symbols"; if [ -n "$bad" ]; then echo "FAIL: not qb_*@@QBATCH_0:"; echo "$bad"; exit 1; fi; ' +
            'if [ "$n" -lt 50 ]; then echo "FAIL: too few exported symbols"; exit 1; fi',
            'sh', readelf.full_path(), libqbatch.get_shared_lib().full_path()],
    depends : libqbatch)
  test('no-opencl-needed', find_program('sh'),
    args : ['-c', '"$1" -d "$2" | grep NEEDED; if "$1" -d "$2" | grep -q "NEEDED.*libOpenCL"; then ' +
            'echo "FAIL: libqbatch needs libOpenCL"; exit 1; fi; ' +
            'if grep -q "^Requires.*OpenCL" "$3"; then echo "FAIL: qbatch.pc requires OpenCL"; cat "$3"; exit 1; fi',
            'sh', readelf.full_path(), libqbatch.get_shared_lib().full_path(),
            meson.project_build_root() / 'meson-private' / 'qbatch.pc'],
    depends : libqbatch)
endif
subdir('fuzz') # libFuzzer harnesses (tests/fuzz/): clang builds only
