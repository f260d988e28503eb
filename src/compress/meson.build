# Clustered PCA of transfer (prt compress). LAPACKE + OpenBLAS for the
# per-cluster eigenproblems (cpca_basis.c).
prt_sources += files('compress.c', 'cpca_fit.c', 'cpca_basis.c', 'cpca_kernels.c', 'cpca_measure.c')
prt_deps += [dependency('lapacke'), dependency('openblas')]
