# GLSL compute and raster shaders, compiled to SPIR-V by glslangValidator and
# embedded in libprt through generated headers: <name>.<stage>.h declares
# `const uint32_t prt_spv_<name>_<stage>[]`. --depfile tracks the #includes
# (prt_gpu_shared.h, sh_eval.glsl).
#
# SH order, channel count, texture count and the mesh's optional
# attributes are specialization constants of one SPIR-V each. shade.vert /
# shade.frag are also compiled a second time with -DPRT_VISIBILITY=1
# (prt_spv_shade_*_vis), for scenes with glossy materials: one more varying
# and a second colour output, an interface specialization cannot change.
glslang_cmd = [glslang, '--target-env', 'vulkan1.2', '--quiet', '-I' + meson.current_source_dir()]
foreach s : ['relight.comp', 'relight_combine.comp', 'background.vert', 'background.frag', 'shade.vert', 'shade.frag', 'glossy.frag']
  foreach variant : s.startswith('shade') ? ['', '_vis'] : ['']
    shader_headers += custom_target(s.underscorify() + variant,
      input : s, output : s + variant + '.h', depfile : s + variant + '.d',
      command : glslang_cmd + ['-DPRT_VISIBILITY=' + (variant == '' ? '0' : '1'),
                               '--vn', 'prt_spv_' + s.underscorify() + variant, '--depfile', '@DEPFILE@',
                               '-o', '@OUTPUT@', '@INPUT@'])
  endforeach
endforeach
