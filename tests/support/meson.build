# Oracles, error bounds and input generators shared by the tests and qbatch-bench.
qbt_lib = static_library('qbt', 'qbt.c', dependencies : [qbatch_dep, m_dep])
qbt_dep = declare_dependency(link_with : qbt_lib, include_directories : include_directories('..'),
  dependencies : qbatch_dep)

# The backend names of the qb_backend enum, read from the public header at configure time
# (backends.py): the CPU ones a test forces through QBATCH_BACKEND. fs.read makes an edit of
# the header or of the script reconfigure.
fs = import('fs')
qbatch_h = meson.project_source_root() / 'include' / 'qbatch' / 'qbatch.h'
fs.read(qbatch_h)
fs.read('backends.py')
qbt_cpu_backends = run_command(find_program('python3'), files('backends.py'), qbatch_h, '--cpu',
  check : true).stdout().strip().split('\n')

# cmocka groups with one case per backend (cases.c), and the animation tests' helpers (anim.c)
if build_tests
  cmocka_dep = dependency('cmocka')
  qbt_test_lib = static_library('qbt_test', 'cases.c', 'anim.c',
    dependencies : [qbt_dep, cmocka_dep, m_dep])
  qbt_test_dep = declare_dependency(link_with : qbt_test_lib, dependencies : [qbt_dep, cmocka_dep])
endif
