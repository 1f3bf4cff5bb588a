# The Python package qbatch (python/qbatch/): a C extension on the CPython and numpy C APIs,
# with qbatch linked in statically (one self-contained module, in the build tree as after
# `meson install` or `pip install .`), plus its pure-Python files. The build tree's
# python/ directory is importable: PYTHONPATH=build/python python3 -c 'import qbatch'.
want_python = get_option('python')
if meson.is_subproject() and want_python.auto()
  want_python = want_python.disable_auto_if(true)
endif
py = import('python').find_installation(required : want_python)
have_python = false
if py.found()
  py_dep = py.dependency(required : want_python)
  numpy_inc = run_command(py, '-c', 'import numpy; print(numpy.get_include())', check : false)
  if py_dep.found() and numpy_inc.returncode() == 0
    have_python = true
  elif want_python.enabled()
    error('python: numpy is not importable by ' + py.full_path() + ' (Debian: apt-get install python3-numpy)')
  endif
endif

if have_python
  subdir('qbatch')

  # pytest over every backend (python/tests/), TAP lines counted by tests/count_results.py;
  # needs pytest and scipy (the comparisons), else the test is not defined and meson says why
  py_test_mods = run_command(py, '-c', 'import pytest, scipy', check : false)
  if build_tests and py_test_mods.returncode() == 0
    py_env = environment()
    py_env.set('PYTHONPATH', meson.current_build_dir())
    py_env.set('PYTHONDONTWRITEBYTECODE', '1')
    if build_tools
      py_env.set('QBATCH_TRAJ', qbatch_traj.full_path())
    endif
    test('python', py, args : ['-m', 'pytest', '-q', '-p', 'no:cacheprovider', meson.current_source_dir() / 'tests'],
      env : py_env, depends : [qbatch_ext] + (build_tools ? [qbatch_traj] : []), timeout : 300)
    # pip install --no-build-isolation . (meson-python): a full build of the library, so
    # only in the gcc release configuration (the wheel is built by the default compiler)
    if get_option('b_sanitize') == 'none' and get_option('buildtype') == 'release' and cc.get_id() == 'gcc'
      test('python-pip-install', find_program('sh'),
        args : [files('tests/pip_install.sh'), meson.project_source_root(), py.full_path()],
        protocol : 'tap', timeout : 900)
    endif
    if get_option('b_sanitize') == 'none'
      test('python-meson-install', find_program('sh'),
        args : [files('tests/meson_install.sh'), meson.project_build_root(), py.full_path()],
        depends : qbatch_ext, protocol : 'tap', timeout : 120)
    endif
    test('python-bench-quick', py, args : ['-m', 'qbatch.bench', '--quick'], env : py_env,
      depends : qbatch_ext, timeout : 120)
  elif build_tests
    message('python tests: not defined (' + py.full_path() + ' lacks pytest or scipy: apt-get install python3-pytest python3-scipy)')
  endif
endif
