# SH library tests (suite cpu; numerical-stability cases also in 'hard').
foreach t : [
    ['sh_eval', ['cpu']],
    ['sh_eval_poles', ['cpu', 'hard']],
    ['sh_project', ['cpu']],
    ['sh_rotate', ['cpu']],
    ['sh_rotate_chain', ['cpu', 'hard']],
    ['sh_zonal', ['cpu', 'hard']],
  ]
  test(t[0], executable('test_' + t[0], 'test_' + t[0] + '.c', dependencies : test_dep),
    env : test_env, suite : t[1])
endforeach
