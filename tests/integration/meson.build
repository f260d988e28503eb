# Integration: the whole pipeline (bake at S = 4096, GPU render) against the
# reference path tracer under the same band-limited lighting, and at the
# vertices under the full map (test_prt_truth.c). Each case is one model at
# one SH order under two maps, all three policies from one bake.
#
# Cases bake their model subdivided (MODEL@L, prt bake --subdivide L: 4^L
# times the triangles on the same surface), since per-vertex transfer is
# interpolated across triangles: at the original tessellation the image
# errors were 1.3-5.3% on the teapot and 1.5-3.1% on the default scene
# (2026-12-14), against 0.0-0.9% at the vertices.
#
# Metric (image/compare_noisy.h): relative RMSE over the object against the
# band-limited truth, the reference's own per-pixel noise taken out
# (unbiased, signed), and the check B + 2 sd <= L^2 T, i.e. the 97.7% upper
# bound within the limit. The reference starts at SPP samples per pixel and
# doubles (up to 8 x SPP) until its resolution is at most half the limit; a
# case still noisier than its limit fails as unresolved.
#
# Limits: the claim itself, 1% relative RMSE, for every image, policy and
# order (args 4-5), and 1% at the vertices (arg 6; interreflected gets 0.5%
# more there: the bake gathers its bounce from the previous bounce's transfer
# interpolated at the hit points, bake.h, and the reference does not - an
# approximation of the method that the image limit still bounds).
truth_exe = executable('test_prt_truth', 'test_prt_truth.c', dependencies : test_dep)
truth_env = test_env
truth_env.set('PRT_VALIDATION', '1')
truth_maps = ['env/debevec/grace_latlong.hdr', 'env/polyhaven-1k/studio_small_03_1k.hdr']
foreach c : [
    # name, model@subdivision, order
    ['teapot_order3', 'models/newell-teapot/teapot.glb@2', '3'],
    ['teapot_order5', 'models/newell-teapot/teapot.glb@2', '5'],
    ['bunny_order3', 'models/stanford-bunny/bunny.glb@1', '3'],
    ['bunny_order5', 'models/stanford-bunny/bunny.glb@1', '5'],
    ['default_order3', 'default@1', '3'],
    ['default_order5', 'default@1', '5'],
  ]
  test('prt_truth_' + c[0], truth_exe,
    args : [c[1], c[2], '1024', '0.01', '0.01', '0.01'] + truth_maps,
    env : truth_env, suite : ['gpu', 'integration'], timeout : 1200)
endforeach
