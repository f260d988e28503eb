# Integration: the whole pipeline (bake at S = 4096, GPU render) against the
# reference path tracer under the same band-limited lighting, and at the
# vertices under the full map (test_prt_truth.c). Each case is one model at
# one SH order under two maps, all three policies from one bake.
#
# Cases bake their model subdivided (MODEL@L, prt bake --subdivide L: 4^L
# times the triangles on the same surface), since per-vertex transfer is
# interpolated across triangles: at the original tessellation the image
# errors were 1.3-5.3% on the teapot and 1.5-3.1% on the default scene
# (2026-12-14), against 0.0-0.9% at the vertices. The teapot at order 3
# instead bakes its own mesh fitted and refined (issue 17, bake_fit.h:
# MODEL:least-squares:adaptive=T:depth=D:budget=R as prt bake --fit
# least-squares --adaptive T --max-depth D --vertex-budget R): 4673
# vertices (1.28x its 3644) from 17.7k traced points (round 0's 13.6k
# samples and the 4.0k round 1 had not met: refinement rounds reuse the
# points they met before, bake.h "Reuse"; about 31k before that), against
# @2's 52.6k vertices and points: the same 1% at about a third of the bake
# (the teapot is all glossy: the bake's cost goes with its points). At
# order 5 the fitted bake meets 1% only with denser least-squares samples
# (:levels=2, 4750 vertices: studio S/I +0.76% / +0.74%, <= 0.83% / 0.82%,
# every check passes, 2026-12-17), which trace 71k points, more than @2's
# 52.6k; with level 2 only inside the triangles whose level-1 samples
# disagree (:sample-threshold=0.03, bake_fit.h: 3223 of 8406 triangles)
# it traces 39.7k and still passes every check (4744 vertices, 1.30x:
# studio S/I +0.83% / +0.83%, <= 0.90% / 0.92%, 2026-12-17), so
# teapot_order5 bakes that instead of @2: 141 CPU s for the whole case
# against @2's 175 (back to back, machine shared; README Performance).
# Since 2026-12-17 (v17b) with :smooth-refine:moved-samples (refinement's
# new vertices on the Phong tessellation, moved buried samples in the fit,
# bake_fit.h), the configuration that also meets 1% at 256 x 256 (all 55
# checks; README Accuracy, issue 17): here studio S/I +0.79% / +0.82%
# (<= 0.86% / 0.92%), grace <= 0.75%, 144 CPU s, 40.2k points traced. The
# least-squares fit is not checked at the vertices (51 checks against @2's
# 70: its vertices are not its samples). The bunny
# at order 3 bakes order 5's configuration since 2026-12-18: least squares
# on its own 35947 vertices alone (1.0x, 140k traced points, the same point
# set as @1's) passes every check here but misses 1% at 256 x 256 (studio
# S/I +1.00% / +1.00%, <= 1.04% / 1.05%), while + adaptive 0.05 d1 b1.5 with
# --smooth-refine --moved-samples (38757 vertices, 1.08x, 155k points) meets
# it there (studio S/I <= 0.60% / 0.61%) and here (all 55 checks, worst U
# studio +0.37% <= 0.38%; 325 CPU s at load 4-13 against 276-372 for least
# squares alone, measured list below; README Accuracy). The default scene at order 3 (default_order3 and
# default_glossy_order3) bakes its fitted configuration (as default_order5)
# since 2026-12-17: default@1 fails the bounce premise below (hit_point_check,
# studio +3.25%, <= 3.56%), so its derived interreflected vertex limit is not
# backed; the fitted bake meets 1% in every image check at 96 and 256 (README
# Accuracy) and traces fewer points (84 vs 111 s wall, 2026-12-17), but, as a
# least-squares fit, gets no vertex check. default@1 stays in
# scripts/truth-full.sh.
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
# That premise, the bounce's interpolation error within the image limit, is
# checked at the bounce's own hit points (hit_point_check, issue 20: 256
# cosine rays from each vertex of the vertex check, the shadowed transfer
# interpolated at each hit against the reference there, the error of the
# bounce relative to the bounce, B + 2 sd <= (1%)^2 T), where the camera does
# not look too. Measured 2026-12-17 (machine shared): teapot@2 order 5 grace
# +0.22% (<= 0.32%), sphere-plate order 3 <= 0.20%, but default@1 order 3
# FAILS it: grace +1.20% (<= 1.33%), studio see README (the floor under the
# thin plate and the knot, interpolated across their contact shadows: hits
# on the backdrop +1.9% one by one under grace), so its derived
# interreflected vertex limit is not backed by the method there.
#
# Measured 2026-12-17 (machine shared, seeds fixed; image rel RMSE, signed,
# and its 2 sd upper bound, worst policy; the full per-case table is in
# README, Accuracy):
# - teapot@2 order 5 (the CI case until 2026-12-17): studio S/I +0.53% / +0.69% (<= 0.71% / 0.79%), grace
#   <= 0.49%; unshadowed <= 0.21%; vertices <= 0.27%.
# - default@1 order 3: studio S/I +0.77% / +0.85% (<= 0.88% / 0.94%, the
#   reference at 8192 spp), grace <= 0.63%.
# - teapot order 3, least squares + adaptive 0.05, depth 1, budget 1.5
#   (4673 vertices), with reuse: studio S/I +0.65% / +0.82% (<= 0.80% /
#   0.93%, the reference at 2048 spp for I), grace <= 0.67%, unshadowed
#   <= 0.53% (2026-12-17; before reuse +0.64% / +0.81%; teapot@2 had studio
#   S/I +0.51% / +0.70%). At 256 x 256 it misses: studio S +0.96%
#   (<= 1.01%); with :levels=2 it passes there (studio S +0.80%, <= 0.85%),
#   scripts/truth-full.sh. With :smooth-refine:moved-samples (2026-12-18,
#   x17d) studio S falls to +0.54% (<= 0.71%) but studio I rises past the
#   limit, +0.96% (<= 1.08%; either flag alone +0.91% / +0.95%, <= 1.03% /
#   1.06%, the same 2048-spp reference), so this case stays flat and the
#   flags opt-in; at 256 x 256 the two pass every check (studio S/I <=
#   0.80% / 0.79%, truth-full.sh). On the default scene they change
#   nothing (no buried samples; every refined edge's Phong midpoint is its
#   flat one: the same points traced, the same figures; README issue 17).
# - bunny@1 order 3 (the CI case until 2026-12-17): studio S/I +0.65% /
#   +0.65% (<= 0.78% / 0.79%), grace <= 0.42%; 79 checks.
# - bunny order 3, least squares (35947 vertices, 1.0x): studio U/S/I
#   +0.80% / +0.84% / +0.73% (<= 0.81% / 0.95% / 0.86%), grace <= 0.59%;
#   55 checks. Back to back with bunny@1 (load 6-15, 2026-12-17): 372 CPU s
#   (12:56 wall, 1.0 GB peak) against @1's 363 (12:39, 1.0 GB; the fit
#   19 s wall); again at load 0.4-6: 276 CPU s (6:03) against 283 (7:01).
#   With :adaptive=0.05:depth=1:budget=1.5 (38757 vertices, 1.08x, 153k
#   points) studio S/I <= 0.67% / 0.66%, U <= 0.38%, 276 CPU s (5:03) in
#   the same series: more margin for 1.09x the points and bytes.
#   Less margin than @1 (S <= 0.95% against
#   0.78%), chiefly unshadowed (0.81% against 0.28%: the noisy normals'
#   variation inside the triangles, which 1.0x the vertices cannot follow).
# Two cases do NOT meet 1% in this configuration, so they are not CI cases
# (a failing case blocks landing) but run in scripts/truth-full.sh, where
# they fail until the method improves (issue 17):
# - default@1 order 5, studio: S +1.07% (<= 1.23%), I +1.24% (<= 1.38%);
#   0.93% / 1.38% already at the vertices (the bake's noise at order 5 or a
#   disagreement of the two implementations, not interpolation). Its
#   order-5 claim is carried by the scene's own mesh fitted by least squares
#   with adaptive refinement 0.02, depth 2, budget 2 (8086 vertices): every
#   policy, both maps within 1% (worst +0.59%, <= 0.72%; 2026-12-17, with
#   reuse: 205 s of CPU for both maps), the CI case default_order5 below;
#   the knot under glossy-interreflected in the same configuration is the
#   CI case default_glossy_order5.
# - bunny@1 order 5, studio: S +1.07% (<= 1.18%), I +0.95% (<= 1.07%); at
#   the vertices <= 0.35% (interpolation: bunny@2 is the configuration that
#   carries the order-5 claim, 256 x 256 in scripts/truth-full.sh). Least
#   squares on its own vertices (the order-3 CI configuration) misses too:
#   studio S +1.27% (<= 1.33%), I +1.02% (<= 1.13%), 2026-12-17 (README).
truth_exe = executable('test_prt_truth', 'test_prt_truth.c', dependencies : test_dep)
truth_env = test_env
truth_env.set('PRT_VALIDATION', '1')
truth_maps = ['env/debevec/grace_latlong.hdr', 'env/polyhaven-1k/studio_small_03_1k.hdr']
# The default scene's fitted configuration (issue 17), which its cases bake.
default_fitted = 'default:least-squares:adaptive=0.02:depth=2:budget=2'
foreach c : [
    # name, model@subdivision or model:fit options, order
    ['teapot_order3', 'models/newell-teapot/teapot.glb:least-squares:adaptive=0.05:depth=1:budget=1.5', '3'],
    ['teapot_order5', 'models/newell-teapot/teapot.glb:least-squares:adaptive=0.05:depth=1:budget=1.5:levels=2:sample-threshold=0.03:smooth-refine:moved-samples', '5'],
    ['bunny_order3', 'models/stanford-bunny/bunny.glb:least-squares:adaptive=0.05:depth=1:budget=1.5:smooth-refine:moved-samples', '3'],
    # The bunny at order 5 (2026-12-17, lead, idle AVX2 VM): least squares +
    # adaptive refinement with the refinement's vertices on the smooth surface
    # and moved buried samples in the fit: 38457 vertices (1.07x), 154k points
    # traced; all 55 checks, studio U/S/I +0.47% / +0.72% / +0.59% (<= 0.49% /
    # 0.87% / 0.76%), grace <= 0.49%; 342 CPU s, 4.1 GiB peak. Without the two
    # flags it misses (studio S <= 1.05%; @1 <= 1.18%).
    ['bunny_order5', 'models/stanford-bunny/bunny.glb:least-squares:adaptive=0.05:depth=1:budget=1.5:smooth-refine:moved-samples', '5'],
    ['default_order3', default_fitted, '3'],
  ]
  test('prt_truth_' + c[0], truth_exe,
    args : [c[1], c[2], '1024', '0.01', '0.01', '0.01'] + truth_maps,
    env : truth_env, suite : ['gpu', 'integration'], timeout : 1200)
