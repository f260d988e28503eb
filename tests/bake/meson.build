# tests for src/bake (analytic scenes from test_meshes.h)
foreach t : ['sh', 'unshadowed', 'furnace', 'sphere_plane', 'glossy', 'threads', 'double_sided',
             'errors']
  test('bake_' + t, executable('test_bake_' + t, 'test_bake_' + t + '.c', dependencies : test_dep),
    env : test_env, suite : ['cpu'], timeout : 60)
endforeach
foreach t : ['scale']
  test('bake_' + t, executable('test_bake_' + t, 'test_bake_' + t + '.c', dependencies : test_dep),
    env : test_env, suite : ['cpu', 'hard'], timeout : 60)
endforeach
