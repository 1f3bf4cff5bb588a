# libqbatch: the API layers, the C reference, one build of src/simd/ per ISA, and OpenCL.

core_src = files('api.c', 'check.c', 'context.c', 'dispatch.c', 'error.c', 'euler_seq.c', 'exec_cpu.c', 'strided.c', 'api_strided.c',
                 'ops.c', 'parallel.c',
                 'anim/affine.c', 'anim/blend.c', 'anim/checks.c', 'anim/clip.c', 'anim/l2m.c', 'anim/palette.c', 'anim/sample.c',
                 'anim/skin.c', 'anim/spline.c')
ref_src = files('ref/convert.c', 'ref/euler.c', 'ref/nlerp.c', 'ref/quat_mul.c', 'ref/rotate.c', 'ref/rotvec.c',
                'ref/slerp.c', 'ref/table.c',
                'ref/anim_table.c', 'ref/blend.c', 'ref/l2m.c', 'ref/l2m_affine.c', 'ref/sample.c', 'ref/skin.c', 'ref/spline.c')

lib_args = ['-DQB_BUILDING_LIBRARY']
# As a subproject, the library is built optimised whatever the parent's buildtype: a parent's
# debug build (-O0) would otherwise leave every kernel unoptimised (README, "Using qbatch from
# another build"). Built on its own, the buildtype chosen applies (a debug build to step through).
lib_override = meson.is_subproject() ? ['optimization=3'] : []
isa_libs = []

# Every ISA compiles the same kernel sources with its own flags (src/simd/vec.h); the sources
# come in groups that take extra flags of their own. Every flag passes through
# cc.get_supported_arguments, so a compiler without one (clang has no -fsched-pressure)
# builds the same sources without it.
isa_flags = {
  'sse41' : ['-msse4.1'],
  'avx2' : ['-mavx2', '-mfma'],
  'avx512' : ['-mavx512f', '-mavx512vl', '-mavx512dq', '-mavx512bw', '-mfma'],
}
kernel_groups = {
  # long FMA chains: gcc's pre-allocation scheduler (-fschedule-insns, register-pressure aware)
  # interleaves independent chains
  'latency' : {
    'sources' : files('simd/convert.c', 'simd/euler.c', 'simd/nlerp.c', 'simd/quat_mul.c',
                      'simd/rotate.c', 'simd/rotvec.c', 'simd/screen.c', 'simd/slerp.c', 'simd/table.c',
                      'simd/anim/affine.c', 'simd/anim/blend.c', 'simd/anim/l2m.c', 'simd/anim/sample.c', 'simd/anim/skin_dqs.c',
                      'simd/anim/table.c'),
    'flags' : ['-fschedule-insns', '-fsched-pressure'],
  },
  # bound by its loads: that scheduler orders them worse than the default (docs/skinning.md)
  'loads' : {
    'sources' : files('simd/anim/skin_lbs.c'),
    'flags' : [],
  },
}
# Every kernel starts on a cache line, so where its loops fall in the decoders' 64-byte windows
# depends on the kernel alone, not on what the linker placed before it.
kernel_flags = cc.get_supported_arguments('-falign-functions=64')
have_simd = host_machine.cpu_family() in ['x86_64', 'x86'] and not get_option('simd').disabled()
if have_simd
  foreach isa, flags : isa_flags
    if isa not in get_option('isas')
      continue
    endif
    isa_args = (cc.get_supported_arguments(flags, checked : 'require') + kernel_flags
                + ['-DQB_ISA_' + isa.to_upper()])
    foreach group, g : kernel_groups
      isa_libs += static_library('qbatch_@0@_@1@'.format(isa, group), g['sources'],
        c_args : lib_args + isa_args + cc.get_supported_arguments(g['flags']),
        include_directories : inc, pic : true, gnu_symbol_visibility : 'hidden', override_options : lib_override)
    endforeach
  endforeach
  lib_args += '-DQB_HAVE_X86_SIMD'
  foreach isa : get_option('isas')
    lib_args += '-DQB_HAVE_' + isa.to_upper()
  endforeach
endif

# OpenCL: its headers at build time only; the ICD loader (libOpenCL.so.1) is opened at run time
# (src/opencl/loader.c), so libqbatch links no OpenCL and loads where none is installed.
# opencl_dep (the loader) is for the tests that call OpenCL themselves.
opencl_dep = dependency('OpenCL', required : false)
# the headers' folder as a plain flag: a partial_dependency of the loader would still put
# OpenCL into qbatch.pc's Requires.private
opencl_cflags = []
if opencl_dep.found() and opencl_dep.type_name() == 'pkgconfig'
  opencl_incdir = opencl_dep.get_variable(pkgconfig : 'includedir', default_value : '')
  if opencl_incdir not in ['', '/usr/include']
    opencl_cflags += '-I' + opencl_incdir
  endif
