# GLSL compute and raster shaders, compiled to SPIR-V by glslangValidator and
# embedded in libprt through generated headers: shaders/<name>.<stage>.h
# declares `static const uint32_t prt_spv_<name>_<stage>[]`. --depfile tracks
# the #includes (prt_gpu_shared.h, sh_eval.glsl).
foreach s : ['relight.comp', 'shade.vert', 'shade.frag', 'background.vert', 'background.frag']
  var = 'prt_spv_' + s.underscorify()
  shader_headers += custom_target(s.underscorify(),
    input : s,
    output : s + '.h',
    depfile : s + '.d',
    command : [glslang, '--target-env', 'vulkan1.2', '--quiet', '-I' + meson.current_source_dir(),
               '--vn', var, '--depfile', '@DEPFILE@', '-o', '@OUTPUT@', '@INPUT@'])
endforeach
