project('qbatch', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>= 1.0.0',
  default_options : ['c_std=c17', 'buildtype=release', 'warning_level=2',
                     'default_library=both', 'b_ndebug=if-release'])

cc = meson.get_compiler('c')
# FMAs are written out where the maths wants them; the compiler must not add others, so each
# backend's rounding is what its source says (and the reference is portable).
add_project_arguments('-ffp-contract=off', '-D_GNU_SOURCE', language : 'c')
# a kernel silences one of gcc's warnings by name; clang does not know that name
add_project_arguments(cc.get_supported_arguments('-Wno-unknown-warning-option'), language : 'c')

m_dep = cc.find_library('m', required : false)
thread_dep = dependency('threads')
omp_dep = dependency('openmp', required : get_option('openmp'))

inc = include_directories('include')

# tests, bench and tools (meson_options.txt): 'auto' builds them at the top level only, so a
# parent build that takes qbatch as a subproject needs none of their dependencies (cmocka, ...)
want = {}
foreach part : ['tests', 'bench', 'tools']
  want += {part : get_option(part) == 'true' or (get_option(part) == 'auto' and not meson.is_subproject())}
endforeach
build_tests = want['tests']
build_bench = want['bench']
build_tools = want['tools']

subdir('src')
subdir('tools')
subdir('python')

install_headers('include/qbatch/qbatch.h', subdir : 'qbatch')
install_data('LICENSE', install_dir : get_option('datadir') / 'doc' / 'qbatch')
install_headers('include/qbatch/qbatch_anim.h', 'include/qbatch/qbatch_asset.h', subdir : 'qbatch')
pkg = import('pkgconfig')
pkg.generate(libqbatch, name : 'qbatch', filebase : 'qbatch',
  description : 'Batch quaternion SLERP, NLERP and rotation over SoA data (scalar, SSE4.1, AVX2, AVX-512, OpenCL)')
meson.override_dependency('qbatch', qbatch_dep)

# CMake package (README, "Using qbatch from another build"): find_package(qbatch) gives the
# imported target qbatch::qbatch, paths relative to the installed file (a DESTDIR or a moved
# prefix keeps working). ELF naming of the shared library (libqbatch.so.MAJOR...).
cmake_rel = {}
foreach name, dir : {'lib' : get_option('libdir'), 'inc' : get_option('includedir')}
  rel = dir.startswith(get_option('prefix') + '/') ? dir.replace(get_option('prefix') + '/', '') : dir
  cmake_rel += {name : rel.startswith('/') ? rel : '${_qbatch_prefix}/' + rel}
endforeach
cmake_up = []
foreach c : (get_option('libdir').replace(get_option('prefix') + '/', '') / 'cmake' / 'qbatch').split('/')
  cmake_up += '..'
endforeach
version_parts = meson.project_version().split('.')
cmake_conf = configuration_data({
  'UP' : '/'.join(cmake_up),
  'LIB_PATH' : cmake_rel['lib'],
  'INCLUDE_PATH' : cmake_rel['inc'],
  'LIBFILE' : 'libqbatch.so.' + meson.project_version(),
  'SONAME' : 'libqbatch.so.' + version_parts[0],
  'VERSION' : meson.project_version(),
  'MAJOR' : version_parts[0],
  'MINOR' : version_parts[1],
  'SIZEOF_VOID_P' : cc.sizeof('void *'),
})
cmake_dir = get_option('libdir') / 'cmake' / 'qbatch'
configure_file(input : 'cmake/qbatchConfig.cmake.in', output : 'qbatchConfig.cmake',
  configuration : cmake_conf, install_dir : cmake_dir)
configure_file(input : 'cmake/qbatchConfigVersion.cmake.in', output : 'qbatchConfigVersion.cmake',
  configuration : cmake_conf, install_dir : cmake_dir)

if build_tests or build_bench
  subdir('tests/support')
endif
if build_tests
  subdir('tests')
endif
if build_bench
  subdir('bench')
endif

summary({'x86 SIMD backends' : have_simd,
         'OpenCL backend' : have_opencl,
         'OpenMP threads' : omp_dep.found(),
         'assets (assimp)' : have_assets,
         'tests, bench, tools' : '@0@, @1@, @2@'.format(build_tests, build_bench, build_tools)},
        section : 'qbatch')
