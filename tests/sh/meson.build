test('sh_eval', executable('test_sh_eval', 'test_sh_eval.c', dependencies : test_dep),
  env : test_env, suite : ['cpu'])
