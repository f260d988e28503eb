# The windowed demo's interaction state (GLFW-free, testable).
prt_sources += files('controls.c')
