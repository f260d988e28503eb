# tests for src/scene
foreach t : ['test_scene_transforms', 'test_scene_assets']
  test(t, executable(t, t + '.c', dependencies : test_dep), env : test_env, suite : ['cpu'])
endforeach
