# GPU tests: Vulkan with validation layers (PRT_VALIDATION=1); exit 77 only
# when no Vulkan device exists and PRT_REQUIRE_GPU is unset.
gpu_env = test_env
gpu_env.set('PRT_VALIDATION', '1')
test('gpu_relight', executable('test_relight', 'test_relight.c', dependencies : test_dep),
  env : gpu_env, suite : ['gpu'], timeout : 120)
test('gpu_relight_cpca', executable('test_relight_cpca', 'test_relight_cpca.c', dependencies : test_dep),
  env : gpu_env, suite : ['gpu'], timeout : 120)
