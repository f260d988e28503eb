# tests for src/compress
test('compress_cpca', executable('test_cpca', 'test_cpca.c', dependencies : test_dep), env : test_env,
  suite : ['cpu'])
test('compress_file', executable('test_compress_file', 'test_compress_file.c', dependencies : test_dep),
  env : test_env, suite : ['cpu'])
test('compress_cli', find_program('sh'), args : [files('test_compress_cli.sh')], env : test_env,
  depends : prt_exe, suite : ['cli'], timeout : 120)
