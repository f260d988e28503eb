# Integration: the whole pipeline (bake at S = 4096, GPU render) against the
# reference path tracer under the same band-limited lighting
# (test_prt_truth.c). Each case is one model at one SH order under two maps,
# all three policies from one bake; 1 to 5 minutes each on 2 cores.
#
# Cases bake their model subdivided (MODEL@L, prt bake --subdivide L: 4^L
# times the triangles on the same surface), since per-vertex transfer is
# interpolated across triangles: at the original tessellation the image
# errors were 1.3-5.3% on the teapot and 1.5-3.1% on the default scene
# (2026-12-14), against 0.0-0.9% at the vertices. The teapot takes two
# levels: at one, order 5 under the studio map left 1.4% (shadowed) and 1.7%
# (interreflected), spread over the handle and lid; two give 0.96% / 0.98%.
#
# Limits (relative RMSE over the object, noise-corrected; args 4-6:
# unshadowed image, shadowed + interreflected image, at the vertices),
# measured 2026-12-15 (seeds fixed, so results are reproducible); the issue's
# 1% holds for every case:
# - teapot@2: unshadowed <= 0.18%, shadowed/interreflected <= 0.70% at order
#   3 and <= 0.98% (+-0.2% from the reference's noise) at order 5; at the
#   vertices <= 0.2%. The Newell teapot's patches interpenetrate: spout and
#   handle vertices inside the body were dark and bled over the triangles
#   crossing it (1.9-3.4% before the bake found and moved them, bake.h
#   "Buried points"); those vertices are left out of the vertex check.
#   Order 5's limit keeps 0.2% over the measured 0.98% for that uncertainty.
# - default@1: unshadowed 0.0%, shadowed/interreflected at most 0.55% (+-1.1%
#   from the reference's noise under studio; limit 1.5% for that
#   uncertainty), vertices <= 0.9%.
# - bunny@1: the dense Stanford scan (36k vertices) still needs one level:
#   its normals vary so much from vertex to vertex that interpolating the
#   per-vertex transfer across its triangles left 0.6-1.4% at order 3 and
#   0.6-1.6% at order 5 unsubdivided (studio worst); subdivided once (140k
#   vertices, 2-3 minute bakes, 3.5 GB here): U <= 0.29%, S/I <= 0.63% at
#   order 3 and <= 0.94% +-0.2 at order 5. At full size (256 x 256) order 5
#   under studio needs a second level (1.16% / 1.19% at one, 0.78% / 0.92%
#   at two: 557k vertices, 19 minutes, 12.5 GB), which scripts/bench.sh
#   --truth runs instead of the suite.
truth_exe = executable('test_prt_truth', 'test_prt_truth.c', dependencies : test_dep)
truth_env = test_env
truth_env.set('PRT_VALIDATION', '1')
truth_maps = ['env/debevec/grace_latlong.hdr', 'env/polyhaven-1k/studio_small_03_1k.hdr']
foreach c : [
    # name, model@subdivision, order, limits (measured maxima in the comment)
    ['teapot_order3', 'models/newell-teapot/teapot.glb@2', '3',
     '0.01', '0.01', '0.01'],    # U 0.13%, S/I 0.70%, vertices 0.11%
    ['teapot_order5', 'models/newell-teapot/teapot.glb@2', '5',
     '0.01', '0.012', '0.01'],   # U 0.18%, S/I 0.98% +- 0.2, vertices 0.20%
    ['bunny_order3', 'models/stanford-bunny/bunny.glb@1', '3',
     '0.01', '0.01', '0.01'],    # U 0.26%, S/I 0.63%, vertices 0.22%
    ['bunny_order5', 'models/stanford-bunny/bunny.glb@1', '5',
     '0.01', '0.012', '0.01'],   # U 0.29%, S/I 0.94% +- 0.2, vertices 0.26%
    ['default_order3', 'default@1', '3',
     '0.01', '0.015', '0.01'],   # U 0.0%, S/I 0.55% (+-1.1%), vertices 0.9%
  ]
  test('prt_truth_' + c[0], truth_exe,
    args : [c[1], c[2], '512', c[3], c[4], c[5]] + truth_maps,
    env : truth_env, suite : ['gpu', 'integration'], timeout : 1200)
endforeach

# glossy-interreflected (issue 18): the same harness with PRT_TRUTH_POLICY,
# the policy alone (one bounce). The default scene's knot (19200 of 30663
# vertices glossy) reflects itself and lights the backdrop. Measured
# 2026-12-17 (2-core EPYC, shared): grace 0.49% +- 0.18, studio 0.00% +- 1.0
# (the reference's noise, as default_order3 above: limit 1.5% for it),
# vertices 0.37% / 0.87%. About 110 s of CPU time (bake 4096 samples: the
# glossy chain's N^4 per hit on the knot). The teapot, the bunny and order 5
# with this policy are longer: scripts/bench.sh --truth runs them.
glossy_truth_env = truth_env
glossy_truth_env.set('PRT_TRUTH_POLICY', 'glossy-interreflected')
test('prt_truth_default_glossy_order3', truth_exe,
  args : ['default@1', '3', '512', '0.01', '0.015', '0.01'] + truth_maps,
  env : glossy_truth_env, suite : ['gpu', 'integration'], timeout : 1200)
