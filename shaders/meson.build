# GLSL compute and raster shaders, compiled to SPIR-V by glslangValidator and
# embedded in libprt through generated headers: <name>.<stage>.h declares
# `const uint32_t prt_spv_<name>_<stage>[]`. --depfile tracks the #includes
# (prt_gpu_shared.h, sh_eval.glsl).
#
# SH order, channel count and policy are specialization constants of one
# SPIR-V each. shade.vert / shade.frag are also compiled a second time with
# -DPRT_DIFFUSE_ONLY=1 (prt_spv_shade_*_diffuse): fewer varyings, a different
# interface, which specialization cannot change.
glslang_cmd = [glslang, '--target-env', 'vulkan1.2', '--quiet', '-I' + meson.current_source_dir()]
foreach s : ['relight.comp', 'background.vert', 'background.frag', 'shade.vert', 'shade.frag']
  foreach variant : s.startswith('shade') ? ['', '_diffuse'] : ['']
    shader_headers += custom_target(s.underscorify() + variant,
      input : s, output : s + variant + '.h', depfile : s + variant + '.d',
      command : glslang_cmd + ['-DPRT_DIFFUSE_ONLY=' + (variant == '' ? '0' : '1'),
                               '--vn', 'prt_spv_' + s.underscorify() + variant, '--depfile', '@DEPFILE@',
                               '-o', '@OUTPUT@', '@INPUT@'])
  endforeach
endforeach
