# Oracles, error bounds and input generators shared by the tests and qbatch-bench.
qbt_lib = static_library('qbt', 'qbt.c', dependencies : [qbatch_dep, m_dep])
qbt_dep = declare_dependency(link_with : qbt_lib, include_directories : include_directories('..'),
  dependencies : qbatch_dep)
