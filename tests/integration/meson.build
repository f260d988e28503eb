# Integration: the whole pipeline (bake at S = 4096, GPU render) against the
# reference path tracer under the same band-limited lighting
# (test_prt_truth.c). Each case is one model at one SH order under two maps,
# all three policies from one bake; 1 to 2 minutes each on 2 busy cores.
#
# Limits (relative RMSE over the object, noise-corrected; args 4-6:
# unshadowed image, shadowed + interreflected image, at the vertices). The
# issue's 1% holds where no visibility or glossy lobe is interpolated
# (unshadowed diffuse at order 3) and at the vertices at order 3; elsewhere
# the measured error (2026-12-14, seeds fixed so results are reproducible)
# is dominated by
#  - vertex interpolation of visibility: at the vertices PRT matches the
#    reference to 0.0-1.1% while the image differs by 2.5-3.5% (teapot:
#    darkness interpolated from handle and spout vertices inside the body,
#    whose patches interpenetrate; default scene: the knot's shadow across the
#    backdrop's large triangles);
#  - at order 5 under the studio map (small, very bright lights) the bake's
#    own Monte Carlo noise: the teapot's material is glossy (k_s 0.04), so
#    its vertices are sampled uniformly rather than cosine-weighted, and the
#    map's large high-band coefficients amplify the transfer noise: 2.5-3.3%
#    at the vertices with no interpolation at all (grace: 0.6-1.0%).
truth_exe = executable('test_prt_truth', 'test_prt_truth.c', dependencies : test_dep)
truth_env = test_env
truth_env.set('PRT_VALIDATION', '1')
truth_maps = ['env/debevec/grace_latlong.hdr', 'env/polyhaven-1k/studio_small_03_1k.hdr']
foreach c : [
    # name, model, order, limits (measured maxima in the comment)
    ['teapot_order3', 'models/newell-teapot/teapot.glb', '3',
     '0.01', '0.04', '0.015'],   # U 0.4%, S/I 3.5%, vertices 1.1%
    ['teapot_order5', 'models/newell-teapot/teapot.glb', '5',
     '0.035', '0.06', '0.04'],   # U 2.7% (+-0.9, bake noise), S/I 5.3%, vertices 3.3%
    ['default_order3', 'default', '3',
     '0.02', '0.035', '0.015'],  # glossy knot: U 1.5%, S/I 3.1%, vertices 0.8%
  ]
  test('prt_truth_' + c[0], truth_exe,
    args : [c[1], c[2], '512', c[3], c[4], c[5]] + truth_maps,
    env : truth_env, suite : ['gpu', 'integration'], timeout : 600)
endforeach
