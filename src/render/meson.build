prt_sources += files('renderer.c', 'light.c')
