prt_sources += files('prtfile.c', 'half.c')
