# libFuzzer targets (meson setup build-fuzz -Dfuzz=true, with CC=clang CXX=clang++).
# The loaders are rebuilt here with coverage instrumentation; the rest of
# libprt is not needed. Seeds: sh tests/fuzz/make_corpus.sh build-fuzz.
make_prt_seed = executable('make_prt_seed', 'make_prt_seed.c', dependencies : test_dep)
if cc.get_id() == 'clang'
  fuzz_flags = ['-fsanitize=fuzzer-no-link,address,undefined', '-fno-sanitize-recover=undefined', '-g']
  fuzz_lib = static_library('prt_fuzz_loaders',
    files('../../src/core/error.c', '../../src/core/fileio.c', '../../src/scene/gltf_loader.cpp',
          '../../src/scene/scene.c', '../../src/prtfile/prtfile.c', '../../src/prtfile/half.c',
          '../../src/bake/transfer.c'),
    include_directories : prt_inc,
    c_args : fuzz_flags, cpp_args : fuzz_flags,
    dependencies : [tinygltf_dep, dependency('stb'), m_dep])
  foreach t : ['fuzz_gltf', 'fuzz_prt']
    executable(t, t + '.c', link_with : fuzz_lib, include_directories : prt_inc,
      c_args : fuzz_flags, link_args : ['-fsanitize=fuzzer,address,undefined'],
      link_language : 'cpp', dependencies : [tinygltf_dep, dependency('stb'), m_dep])
  endforeach
  executable('fuzz_prt_resealed', 'fuzz_prt.c', link_with : fuzz_lib, include_directories : prt_inc,
    c_args : fuzz_flags + ['-DPRT_FUZZ_RESEAL'], link_args : ['-fsanitize=fuzzer,address,undefined'],
    link_language : 'cpp', dependencies : [tinygltf_dep, dependency('stb'), m_dep])
else
  message('fuzz targets need clang (CC=clang CXX=clang++); only make_prt_seed is built')
endif
