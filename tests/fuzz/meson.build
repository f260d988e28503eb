# libFuzzer targets, one per loader (-Dfuzz=true, clang only). scripts/fuzz.sh
# builds them in build-fuzz/ and runs each for a bounded time from the seed
# corpus in tests/fuzz/corpus/<target>/.
if get_option('fuzz')
  fuzz_args = ['-fsanitize=fuzzer,address,undefined']
  fuzz_targets = {
    'fuzz_image' : files('fuzz_image.c'),
  }
  foreach name, src : fuzz_targets
    executable(name, src,
      dependencies : test_dep,
      c_args : fuzz_args,
      link_args : fuzz_args)
  endforeach
endif