endforeach

# The default scene at order 5 (issue 20): its own mesh fitted by least
# squares with adaptive refinement (see above; default@1 misses 1% at order
# 5 in the images), the reference starting at 2048 spp since the studio
# image needs up to 16384 to resolve the 1% limit (resolution at most half
# of it). Measured 2026-12-17 on the merged code: studio S/I +0.52% / +0.51%
# (<= 0.65% / 0.64%), grace S/I +0.59% / +0.50% (<= 0.72% / 0.63%),
# unshadowed <= 0.20%; 3.4 CPU minutes.
test('prt_truth_default_order5', truth_exe,
  args : [default_fitted, '5', '2048', '0.01', '0.01', '0.01'] + truth_maps,
  env : truth_env, suite : ['gpu', 'integration'], timeout : 1200)

# Compressed transfer (issue 16): the fitted default scene rendered from its
# transfer compressed by clustered PCA (PRT_TRUTH_COMPRESS=K,P; at order 5
# prt compress's defaults, the glossy matrices at K 64 P 8; at order 3 the
# joint items of prt compress --joint, K 64 P 16, diffuse vectors beside the
# glossy matrices). Limit: the claim itself, 1%, now for the compressed
# runtime's whole error (compression's own share is checked against the
# uncompressed render in tests/render, render_cpca_*). Measured 2026-12-18
# (lead, machine shared, load 4-6): order 5 (glossy relative error 5.6%
# shadowed, 5.9% interreflected) all 58 checks, grace S/I +0.59% / +0.51%
# (<= 0.72% / 0.64%), studio S/I +0.56% / +0.52% (<= 0.68% / 0.64%), 284 CPU
# s (default_order5 uncompressed: +0.59% / +0.50%, +0.52% / +0.51%); order 3
# joint (1.1% / 1.8%) all 58, grace S/I +0.59% / +0.49% (<= 0.75% / 0.67%),
# studio +0.31% / -0.08% (<= 0.49% / 0.47%), 164 CPU s.
compressed_truth_env = truth_env
compressed_truth_env.set('PRT_TRUTH_COMPRESS', '64,8')
test('prt_truth_default_compressed_order5', truth_exe,
  args : [default_fitted, '5', '2048', '0.01', '0.01', '0.01'] + truth_maps,
  env : compressed_truth_env, suite : ['gpu', 'integration'], timeout : 1200)
