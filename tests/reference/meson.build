# tests for src/reference (scenes built in code: tests/reference/ref_scenes.h)
foreach t : [
    ['ref_furnace', ['cpu']],
  ]
  test(t[0], executable('test_' + t[0], 'test_' + t[0] + '.c', dependencies : test_dep),
    env : test_env, suite : t[1], timeout : 60)
endforeach
