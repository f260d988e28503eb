# tinygltf is C++: the gltf_*.cpp adapter files (sharing gltf_internal.hpp)
# are the only C++ here and expose scene.h.
prt_sources += files('gltf_accessors.cpp', 'gltf_read.cpp', 'gltf_write.cpp',
  'scene.c', 'default_scene.c', 'subdivide.c', 'subdivide_smooth.c')
# stb: tinygltf's own image decoder, used here to check sizes before decoding.
prt_deps += [tinygltf_dep, dependency('stb')]
