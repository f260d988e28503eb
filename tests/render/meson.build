# Renderer tests. GPU ones run with validation (PRT_VALIDATION=1).
render_env = test_env
render_env.set('PRT_VALIDATION', '1')
test('render_camera_matrices', executable('test_camera_matrices', 'test_camera_matrices.c',
  dependencies : test_dep), env : test_env, suite : ['cpu'])
test('render_analytic', executable('test_render_analytic', 'test_render_analytic.c', dependencies : test_dep),
  env : render_env, suite : ['gpu'], timeout : 120)
test('render_pixels', executable('test_render_pixels', 'test_render_pixels.c', dependencies : test_dep),
  env : render_env, suite : ['gpu'], timeout : 120)
test('render_back_sides', executable('test_render_back_sides', 'test_render_back_sides.c',
  dependencies : test_dep), env : render_env, suite : ['gpu'], timeout : 120)
test('render_rotation', executable('test_render_rotation', 'test_render_rotation.c', dependencies : test_dep),
  env : render_env, suite : ['gpu'], timeout : 120)
test('render_cli', executable('test_render_cli', 'test_render_cli.c', dependencies : test_dep),
  env : render_env, suite : ['gpu'], depends : prt_exe, timeout : 120)
# Goldens (tests/render/goldens/CASE.exr); scripts/update-goldens.sh rewrites them.
golden_exe = executable('test_render_golden', 'test_render_golden.c', dependencies : test_dep)
foreach c : ['teapot_unshadowed', 'teapot_shadowed', 'bunny_shadowed', 'teapot_interreflected', 'spot_glossy',
           'default_interreflected']
  test('render_golden_' + c, golden_exe, args : [c], env : render_env, suite : ['gpu', 'golden'], timeout : 120)
endforeach
# Compressed (clustered PCA) against uncompressed renders of the same bake.
cpca_exe = executable('test_render_cpca', 'test_render_cpca.c', dependencies : test_dep)
foreach c : ['default_order3', 'teapot_glossy_order5', 'default_exact', 'teapot_glossy_order5_joint',
             'default_order3_joint', 'default_joint_exact']
  test('render_cpca_' + c, cpca_exe, args : [c], env : render_env, suite : ['gpu'], timeout : 120)
endforeach
