# tests for src/scene
foreach t : ['test_scene_transforms', 'test_scene_assets', 'test_scene_errors', 'test_material', 'test_normals', 'test_default_scene', 'test_subdivide', 'test_subdivide_smooth']
  test(t, executable(t, t + '.c', dependencies : test_dep), env : test_env, suite : ['cpu'])
endforeach
test('test_cli_scene', executable('test_cli_scene', 'test_cli_scene.c', dependencies : test_dep),
  env : test_env, depends : prt_exe, suite : ['cli'])
