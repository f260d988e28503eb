# tests for src/bake (analytic scenes from test_meshes.h)
foreach t : ['sh', 'unshadowed', 'furnace', 'sphere_plane', 'glossy', 'threads', 'double_sided',
             'errors', 'buried', 'kernels', 'reuse']
  test('bake_' + t, executable('test_bake_' + t, 'test_bake_' + t + '.c', dependencies : test_dep),
    env : test_env, suite : ['cpu'], timeout : 60)
endforeach
# ~12 s, ~30 s of CPU under ASan (the reference's samples, one thread)
test('bake_glossy_interreflect', executable('test_bake_glossy_interreflect', 'test_bake_glossy_interreflect.c',
  dependencies : test_dep), env : test_env, suite : ['cpu'], timeout : 120)
foreach t : ['scale', 'isa']
  test('bake_' + t, executable('test_bake_' + t, 'test_bake_' + t + '.c', dependencies : test_dep),
    env : test_env, suite : ['cpu', 'hard'], timeout : 60)
endforeach
test('bake_assets', executable('test_bake_assets', 'test_bake_assets.c', dependencies : test_dep),
  env : test_env, suite : ['cpu'], timeout : 120)
test('bake_cli', find_program('sh'), args : [files('test_bake_cli.sh')], env : test_env,
  depends : prt_exe, suite : ['cli'], timeout : 120)
test('bake_large', executable('test_bake_large', 'test_bake_large.c', dependencies : test_dep),
  env : test_env, suite : ['hard'], timeout : 180)
test('bake_fit', executable('test_bake_fit', 'test_bake_fit.c', dependencies : test_dep),
  env : test_env, suite : ['cpu'], timeout : 180)
test('bake_dense', executable('test_bake_dense', 'test_bake_dense.c', dependencies : test_dep),
  env : test_env, suite : ['cpu'], timeout : 180)
