# Renderer tests. GPU ones run with validation (PRT_VALIDATION=1).
render_env = test_env
render_env.set('PRT_VALIDATION', '1')
test('render_camera_matrices', executable('test_camera_matrices', 'test_camera_matrices.c',
  dependencies : test_dep), env : test_env, suite : ['cpu'])
test('render_analytic', executable('test_render_analytic', 'test_render_analytic.c', dependencies : test_dep),
  env : render_env, suite : ['gpu'], timeout : 120)
test('render_rotation', executable('test_render_rotation', 'test_render_rotation.c', dependencies : test_dep),
  env : render_env, suite : ['gpu'], timeout : 120)
