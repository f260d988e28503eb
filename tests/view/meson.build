test('view_controls', executable('test_view_controls', 'test_view_controls.c', dependencies : test_dep),
  env : test_env, suite : ['cpu'])

# The windowed demo through the real swapchain, under Xvfb, validation on.
make_view_prt = executable('make_view_prt', 'make_view_prt.c', dependencies : test_dep)
view_env = test_env
view_env.set('PRT_VALIDATION', '1')
view_env.set('MAKE_VIEW_PRT', make_view_prt.full_path())
