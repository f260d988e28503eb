# Integration: the whole pipeline (bake at S = 4096, GPU render) against the
# reference path tracer under the same band-limited lighting
# (test_prt_truth.c). Each case is one model at one SH order under two maps,
# all three policies from one bake; 1 to 2 minutes each on 2 busy cores.
#
# Every case bakes its model subdivided once (MODEL@1, prt bake --subdivide
# 1: 4x the triangles on the same surface), since per-vertex transfer is
# interpolated across triangles: at the original tessellation the image
# errors were 1.3-5.3% on the teapot and 1.5-3.1% on the default scene
# (2026-12-14), against 0.0-0.9% at the vertices.
#
# Limits (relative RMSE over the object, noise-corrected; args 4-6:
# unshadowed image, shadowed + interreflected image, at the vertices),
# measured 2026-12-14 (seeds fixed, so results are reproducible):
# - at the vertices the issue's 1% holds for every policy, order and map
#   (PRT's per-vertex diffuse against the reference at the vertex, 16384
#   samples: 0.0-0.9%);
# - unshadowed images meet 1% everywhere (teapot 0.13-0.44%, default 0.0%);
# - shadowed and interreflected images meet it on the default scene (at most
#   0.55%, +-1.1% from the reference's noise; limit 1.5% for that
#   uncertainty) but not on the teapot (1.9-3.4%): three pixels where the
#   spout enters the body carry most of it (2.6% -> 1.3% without them, order
#   3, studio). The Newell teapot's patches interpenetrate, so vertices of
#   the spout and handle inside the body are dark, and triangles that cross
#   the body interpolate that darkness outside; subdividing twice does not
#   help (2.7-3.3%). Not the bake's noise: S = 16384 instead of 4096 gives
#   the same image errors to three digits.
# The dense Stanford bunny (36k vertices) meets 1% in the image for every
# policy at order 3 under both maps without subdivision (max 0.44%; not
# registered: its bake alone takes 3 minutes here; run it by hand with
#   build/tests/integration/test_prt_truth models/stanford-bunny/bunny.glb 3 512 0.01 0.01 0.01 MAPS...
# with PRT_ASSETS=../shared/assets).
truth_exe = executable('test_prt_truth', 'test_prt_truth.c', dependencies : test_dep)
truth_env = test_env
truth_env.set('PRT_VALIDATION', '1')
truth_maps = ['env/debevec/grace_latlong.hdr', 'env/polyhaven-1k/studio_small_03_1k.hdr']
foreach c : [
    # name, model@subdivision, order, limits (measured maxima in the comment)
    ['teapot_order3', 'models/newell-teapot/teapot.glb@1', '3',
     '0.01', '0.03', '0.01'],    # U 0.34%, S/I 2.6%, vertices 0.6%
    ['teapot_order5', 'models/newell-teapot/teapot.glb@1', '5',
     '0.01', '0.04', '0.01'],    # U 0.44%, S/I 3.4%, vertices 0.6%
    ['default_order3', 'default@1', '3',
     '0.01', '0.015', '0.01'],   # U 0.0%, S/I 0.55% (+-1.1%), vertices 0.9%
  ]
  test('prt_truth_' + c[0], truth_exe,
    args : [c[1], c[2], '512', c[3], c[4], c[5]] + truth_maps,
    env : truth_env, suite : ['gpu', 'integration'], timeout : 600)
endforeach
