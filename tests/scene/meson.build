# tests for src/scene
foreach t : ['test_scene_transforms', 'test_scene_assets', 'test_scene_errors']
  test(t, executable(t, t + '.c', dependencies : test_dep), env : test_env, suite : ['cpu'])
endforeach
