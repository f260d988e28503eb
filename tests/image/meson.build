test('image_envmap', executable('test_envmap', 'test_envmap.c', dependencies : test_dep),
  env : test_env, suite : ['cpu'])
test('image_compare', executable('test_compare', 'test_compare.c', dependencies : test_dep), env : test_env, suite : ['cpu'])
test('image_compare_noisy', executable('test_compare_noisy', 'test_compare_noisy.c', dependencies : test_dep),
  env : test_env, suite : ['cpu'])
