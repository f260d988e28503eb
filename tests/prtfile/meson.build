# tests for src/prtfile
foreach t : ['test_half', 'test_prtfile_roundtrip', 'test_prtfile_corrupt']
  test(t, executable(t, t + '.c', dependencies : test_dep), env : test_env, suite : ['cpu'])
endforeach
test('test_cli_info', executable('test_cli_info', 'test_cli_info.c', dependencies : test_dep),
  env : test_env, depends : prt_exe, suite : ['cli'])
