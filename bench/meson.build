# qbatch-bench: the benchmark engine (see docs/bench.md). Peers (comparators from other
# libraries) are built when found: -Dpeers=auto|enabled|disabled. They live here only, never
# in the library.

bench_src = files('main.c', 'args.c', 'suite.c', 'data.c', 'timer.c', 'roof.c', 'machine.c', 'compare.c',
                  'report_table.c', 'report_csv.c', 'report_json.c', 'plot.c', 'progress.c', 'cpustat.c',
                  'ab.c', 'ab_stats.c', 'report_ab.c',
                  'suite_skinning.c', 'suite_asset.c', 'isa_rates.c', 'peers/peers.c', 'peers/liegroup.c',
                  '../tools/outfile.c')
bench_args = [
  '-DQB_BENCH_COMPILER="@0@ @1@"'.format(cc.get_id(), cc.version()),
  '-DQB_BENCH_BUILDTYPE="@0@"'.format(get_option('buildtype')),
  '-DQB_BENCH_FLAGS="@0@"'.format(' '.join(['-std=' + get_option('c_std'), '-O' + get_option('optimization'),
                                              '-ffp-contract=off'] + get_option('c_args'))),
]
bench_deps = [qbatch_dep, qbt_dep, m_dep, omp_dep]

peers_opt = get_option('peers')
peer_summary = []
if not peers_opt.disabled()
  cglm_dep = dependency('cglm', required : false)
  if not cglm_dep.found() and cc.has_header('cglm/cglm.h')
    cglm_dep = declare_dependency()
  endif
  if peers_opt.enabled() and not cglm_dep.found()
    error('-Dpeers=enabled: cglm not found (Debian: libcglm-dev)')
  endif
  if cglm_dep.found()
    bench_src += files('peers/cglm.c')
    bench_args += '-DQB_BENCH_HAVE_CGLM'
    bench_deps += cglm_dep
    peer_summary += 'cglm'
  endif

  have_cpp = add_languages('cpp', required : peers_opt.enabled(), native : false)
  eigen_dep = have_cpp ? dependency('eigen3', required : peers_opt) : dependency('', required : false)
  if have_cpp and eigen_dep.found()
    bench_src += files('peers/eigen.cpp')
    bench_args += '-DQB_BENCH_HAVE_EIGEN'
    bench_deps += eigen_dep
    peer_summary += 'eigen'
  endif
endif
peer_summary += 'lie (built in)'

qbatch_bench = executable('qbatch-bench', bench_src,
  c_args : bench_args,
  cpp_args : ['-DEIGEN_NO_DEBUG'],
  include_directories : include_directories('..', '../tests', '../tools'),
  dependencies : bench_deps,
  install : true)

summary({'qbatch-bench peers' : ' '.join(peer_summary)}, section : 'qbatch')
