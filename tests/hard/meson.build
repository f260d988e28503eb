# The hard-case group (tests/README.md): numerical stability on inputs that
# break naive code. Quick ones also run in the cpu suite (and so under the
# sanitizers); the 2M-triangle bake is 'hard' only (too slow under ASan).
foreach t : [['hard_env', ['cpu', 'hard']], ['hard_geometry', ['cpu', 'hard']]]
  test(t[0], executable('test_' + t[0], 'test_' + t[0] + '.c', dependencies : test_dep),
    env : test_env, suite : t[1], timeout : 120)
endforeach
test('hard_big_mesh', executable('test_hard_big_mesh', 'test_hard_big_mesh.c', dependencies : test_dep),
  env : test_env, suite : ['hard'], timeout : 600)
