# tests for src/reference (scenes built in code: tests/reference/ref_scenes.h)
foreach t : [
    ['ref_furnace', ['cpu']],
    ['ref_sphere_plane', ['cpu', 'hard']],
    ['ref_env_sampling', ['cpu']],
    ['ref_interreflect', ['cpu', 'hard']],
    ['ref_env_order', ['cpu']],
    ['ref_determinism', ['cpu']],
    ['ref_sh_crosscheck', ['cpu']],
    ['ref_isa', ['cpu', 'hard']],
    ['ref_variance', ['cpu']],
  ]
  test(t[0], executable('test_' + t[0], 'test_' + t[0] + '.c', dependencies : test_dep),
    env : test_env, suite : t[1], timeout : 60)
endforeach
foreach t : ['cli_reference', 'cli_compare']
  test(t, find_program('sh'), args : [files('test_' + t + '.sh')], env : test_env,
    depends : prt_exe, suite : ['cli'], timeout : 120)
endforeach
