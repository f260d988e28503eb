prt_sources += files('transfer.c', 'prtfile.c', 'half.c', 'cpca.c')
