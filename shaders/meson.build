# GLSL compute and raster shaders, compiled to SPIR-V by glslangValidator and
# embedded in libprt through generated headers (one uint32_t array each).
