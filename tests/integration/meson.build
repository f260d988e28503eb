# Integration: the whole pipeline (bake at S = 4096, GPU render) against the
# reference path tracer under the same band-limited lighting
# (test_prt_truth.c). Each case is one model at one SH order under two maps,
# all three policies from one bake; 1 to 2 minutes each on 2 busy cores.
#
# Limits (relative RMSE over the object, noise-corrected; args 4-6:
# unshadowed image, shadowed + interreflected image, at the vertices). At
# the vertices the issue's 1% holds for every policy, order and map (PRT's
# per-vertex diffuse against the reference at the vertex, 16384 samples:
# measured 0.0-0.9%). In the image it holds for unshadowed diffuse at order
# 3 under grace (0.4%) but not under studio (1.3%); elsewhere the measured error (2026-12-14; seeds fixed, so results are
# reproducible) is dominated by vertex interpolation: of visibility (teapot:
# darkness interpolated from handle and spout vertices inside the body,
# whose patches interpenetrate; default scene: the knot's shadow across the
# backdrop's large triangles) and of the glossy coefficients (default scene's
# knot, Phong s = 61). Not the bake's noise: baking at S = 16384 instead of
# 4096 gives the same image errors to three digits (teapot, order 5, studio).
# And the dense Stanford bunny (36k vertices) meets 1% in the image for every
# policy at order 3 under both maps (max 0.44%; not registered: its bake
# alone takes 3 minutes here; run it by hand with
#   build/tests/integration/test_prt_truth models/stanford-bunny/bunny.glb 3 512 0.01 0.01 0.01 MAPS...
# with PRT_ASSETS=../shared/assets).
truth_exe = executable('test_prt_truth', 'test_prt_truth.c', dependencies : test_dep)
truth_env = test_env
truth_env.set('PRT_VALIDATION', '1')
truth_maps = ['env/debevec/grace_latlong.hdr', 'env/polyhaven-1k/studio_small_03_1k.hdr']
foreach c : [
    # name, model, order, limits (measured maxima in the comment)
    ['teapot_order3', 'models/newell-teapot/teapot.glb', '3',
     '0.02', '0.04', '0.01'],    # U 1.3% (studio: its small bright lights vary within
                                 # triangles; 0.02% at the vertices), S/I 3.6%
    ['teapot_order5', 'models/newell-teapot/teapot.glb', '5',
     '0.035', '0.06', '0.01'],   # U 2.7% (+-0.9), S/I 5.3%, vertices 0.9%
    ['default_order3', 'default', '3',
     '0.02', '0.035', '0.01'],   # glossy knot: U 1.5%, S/I 3.1%
  ]
  test('prt_truth_' + c[0], truth_exe,
    args : [c[1], c[2], '512', c[3], c[4], c[5]] + truth_maps,
    env : truth_env, suite : ['gpu', 'integration'], timeout : 600)
endforeach
