# The reference path tracer (Embree 3); reference_internal.h says which file
# holds what.
prt_sources += files('ref_scene.c', 'ref_light.c', 'env_sample.c', 'ref_integrator.c',
  'ref_render.c')
prt_deps += embree_dep
