# tinygltf is C++: gltf_loader.cpp is the only C++ here and exposes scene.h.
prt_sources += files('gltf_loader.cpp', 'scene.c', 'default_scene.c', 'subdivide.c')
# stb: tinygltf's own image decoder, used here to check sizes before decoding.
prt_deps += [tinygltf_dep, dependency('stb')]
