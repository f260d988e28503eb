sh = find_program('sh')
test('cli_basics', sh, args : [files('test_cli_basics.sh')], env : test_env,
  depends : prt_exe, suite : ['cli'])
