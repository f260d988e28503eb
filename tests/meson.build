# Every test is one executable (or script) per behaviour, grouped in suites:
#   cpu  - pure CPU code (SH, images, scene, bake, .prt); also run under ASan/UBSan
#   gpu  - needs a Vulkan device (lavapipe in CI); exits 77 only where none exists
#   cli  - the prt command's behaviour, through the executable
#   hard - the numerical stability / hard-case group (tests/README.md)
# Tests link libprt and see tests/test.h.
test_dep = declare_dependency(dependencies : libprt_dep,
  include_directories : include_directories('.'))

assets_dir = meson.project_source_root() / '..' / 'shared' / 'assets'
test_env = environment()
test_env.set('PRT_ASSETS', assets_dir)
test_env.set('PRT_TEST_TMP', meson.current_build_dir())
test_env.set('PRT_SOURCE_ROOT', meson.project_source_root())
test_env.set('PRT_EXE', prt_exe.full_path())
test_env.set('UBSAN_OPTIONS', 'print_stacktrace=1:halt_on_error=1')

# Each subdir defines its tests as
#   test(name, executable(name, srcs, dependencies : test_dep), env : test_env, suite : [...])
subdir('core')
subdir('sh')
subdir('image')
subdir('scene')
subdir('bake')
subdir('prtfile')
subdir('compress')
subdir('gpu')
subdir('render')
subdir('reference')
subdir('view')
subdir('hard')
subdir('cli')
subdir('integration')
if get_option('fuzz')
  subdir('fuzz')
endif
