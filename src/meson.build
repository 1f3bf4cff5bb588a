# libqbatch: the API layer, the C reference, one build of src/simd/ per ISA, and OpenCL.

core_src = files('api.c', 'check.c', 'context.c', 'dispatch.c', 'ops.c',
                'anim/api.c')
ref_src = files('ref/convert.c', 'ref/nlerp.c', 'ref/quat_mul.c', 'ref/rotate.c',
                'ref/slerp.c', 'ref/table.c',
                'anim/ref_sample.c', 'anim/ref_l2m.c', 'anim/ref_skin.c', 'anim/ref_palette.c',
                'anim/ref_table.c', 'anim/spline.c')
simd_src = files('simd/convert.c', 'simd/nlerp.c', 'simd/quat_mul.c', 'simd/rotate.c',
                 'simd/slerp.c', 'simd/table.c',
                 'simd/sample.c', 'simd/l2m.c', 'simd/skin_dqs.c', 'simd/anim_table.c')
# Kernels built without gcc's pre-allocation scheduler (-fschedule-insns, which the others
# take for their long FMA chains): the LBS blend loop is bound by its loads, and that
# scheduler's order of them cost it 4 to 6 % (100,000 vertices, one thread, alternating runs:
# AVX-512 positions 2.02 -> 1.94 ns, + normals 2.36 -> 2.23, AVX2 3.62 -> 3.45; DQS is 3 to
# 4 % slower without it, so it keeps the scheduler).
simd_src_unscheduled = files('simd/skin_lbs.c')

lib_args = ['-DQB_BUILDING_LIBRARY']
isa_libs = []

# Every ISA compiles the same kernel sources with its own flags (src/simd/vec.h).
isas = [
  ['sse41', ['-msse4.1']],
  ['avx2', ['-mavx2', '-mfma']],
  ['avx512', ['-mavx512f', '-mavx512vl', '-mavx512dq', '-mavx512bw', '-mfma']],
]
have_simd = host_machine.cpu_family() in ['x86_64', 'x86'] and not get_option('simd').disabled()
if have_simd
  foreach isa : isas
    isa_args = isa[1] + ['-DQB_ISA_' + isa[0].to_upper(), '-DQB_BUILDING_LIBRARY']
    isa_libs += static_library('qbatch_' + isa[0], simd_src,
      c_args : isa_args + ['-fschedule-insns', '-fsched-pressure'],
      include_directories : inc, pic : true, gnu_symbol_visibility : 'hidden')
    isa_libs += static_library('qbatch_' + isa[0] + '_unscheduled', simd_src_unscheduled,
      c_args : isa_args,
      include_directories : inc, pic : true, gnu_symbol_visibility : 'hidden')
  endforeach
  lib_args += '-DQB_HAVE_X86_SIMD'
endif

opencl_dep = dependency('OpenCL', required : get_option('opencl'))
have_opencl = opencl_dep.found() and cc.has_header('CL/cl.h', dependencies : opencl_dep)
if get_option('opencl').enabled() and not have_opencl
  error('-Dopencl=enabled but CL/cl.h was not found: install opencl-headers')
endif
opencl_src = files('opencl/opencl_none.c')
if have_opencl
  # kernels/*.cl, with src/poly.h's constants first, embedded into the library as one string
  # (src/opencl/embed_kernels.py; python3 only), so an installed library needs no .cl file.
  python3 = find_program('python3')
  cl_kernel_files = files('poly.h', '../kernels/common.cl', 'simd/vec_common.h', 'simd/trig.h',
                          'simd/slerp.h', 'simd/nlerp.h', 'simd/rotate.h', 'simd/quat_mul.h',
                          'simd/convert.h', '../kernels/slerp.cl', '../kernels/rotate.cl',
                          '../kernels/convert.cl')
  cl_kernels_c = custom_target('qbatch_cl_kernels', input : cl_kernel_files,
    output : 'qbatch_cl_kernels.c',
    command : [python3, files('opencl/embed_kernels.py'), '@OUTPUT@', '@INPUT@'])
  # the animation program (skinning, local to model, sampling), built with QB_W = 1: one
  # vertex, instance or lane a work-item
  cl_anim_files = files('poly.h', '../kernels/common.cl', 'simd/vec_common.h', 'simd/trig.h',
                        'simd/slerp.h', 'simd/quat_mul.h', 'simd/sample.h', 'simd/skin.h', 'simd/l2m.h',
                        '../kernels/skin.cl', '../kernels/l2m.cl', '../kernels/sample.cl')
  cl_anim_c = custom_target('qbatch_cl_anim_kernels', input : cl_anim_files,
    output : 'qbatch_cl_anim_kernels.c',
    command : [python3, files('opencl/embed_kernels.py'), '--name', 'qb_opencl_anim_source',
               '@OUTPUT@', '@INPUT@'])
  # the real backend, linked whole into libqbatch (OpenCL comes with it)
  isa_libs += static_library('qbatch_opencl',
    files('opencl/opencl.c', 'opencl/devices.c', 'opencl/errors.c', 'opencl/interop.c',
          'opencl/anim.c'),
    cl_kernels_c, cl_anim_c,
    c_args : ['-DQB_BUILDING_LIBRARY', '-DCL_TARGET_OPENCL_VERSION=120'],
    include_directories : inc, dependencies : [opencl_dep, thread_dep],
    pic : true, gnu_symbol_visibility : 'hidden')
  opencl_src = []
  install_headers('../include/qbatch/qbatch_opencl.h', subdir : 'qbatch')
endif

libqbatch = library('qbatch', core_src, ref_src, opencl_src,
  c_args : lib_args,
  include_directories : inc,
  link_whole : isa_libs,
  dependencies : [m_dep, thread_dep, omp_dep],
  gnu_symbol_visibility : 'hidden',
  version : meson.project_version(),
  install : true)

qbatch_dep = declare_dependency(link_with : libqbatch, include_directories : inc)
