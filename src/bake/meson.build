prt_sources += files('transfer.c', 'bake.c', 'bake_embree.c', 'bake_samples.c',
  'bake_buried.c')
prt_deps += embree_dep
