prt_sources += files('error.c', 'fileio.c', 'rotation.c', 'timer.c', 'camera.c', 'cpu.c', 'parallel.c')
