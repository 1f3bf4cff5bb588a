# libqbatch: the API layer, the C reference, one build of src/simd/ per ISA, and OpenCL.

core_src = files('api.c', 'check.c', 'context.c', 'dispatch.c', 'ops.c')
ref_src = files('ref/convert.c', 'ref/nlerp.c', 'ref/quat_mul.c', 'ref/rotate.c',
                'ref/slerp.c', 'ref/table.c')
simd_src = files('simd/convert.c', 'simd/nlerp.c', 'simd/quat_mul.c', 'simd/rotate.c',
                 'simd/slerp.c', 'simd/table.c')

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
    isa_libs += static_library('qbatch_' + isa[0], simd_src,
      c_args : isa[1] + ['-DQB_ISA_' + isa[0].to_upper(), '-DQB_BUILDING_LIBRARY', '-fschedule-insns', '-fsched-pressure'],
      include_directories : inc, pic : true, gnu_symbol_visibility : 'hidden')
  endforeach
  lib_args += '-DQB_HAVE_X86_SIMD'
endif

opencl_dep = dependency('OpenCL', required : get_option('opencl'))
have_opencl = false
opencl_src = files('opencl/opencl_none.c')

libqbatch = library('qbatch', core_src, ref_src, opencl_src,
  c_args : lib_args,
  include_directories : inc,
  link_whole : isa_libs,
  dependencies : [m_dep, thread_dep, omp_dep],
  gnu_symbol_visibility : 'hidden',
  version : meson.project_version(),
  install : true)

qbatch_dep = declare_dependency(link_with : libqbatch, include_directories : inc)
