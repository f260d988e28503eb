# tinygltf is C++: gltf_loader.cpp is the only C++ here and exposes scene.h.
prt_sources += files('gltf_loader.cpp', 'scene.c', 'default_scene.c')
prt_deps += tinygltf_dep