joint_truth_env = truth_env
joint_truth_env.set('PRT_TRUTH_COMPRESS', '64,16')
joint_truth_env.set('PRT_TRUTH_COMPRESS_JOINT', '1')
test('prt_truth_default_joint_order3', truth_exe,
  args : [default_fitted, '3', '1024', '0.01', '0.01', '0.01'] + truth_maps,
  env : joint_truth_env, suite : ['gpu', 'integration'], timeout : 1200)

# glossy-interreflected (issue 18): the same harness with PRT_TRUTH_POLICY,
# the policy alone (one bounce), the same metric and 1% limits. The default
# scene's knot (19200 of 30663 vertices glossy) reflects itself and lights
# the backdrop. About 110 s of CPU time (bake 4096 samples: the glossy
# chain's N^4 per hit on the knot). At order 5 the knot is baked as
# default_order5 above (default@1 misses there: studio +1.04%, <= 1.19%);
# measured 2026-12-17: grace +0.51% (<= 0.64%), studio +0.51% (<= 0.64%),
# about 470 s of CPU for both maps (glossy-interreflected bakes do not reuse
# points).
glossy_truth_env = truth_env
glossy_truth_env.set('PRT_TRUTH_POLICY', 'glossy-interreflected')
test('prt_truth_default_glossy_order3', truth_exe,
  args : [default_fitted, '3', '1024', '0.01', '0.01', '0.01'] + truth_maps,
  env : glossy_truth_env, suite : ['gpu', 'integration'], timeout : 1200)
