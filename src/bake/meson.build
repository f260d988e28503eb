prt_sources += files('bake.c', 'bake_points.c', 'bake_passes.c', 'bake_buried.c',
  'bake_trace.c', 'bake_bounce.c', 'bake_variance.c', 'bake_embree.c', 'bake_samples.c',
  'bake_kernels.c', 'bake_glossy.c', 'bake_reuse.c', 'bake_fit.c', 'bake_fitted.c', 'bake_refine.c',
  'bake_dense.c', 'bake_pages.c')
prt_deps += embree_dep
