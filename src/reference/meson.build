# The reference path tracer (Embree 3).
prt_sources += files('reference.c', 'integrator.c', 'env_sample.c')
prt_deps += embree_dep
