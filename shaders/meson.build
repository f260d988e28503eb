# GLSL compute and raster shaders, compiled to SPIR-V by glslangValidator and
# embedded in libprt through generated headers: <name>.<stage>[.oN].h declares
# `const uint32_t prt_spv_<name>_<stage>[_oN][]`. --depfile tracks the
# #includes (prt_gpu_shared.h, sh_eval.glsl).
#
# relight.comp covers every order and channel count by specialization
# constants. shade.vert / shade.frag are one source compiled once per glossy
# order N = 1 .. PRT_GPU_MAX_GLOSSY_ORDER (-DPRT_SH_ORDER=N) and once
# diffuse-only (N = 0), because the order sets the size of their
# vertex-attribute and varying interface, which specialization cannot change.
glslang_cmd = [glslang, '--target-env', 'vulkan1.2', '--quiet', '-I' + meson.current_source_dir()]
foreach s : ['relight.comp', 'background.vert', 'background.frag']
  shader_headers += custom_target(s.underscorify(),
    input : s, output : s + '.h', depfile : s + '.d',
    command : glslang_cmd + ['--vn', 'prt_spv_' + s.underscorify(), '--depfile', '@DEPFILE@',
                             '-o', '@OUTPUT@', '@INPUT@'])
endforeach
foreach s : ['shade.vert', 'shade.frag']
  foreach n : ['0', '1', '2', '3', '4', '5', '6']
    shader_headers += custom_target(s.underscorify() + '_o' + n,
      input : s, output : s + '.o' + n + '.h', depfile : s + '.o' + n + '.d',
      command : glslang_cmd + ['-DPRT_SH_ORDER=' + n, '--vn', 'prt_spv_' + s.underscorify() + '_o' + n,
                               '--depfile', '@DEPFILE@', '-o', '@OUTPUT@', '@INPUT@'])
  endforeach
endforeach
