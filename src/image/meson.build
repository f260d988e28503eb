# OpenImageIO is C++: image_oiio.cpp is the only C++ here and exposes image.h.
prt_sources += files('image_oiio.cpp', 'image.c', 'envmap.c')
prt_deps += oiio_dep
prt_sources += files('compare.c') # image metrics (prt compare, golden tests)
prt_sources += files('compare_noisy.c') # against a noisy reference (integration tests, validate-goldens)
