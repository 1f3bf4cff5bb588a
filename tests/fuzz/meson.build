# ---- libFuzzer harnesses (tests/fuzz/): the TUM reader, the public API, the command lines of
# the tools (tools/cli.c) and of the bench (bench/args.c), and the asset layer -----------------
# Built only where the compiler is clang and links -fsanitize=fuzzer (the clang build of
# ./setup.sh test); the other builds skip this directory silently. The harnesses themselves
# always run under ASan and UBSan; for the library's code under them too, and its coverage,
# configure with -Db_sanitize=address,undefined -Dc_args=-fsanitize=fuzzer-no-link
# (tests/fuzz/run.sh says how to fuzz for longer).
# Each test fuzzes for a bounded time from the seed corpus (tests/fuzz/corpus/<harness>/, read
# only: new inputs go to a scratch directory in the build tree, the first corpus directory
# given) and fails on any crash, sanitizer report or broken invariant (libFuzzer exits
# non-zero). Together they take about a minute.
fuzz_flag = '-fsanitize=fuzzer'
if cc.get_id() == 'clang' and cc.links('''
    #include <stddef.h>
    #include <stdint.h>
    int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }''',
    args : [fuzz_flag], name : 'libFuzzer (-fsanitize=fuzzer)')
  # the harnesses (and tools/tum.c, compiled into fuzz_tum) under ASan and UBSan even in an
  # unsanitised build; the library's own kernels are caught by fuzz_api's guard pages there
  fuzz_args = get_option('b_sanitize') == 'none' ? [fuzz_flag + ',address,undefined', '-fno-sanitize-recover=undefined'] : [fuzz_flag]
  fuzz_tum = executable('fuzz_tum', 'fuzz_tum.c', '../../tools/tum.c',
    include_directories : include_directories('../..'),
    c_args : fuzz_args, link_args : fuzz_args, dependencies : [m_dep])
  fuzz_api = executable('fuzz_api', 'fuzz_api.c',
    c_args : fuzz_args, link_args : fuzz_args, dependencies : [qbatch_dep, m_dep])
  fuzz_cli = executable('fuzz_cli', 'fuzz_cli.c', '../../tools/cli.c',
    include_directories : include_directories('../..'),
    c_args : fuzz_args, link_args : fuzz_args, dependencies : [qbatch_dep, m_dep])
  # qbatch-bench's command line (bench/args.c) with small stand-ins for the peers and the
  # backends' reasons (the benchmark itself need not be built: the clang build leaves it out)
  fuzz_bench_args = executable('fuzz_bench_args', 'fuzz_bench_args.c', '../../bench/args.c',
    include_directories : include_directories('../..', '../../tests', '../../tools'),
    c_args : fuzz_args, link_args : fuzz_args, dependencies : [qbatch_dep, qbt_dep, m_dep])
  fuzz_sh = find_program('sh')
  if have_assets
    # the asset layer through assimp: the seed corpus replayed (regression mode), since a
    # bounded exploration would stop on assimp's own crashes (tests/fuzz/run.sh explores)
    fuzz_asset = executable('fuzz_asset', 'fuzz_asset.c',
      c_args : fuzz_args, link_args : fuzz_args, dependencies : [qbatch_dep, m_dep])
    test('fuzz-asset', fuzz_sh,
      args : ['-c', 'exec "$1" -runs=0 "$2"/*', 'sh', fuzz_asset.full_path(),
              meson.current_source_dir() / 'corpus' / 'fuzz_asset'],
      env : {'UBSAN_OPTIONS' : 'halt_on_error=1:abort_on_error=1:print_stacktrace=1',
             'ASAN_OPTIONS' : 'detect_leaks=1',
             # assimp's readers leak when they give up on a file (its own allocations)
             'LSAN_OPTIONS' : 'suppressions=' + meson.project_source_root() / 'tests' / 'lsan.supp' +
                              ':print_suppressions=0'},
      depends : fuzz_asset, timeout : 120, suite : 'fuzz')
  endif
  # [harness, executable, seconds, extra flags]
  foreach h : [['fuzz_tum', fuzz_tum, '20', ''], ['fuzz_api', fuzz_api, '25', ''], ['fuzz_cli', fuzz_cli, '10', ''],
               ['fuzz_bench_args', fuzz_bench_args, '10', ' -close_fd_mask=2']]
    scratch = meson.current_build_dir() / h[0] + '-scratch'
    # mkdir the scratch dir, then libFuzzer: -max_total_time bounds it, -seed makes it
    # repeatable, -print_final_stats for the log; crash files land in the scratch dir
    test(h[0].replace('_', '-'), fuzz_sh,
      args : ['-c', 'rm -rf "$1" && mkdir -p "$1" && exec "$2" -max_total_time=' + h[2] + h[3] +
              ' -seed=1 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 ' +
              '-artifact_prefix="$1/" "$1" "$3"',
              'sh', scratch, h[1].full_path(), meson.current_source_dir() / 'corpus' / h[0]],
      env : {'UBSAN_OPTIONS' : 'halt_on_error=1:abort_on_error=1:print_stacktrace=1'},
      depends : h[1], timeout : 120, suite : 'fuzz')
  endforeach
endif
