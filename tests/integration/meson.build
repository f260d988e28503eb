# Integration: the whole pipeline (bake, GPU render) against the reference
# path tracer under the same band-limited lighting (test_prt_truth.c).
# Each case is one model at one SH order under two maps, all three policies
# from one bake at S = 4096; each takes 0.5 to 2 minutes on 2 busy cores.
truth_exe = executable('test_prt_truth', 'test_prt_truth.c', dependencies : test_dep)
truth_env = test_env
truth_env.set('PRT_VALIDATION', '1')
truth_maps = ['env/polyhaven-1k/studio_small_03_1k.hdr', 'env/debevec/grace_latlong.hdr']
foreach c : [
    ['teapot', 'models/newell-teapot/teapot.glb'],
    ['default', 'default'],
  ]
  foreach order : ['3', '5']
    test('prt_truth_' + c[0] + '_order' + order, truth_exe,
      args : [c[1], order, '1024'] + truth_maps,
      env : truth_env, suite : ['gpu', 'integration'], timeout : 600)
  endforeach
endforeach
