cmocka_dep = dependency('cmocka')

# cmocka's own report format; tests/count_results.py reads it (per case) from meson's log
test_env = {}

checkasm = executable('checkasm', 'checkasm.c',
  dependencies : [qbatch_dep, qbt_dep, cmocka_dep, m_dep])
test('checkasm', checkasm, env : test_env, timeout : 900)

test_api = executable('test_api', 'test_api.c', dependencies : [qbt_dep, cmocka_dep, m_dep])
# the API and property tests run once per backend, forced through QBATCH_BACKEND
foreach be : ['auto', 'scalar', 'sse41', 'avx2', 'avx512']
  test('api-' + be, test_api, env : test_env + {'QBATCH_BACKEND' : be})
endforeach

test_properties = executable('test_properties', 'test_properties.c',
  dependencies : [qbt_dep, cmocka_dep, m_dep])
foreach be : ['scalar', 'sse41', 'avx2', 'avx512']
  test('properties-' + be, test_properties, env : test_env + {'QBATCH_BACKEND' : be})
endforeach

test_guard = executable('test_guard', 'test_guard.c', dependencies : [qbt_dep, cmocka_dep])
test('guard', test_guard, env : test_env, timeout : 300)

# the README's example compiles against the public header alone and runs
example = executable('example', '../docs/example.c', dependencies : [qbatch_dep])
test('readme-example', example)

if add_languages('cpp', required : false, native : false)
  header_cxx = executable('header_cxx', 'header_cxx.cpp', dependencies : [qbatch_dep])
  test('header-cxx', header_cxx)
endif
