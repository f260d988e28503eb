# SH library tests (suite cpu; numerical-stability cases also in 'hard').
foreach t : [
    ['sh_eval', ['cpu']],
    ['sh_eval_poles', ['cpu', 'hard']],
    ['sh_project', ['cpu']],
    ['sh_project_pixels', ['cpu', 'hard']],
    ['sh_rotate', ['cpu']],
    ['sh_rotate_chain', ['cpu', 'hard']],
    ['sh_zonal', ['cpu', 'hard']],
  ]
  test(t[0], executable('test_' + t[0], 'test_' + t[0] + '.c', dependencies : test_dep),
    env : test_env, suite : t[1])
endforeach

# Every shared environment map projects (one test per asset folder, plus one
# for folders not named here).
env_dirs = ['debevec', 'polyhaven-1k', 'probulator', 'blender-studiolights', 'openexr-images']
test_sh_assets = executable('test_sh_assets', 'test_sh_assets.c', dependencies : test_dep)
foreach d : env_dirs
  test('sh_assets_' + d, test_sh_assets, args : [d], env : test_env, suite : ['cpu'])
endforeach
test('sh_assets_others', test_sh_assets, args : ['--others'] + env_dirs, env : test_env, suite : ['cpu'])

# Two halves, so each stays short even under ASan (every prt start costs 0.5 s
# here, ~2 s under ASan, several seconds on a busy machine: hence the timeout).
foreach part : ['format', 'errors']
  test('cli_project_' + part, find_program('sh'), args : [files('test_cli_project.sh'), part],
    env : test_env, depends : prt_exe, suite : ['cli'], timeout : 120)
endforeach
