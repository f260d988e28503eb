prt_sources += files('transfer.c')
