cmocka_dep = dependency('cmocka')

test_env = {'CMOCKA_MESSAGE_OUTPUT' : 'TAP'}

checkasm = executable('checkasm', 'checkasm.c',
  dependencies : [qbatch_dep, qbt_dep, cmocka_dep, m_dep])
test('checkasm', checkasm, env : test_env, protocol : 'tap', timeout : 900)