endif
opencl_headers_dep = declare_dependency(compile_args : opencl_cflags)
have_opencl = (not get_option('opencl').disabled()
               and cc.has_header('CL/cl.h', dependencies : opencl_headers_dep))
if get_option('opencl').enabled() and not have_opencl
  error('-Dopencl=enabled but CL/cl.h was not found: install opencl-headers')
endif
opencl_src = files('opencl/none.c')
if have_opencl
  # kernels/*.cl, with src/poly.h's constants first, embedded into the library as one string
  # (src/opencl/embed_kernels.py; python3 only), so an installed library needs no .cl file.
  python3 = find_program('python3')
  cl_kernel_files = files('poly.h', '../kernels/common.cl', 'simd/vec_common.h', 'simd/trig.h',
                          'simd/slerp.h', 'simd/nlerp.h', 'simd/rotate.h', 'simd/quat_mul.h',
                          'simd/convert.h', 'simd/rotvec.h', 'simd/euler.h', '../kernels/slerp.cl',
                          '../kernels/rotate.cl', '../kernels/convert.cl', '../kernels/rotvec.cl',
                          '../kernels/euler.cl')
  cl_kernels_c = custom_target('qbatch_cl_kernels', input : cl_kernel_files,
    output : 'qbatch_cl_kernels.c',
    command : [python3, files('opencl/embed_kernels.py'), '@OUTPUT@', '@INPUT@'])
  # the animation program (skinning, local to model, sampling), built with QB_W = 1: one
  # vertex, instance or lane a work-item
  cl_anim_files = files('poly.h', '../kernels/common.cl', 'simd/vec_common.h', 'simd/trig.h',
                        'simd/slerp.h', 'simd/quat_mul.h', 'simd/anim/sample.h', 'simd/anim/skin.h',
                        'simd/anim/l2m.h', 'simd/anim/blend.h',
                        '../kernels/skin.cl', '../kernels/l2m.cl', '../kernels/sample.cl',
                        '../kernels/blend.cl')
  cl_anim_c = custom_target('qbatch_cl_anim_kernels', input : cl_anim_files,
    output : 'qbatch_cl_anim_kernels.c',
    command : [python3, files('opencl/embed_kernels.py'), '--name', 'qb_opencl_anim_source',
               '@OUTPUT@', '@INPUT@'])
  # the real backend, linked whole into libqbatch (the OpenCL loader is opened at run time)
  isa_libs += static_library('qbatch_opencl',
    files('opencl/anim.c', 'opencl/backend.c', 'opencl/devices.c', 'opencl/errors.c',
          'opencl/interop.c', 'opencl/loader.c', 'opencl/ops.c', 'opencl/runtime.c'),
    cl_kernels_c, cl_anim_c,
    c_args : ['-DQB_BUILDING_LIBRARY', '-DCL_TARGET_OPENCL_VERSION=120'],
    include_directories : inc, dependencies : [opencl_headers_dep, thread_dep, dependency('dl')],
    pic : true, gnu_symbol_visibility : 'hidden', override_options : lib_override)
  opencl_src = []
  install_headers('../include/qbatch/qbatch_opencl.h', subdir : 'qbatch')
endif

# the asset layer (src/asset/): assimp's readers, or a stub that says how to get them
assimp_dep = dependency('assimp', required : get_option('assets'))
have_assets = assimp_dep.found()
if have_assets
  isa_libs += static_library('qbatch_asset', files('asset/clips.c', 'asset/load.c', 'asset/meshes.c'),
    c_args : lib_args, include_directories : inc, dependencies : [assimp_dep, m_dep],
    pic : true, gnu_symbol_visibility : 'hidden', override_options : lib_override)
  asset_src = []
else
  asset_src = files('asset/none.c')
endif

# exported symbols: qb_* only, versioned (src/libqbatch.ver) where the linker takes a script
ver_script = files('libqbatch.ver')[0]
ver_args = cc.has_link_argument('-Wl,--version-script,' + meson.current_source_dir() / 'libqbatch.ver') ? \
  ['-Wl,--version-script,' + meson.current_source_dir() / 'libqbatch.ver'] : []
libqbatch = library('qbatch', core_src, ref_src, opencl_src, asset_src,
  c_args : lib_args,
  link_args : ver_args,
  link_depends : ver_script,
  include_directories : inc,
  link_whole : isa_libs,
  dependencies : [m_dep, thread_dep, omp_dep],
  gnu_symbol_visibility : 'hidden',
  override_options : lib_override,
  version : meson.project_version(),
  install : true)

qbatch_dep = declare_dependency(link_with : libqbatch, include_directories : inc)
