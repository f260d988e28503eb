prt_sources += files()
