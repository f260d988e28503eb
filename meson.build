project('prt', ['c', 'cpp'],
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>= 1.0',
  default_options : [
    'c_std=gnu11',
    'cpp_std=c++17',
    'warning_level=2',
    'buildtype=debugoptimized',
    'b_ndebug=if-release',
  ])

cc = meson.get_compiler('c')
add_project_arguments(cc.get_supported_arguments([
    '-Wmissing-prototypes', '-Wstrict-prototypes', '-Wshadow', '-Wvla',
    '-Wno-unused-parameter', '-fno-math-errno',
    # No fused multiply-adds behind our back: the kernels compiled for wider
    # ISAs (the bake's target clones) must round exactly as the baseline ones,
    # so that results do not depend on the CPU.
    '-ffp-contract=off',
  ]), language : 'c')

if get_option('fuzz')
  # Coverage instrumentation for all of libprt so libFuzzer can steer into it.
  add_project_arguments('-fsanitize=fuzzer-no-link,address,undefined', '-fno-sanitize-recover=undefined',
    language : ['c', 'cpp'])
  add_project_link_arguments('-fsanitize=address,undefined', language : ['c', 'cpp'])
endif

m_dep = cc.find_library('m')
thread_dep = dependency('threads')
oiio_dep = dependency('OpenImageIO')
tinygltf_dep = dependency('tinygltf')
embree_dep = cc.find_library('embree3', has_headers : ['embree3/rtcore.h'])
vulkan_dep = dependency('vulkan')
glfw_dep = dependency('glfw3')
imgui_dep = dependency('imgui') # Debian's libimgui-dev: static, GLFW and Vulkan backends inside
glslang = find_program('glslangValidator')

# Each src/ subdirectory appends its files to these; together they make libprt,
# which the prt command, the tests and the benchmarks link.
prt_sources = []
prt_deps = [m_dep, thread_dep]
prt_inc = include_directories('src', 'shaders')
shader_headers = []

subdir('src/core')
subdir('src/sh')
subdir('src/image')
subdir('src/scene')
subdir('src/bake')
subdir('src/prtfile')
subdir('src/compress')
subdir('shaders')
subdir('src/gpu')
subdir('src/render')
subdir('src/reference')
subdir('src/view')

libprt = static_library('prt', prt_sources, shader_headers,
  include_directories : prt_inc,
  dependencies : prt_deps)
libprt_dep = declare_dependency(link_with : libprt,
  include_directories : prt_inc,
  sources : shader_headers,
  dependencies : prt_deps)

subdir('src/app')
subdir('tests')
