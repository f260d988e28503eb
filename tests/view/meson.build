test('view_controls', executable('test_view_controls', 'test_view_controls.c', dependencies : test_dep),
  env : test_env, suite : ['cpu'])
