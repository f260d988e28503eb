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
# bound within the limit. The reference starts at SPP samples per pixel (two
# independent halves, which also check its noise estimate) and doubles (up
# to 8 x SPP) until its resolution is at most half the limit; a case still
# noisier than its limit fails as unresolved.
#
# Limits: the claim itself, 1% relative RMSE, for every image, policy and
# order (args 4-5), and 1% at the vertices (arg 6). Interreflected vertices
# get s x 1% + g x 1%, s and g the direct and bounced shares of their values
# (from the reference, per case; s + g between 1 and 1.41): the bounce
# differs from the reference's only by the shadowed transfer's
# interpolation at the hit points (within the image limit) and noise, with
# no SH truncation difference per diffuse bounce, and Minkowski's inequality
# adds the two parts (derived in test_prt_truth.c, where a measured +0.5%
# allowance used to be; default@1 order 3, studio: 1.12% against +0.89%).
#
# Measured 2026-12-17 (machine shared, seeds fixed; image rel RMSE, signed,
# and its 2 sd upper bound, worst policy; the full per-case table is in
# README, Accuracy):
# - teapot@2 order 5: studio S/I +0.53% / +0.69% (<= 0.71% / 0.79%), grace
#   <= 0.49%; unshadowed <= 0.21%; vertices <= 0.27%.
# - default@1 order 3: studio S/I +0.77% / +0.85% (<= 0.88% / 0.94%, the
#   reference at 8192 spp), grace <= 0.63%.
# - teapot@2 order 3: studio S/I +0.51% / +0.70% (<= 0.70% / 0.82%).
# - bunny@1 order 3: studio S/I +0.65% / +0.65% (<= 0.78% / 0.79%).
# Two cases do NOT meet 1% in this configuration, so they are not CI cases
# (a failing case blocks landing) but run in scripts/truth-full.sh, where
# they fail until the method improves (issue 17):
# - default@1 order 5, studio: S +1.07% (<= 1.23%), I +1.24% (<= 1.38%);
#   0.93% / 1.38% already at the vertices (the bake's noise at order 5 or a
#   disagreement of the two implementations, not interpolation).
# - bunny@1 order 5, studio: S +1.07% (<= 1.18%), I +0.95% (<= 1.07%); at
#   the vertices <= 0.35% (interpolation: bunny@2 is the configuration that
#   carries the order-5 claim, 256 x 256 in scripts/truth-full.sh).
truth_exe = executable('test_prt_truth', 'test_prt_truth.c', dependencies : test_dep)
truth_env = test_env
truth_env.set('PRT_VALIDATION', '1')
truth_maps = ['env/debevec/grace_latlong.hdr', 'env/polyhaven-1k/studio_small_03_1k.hdr']
foreach c : [
    # name, model@subdivision, order
    ['teapot_order3', 'models/newell-teapot/teapot.glb@2', '3'],
    ['teapot_order5', 'models/newell-teapot/teapot.glb@2', '5'],
    ['bunny_order3', 'models/stanford-bunny/bunny.glb@1', '3'],
    ['default_order3', 'default@1', '3'],
  ]
  test('prt_truth_' + c[0], truth_exe,
    args : [c[1], c[2], '1024', '0.01', '0.01', '0.01'] + truth_maps,
    env : truth_env, suite : ['gpu', 'integration'], timeout : 1200)
endforeach

# glossy-interreflected (issue 18): the same harness with PRT_TRUTH_POLICY,
# the policy alone (one bounce), the same metric and 1% limits. The default
# scene's knot (19200 of 30663 vertices glossy) reflects itself and lights
# the backdrop. About 110 s of CPU time (bake 4096 samples: the glossy
# chain's N^4 per hit on the knot). The teapot and order 5 with this policy
# are longer: scripts/truth-full.sh runs them.
glossy_truth_env = truth_env
glossy_truth_env.set('PRT_TRUTH_POLICY', 'glossy-interreflected')
test('prt_truth_default_glossy_order3', truth_exe,
  args : ['default@1', '3', '1024', '0.01', '0.01', '0.01'] + truth_maps,
  env : glossy_truth_env, suite : ['gpu', 'integration'], timeout : 1200)