test('prt_truth_default_glossy_order5', truth_exe,
  args : [default_fitted, '5', '2048', '0.01', '0.01', '0.01'] + truth_maps,
  env : glossy_truth_env, suite : ['gpu', 'integration'], timeout : 1800)

# A glossy sphere over a diffuse plate (model "sphere-plate", built by the
# harness: truth_scenes.h; rho_d 0.2, k_s 0.4, Phong 4 over rho_d 0.6): the
# light the sphere's lobe sends onto the plate (glossy to diffuse) is what
# glossy-interreflected adds, so these cases also bake interreflected
# (PRT_TRUTH_CONTRAST) and require its image to miss the glossy reference by
# more than the limit (-2 sd), i.e. a PRT computing the old policy fails
# them. Same metric and 1% limits as above; the sphere is tessellated finely
# (128 x 64) since its glossy matrices are interpolated across triangles
# (with k_s 0.6 at order 3 under studio: 48 x 24 left 1.53%, 96 x 48 0.79%,
# 128 x 64 0.55%; k_s 0.4 keeps order 5's reference resolvable within 8x
# SPP). Measured 2026-12-17 (machine shared; image rel RMSE, signed, its 2 sd
# upper bound, the reference's spp; the contrast: interreflected against the
# same reference, its -2 sd bound), also in README, Accuracy:
# - order 3: grace +0.34% (<= 0.55%, 1024 spp), contrast 2.2%; studio +0.15%
#   (<= 0.49%, 4096 spp), contrast 4.1%. 48 s CPU.
# - order 5: grace -0.19% (<= 0.40%, 1024 spp), contrast 2.0%; studio +0.70%
#   (<= 0.83%, 8192 spp), contrast 3.8%. 84 s CPU.
# What is left is mostly at the sphere's outline (grazing views).
glossy_contrast_env = glossy_truth_env
glossy_contrast_env.set('PRT_TRUTH_CONTRAST', 'interreflected')
foreach o : ['3', '5']
  test('prt_truth_sphere_plate_glossy_order' + o, truth_exe,
    args : ['sphere-plate', o, '1024', '0.01', '0.01', '0.01'] + truth_maps,
    env : glossy_contrast_env, suite : ['gpu', 'integration'], timeout : 1200)
endforeach

# The teapot made glossy (PRT_TRUTH_GLOSSY=0.4,4: k_s 0.4, Phong 4 on every
# material, rho_d x 0.6; its glTF's k_s is 0.04), glossy-interreflected alone,
# subdivided twice onto its smooth surface (MODEL@2:smooth, prt bake --subdivide
# 2 --smooth-subdivide). Same metric and 1% limits. Why smooth: the glTF's flat
# facets carry smooth normals, and a direction above a normal's horizon but
# below the facet's plane is blocked for every point inside the facet (the
# reference) but open at its corners and creases (the bake's vertices); at the
# outline the Phong lobe about the grazing reflection sits on that wedge
# (the shadow terminator, README "Accuracy"). Flat subdivision keeps the
# wedge: teapot@2 measured grace +1.06% (<= 1.16%), studio +2.49% (<= 2.58%);
# least squares on the glTF mesh (its samples on the facets' edges, open like
# the vertices) +1.41% / +3.14%, with adaptive refinement 0.05 +1.38% (grace);
# on the smooth surface the wedge shrinks with each level. Measured 2026-12-17
# (machine shared; flat @2 at order 5 had +1.27% / +3.45%):
# - order 3: grace +0.20% (<= 0.43%, 2048 spp), studio +0.70% (<= 0.82%, 8192
#   spp); 126 s CPU.
# - order 5: grace +0.42% (<= 0.61%, 2048 spp), studio +0.78% (<= 0.92%, 8192
#   spp, resolution 0.49%); 206 s CPU, 1.7 GB.
glossy_teapot_env = glossy_truth_env
glossy_teapot_env.set('PRT_TRUTH_GLOSSY', '0.4,4')
foreach o : ['3', '5']
  test('prt_truth_teapot_glossy_order' + o, truth_exe,
    args : ['models/newell-teapot/teapot.glb@2:smooth', o, '1024', '0.01', '0.01', '0.01'] + truth_maps,
    env : glossy_teapot_env, suite : ['gpu', 'integration'], timeout : 1200)
endforeach
