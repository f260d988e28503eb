# libFuzzer targets, one per loader: the environment-map reading path, the
# glTF adapter and the .prt reader (plus a variant that re-seals the checksum
# so mutations reach the section parser). Built with -Dfuzz=true and
# CC=clang CXX=clang++; the top meson.build then instruments all of libprt for
# coverage. scripts/fuzz.sh builds them in build-fuzz/, makes the seed corpora
# (make_corpus.sh) and runs each for a bounded time.
make_prt_seed = executable('make_prt_seed', 'make_prt_seed.c', dependencies : test_dep)
if cc.get_id() == 'clang'
  fuzz_link = ['-fsanitize=fuzzer,address,undefined']
  foreach t : ['fuzz_image', 'fuzz_gltf', 'fuzz_prt']
    executable(t, t + '.c', dependencies : test_dep, link_args : fuzz_link, link_language : 'cpp')
  endforeach
  executable('fuzz_prt_resealed', 'fuzz_prt.c', c_args : ['-DPRT_FUZZ_RESEAL'],
    dependencies : test_dep, link_args : fuzz_link, link_language : 'cpp')
else
  message('fuzz targets need clang (CC=clang CXX=clang++); only make_prt_seed is built')
endif
