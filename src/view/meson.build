# The windowed demo: interaction state (GLFW-free, testable), background
# environment loading, the GLFW window + swapchain, and the frame loop; the
# control panel (ImGui behind ui.h, C++ in ui_imgui.cpp only), its script,
# the view of the light and its GPU images, frame timings and screenshots.
prt_sources += files('controls.c', 'envload.c', 'window.c', 'display.c', 'viewer.c',
  'capture.c', 'timing.c', 'lightview.c', 'preview.c', 'textured_draw.c', 'panel.c', 'ui_script.c', 'overlay.c',
  'ui_imgui.cpp')
prt_deps += [glfw_dep, imgui_dep]
# The display pass's shaders live with the others in shaders/ but are built
# here, so that shaders/meson.build (the renderer's) stays untouched.
foreach sh : ['view_display.vert', 'view_display.frag', 'view_preview.vert', 'view_preview.frag']
  shader_headers += custom_target(sh.underscorify(),
    input : meson.project_source_root() / 'shaders' / sh,
    output : sh + '.h',
    depfile : sh + '.d',
    command : [glslang, '--target-env', 'vulkan1.2', '--quiet', '-I' + meson.project_source_root() / 'shaders',
               '--vn', 'prt_spv_' + sh.underscorify(), '--depfile', '@DEPFILE@', '-o', '@OUTPUT@', '@INPUT@'])
endforeach
