# The extension qbatch._qbatch (_qbatch.c) with libqbatch's static archive linked in, and the
# TUM reader and output files shared with qbatch-traj (tools/tum.c, tools/outfile.c). Only
# PyInit__qbatch is exported: qbatch's own symbols stay inside the module.
qbatch_ext = py.extension_module('_qbatch', '_qbatch.c', '../../tools/tum.c', '../../tools/outfile.c',
  include_directories : [inc, include_directories('../../tools', numpy_inc.stdout().strip())],
  c_args : cc.get_supported_arguments('-Wno-missing-field-initializers', '-Wno-cast-function-type'),
  link_with : libqbatch.get_static_lib(),
  link_args : cc.get_supported_link_arguments('-Wl,--exclude-libs,ALL'),
  dependencies : [py_dep, m_dep],
  install : true, install_tag : 'python-runtime', subdir : 'qbatch')

# the pure-Python files, beside the extension in the build tree and installed with it
py_sources = files('__init__.py', 'bench.py')
fs = import('fs')
foreach f : ['__init__.py', 'bench.py']
  fs.copyfile(f)
endforeach
py.install_sources(py_sources, subdir : 'qbatch')
