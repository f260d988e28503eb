# tests for src/core
test('core_parallel', executable('test_core_parallel', 'test_core_parallel.c', dependencies : test_dep),
  env : test_env, suite : ['cpu'], timeout : 60)
