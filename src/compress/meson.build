# Clustered PCA of transfer (prt compress). The products are fixed-order
# kernels of our own (cpca_gemm.c) and the symmetric eigenproblems go to
# Eigen (cpca_eigen.cpp), built scalar and without fused multiply-adds so
# that the fit's output is the same on every CPU (no BLAS chosen at load time).
prt_sources += files('compress.c', 'cpca_fit.c', 'cpca_basis.c', 'cpca_kernels.c', 'cpca_gemm.c', 'cpca_measure.c',
  'cpca_work.c')
cpca_eigen_lib = static_library('cpca_eigen', 'cpca_eigen.cpp',
  include_directories : prt_inc,
  dependencies : dependency('eigen3', include_type : 'system'), # its headers' warnings are not ours (-Werror in CI)
  cpp_args : ['-ffp-contract=off', '-DEIGEN_DONT_VECTORIZE'])
prt_deps += [declare_dependency(link_with : cpca_eigen_lib)]
