prt_sources += files('sh_eval.c', 'sh_project.c', 'sh_rotate.c', 'sh_zonal.c')
