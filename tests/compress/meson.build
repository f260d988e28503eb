# tests for src/compress
test('compress_cpca', executable('test_cpca', 'test_cpca.c', dependencies : test_dep), env : test_env,
  suite : ['cpu'])
test('compress_file', executable('test_compress_file', 'test_compress_file.c', dependencies : test_dep),
  env : test_env, suite : ['cpu'])
test('compress_cli', find_program('sh'), args : [files('test_compress_cli.sh')], env : test_env,
  depends : prt_exe, suite : ['cli'], timeout : 120)
# The fixed-order kernels built a second time without target clones, under
# other names: the test compares them with the clones the CPU picks.
cpca_kernels_renames = ['-DPRT_NO_SIMD_CLONES']
foreach n : ['dot', 'dot_d', 'dot_df', 'dist2', 'accumulate', 'centre', 'sub_scaled', 'sub_scaled_f', 'divide']
  cpca_kernels_renames += '-Dprt_cpca_@0@=baseline_@0@'.format(n)
endforeach
cpca_kernels_baseline = static_library('cpca_kernels_baseline',
  meson.project_source_root() / 'src/compress/cpca_kernels.c', include_directories : prt_inc,
  c_args : cpca_kernels_renames)
cpca_gemm_baseline = static_library('cpca_gemm_baseline', meson.project_source_root() / 'src/compress/cpca_gemm.c',
  include_directories : prt_inc,
  c_args : ['-DPRT_NO_SIMD_CLONES', '-Dprt_cpca_gemm_nt_f=baseline_gemm_nt_f', '-Dprt_cpca_gemm_nt_d=baseline_gemm_nt_d',
            '-Dprt_cpca_gemm_tn_f=baseline_gemm_tn_f', '-Dprt_cpca_gemm_tn_d=baseline_gemm_tn_d',
            '-Dprt_cpca_gemm_nt_upper_f=baseline_gemm_nt_upper_f', '-Dprt_cpca_gemm_nt_upper_d=baseline_gemm_nt_upper_d',
            '-Dprt_cpca_gemm_nt_rows_f=baseline_gemm_nt_rows_f', '-Dprt_cpca_gemm_nt_rows_d=baseline_gemm_nt_rows_d'])
test('compress_cpca_gemm', executable('test_cpca_gemm', 'test_cpca_gemm.c', dependencies : test_dep,
  link_with : [cpca_gemm_baseline, cpca_kernels_baseline]), env : test_env, suite : ['cpu'])
