prt_sources += files('sh_eval.c')
