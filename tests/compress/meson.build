# tests for src/compress
test('compress_cpca', executable('test_cpca', 'test_cpca.c', dependencies : test_dep), env : test_env,
  suite : ['cpu'])
