# libFuzzer targets, one per loader: the environment-map reading path
# (fuzz_image), the glTF adapter (fuzz_gltf) and the .prt reader (fuzz_prt,
# which re-seals the checksum so mutations reach the section parser). Built
# with -Dfuzz=true and CC=clang CXX=clang++; the top meson.build then
# instruments all of libprt for coverage. Seed corpora are committed in
# corpus/<target>/ (make_corpus.sh regenerates them); scripts/fuzz.sh runs
# each target for a bounded time.
make_fuzz_seeds = executable('make_fuzz_seeds', 'make_fuzz_seeds.c', dependencies : test_dep)
if cc.get_id() == 'clang'
  foreach t : ['fuzz_image', 'fuzz_gltf', 'fuzz_prt']
    executable(t, t + '.c', dependencies : test_dep,
      link_args : ['-fsanitize=fuzzer,address,undefined'], link_language : 'cpp')
  endforeach
else
  message('fuzz targets need clang (CC=clang CXX=clang++); only make_fuzz_seeds is built')
endif
