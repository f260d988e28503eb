# The renderer; renderer_internal.h says which file holds what.
prt_sources += files('renderer.c', 'mesh.c', 'relight.c', 'relight_cpca.c', 'raster.c', 'target.c', 'frame.c')
