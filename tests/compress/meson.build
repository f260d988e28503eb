# tests for src/compress
test('compress_cpca', executable('test_cpca', 'test_cpca.c', dependencies : test_dep), env : test_env,
  suite : ['cpu'])
test('compress_file', executable('test_compress_file', 'test_compress_file.c', dependencies : test_dep),
  env : test_env, suite : ['cpu'])
