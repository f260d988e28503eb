test('view_controls', executable('test_view_controls', 'test_view_controls.c', dependencies : test_dep),
  env : test_env, suite : ['cpu'])

# The windowed demo through the real swapchain (test_view.sh runs itself
# under xvfb-run), validation on: any validation message fails the run.
view_sh = find_program('sh')
view_env = test_env
view_env.set('PRT_VALIDATION', '1')
view_modes = ['screenshot', 'rotation', 'compressed', 'switching', 'weights', 'window', 'panel']
# A helper that resizes the window from outside, as a user would (Xlib).
x11_dep = dependency('x11', required : false)
if x11_dep.found()
  xresize = executable('xresize', 'xresize.c', dependencies : x11_dep)
  view_env.set('PRT_XRESIZE', xresize.full_path())
  view_modes += ['resize']
endif
foreach mode : view_modes
  test('view_' + mode, view_sh, args : [files('test_view.sh'), mode], env : view_env,
    depends : prt_exe, suite : ['gpu'], timeout : 180)
endforeach
# No display at all: one line, exit 1 (needs neither X nor a GPU).
test('view_no_display', view_sh, args : [files('test_view.sh'), 'no-display'], env : view_env,
  depends : prt_exe, suite : ['cli'])
