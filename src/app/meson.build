prt_exe = executable('prt',
  'main.c', 'cli.c',
  'cmd_project.c', 'cmd_bake.c', 'cmd_info.c', 'cmd_render.c', 'cmd_view.c',
  'cmd_reference.c', 'cmd_compare.c', 'cmd_bench.c', 'cmd_sky.c', 'cmd_scene.c',
  'bench_sh.c', 'bench_bake.c', 'bench_render.c', 'bench_table.c',
  c_args : ['-DPRT_VERSION="' + meson.project_version() + '"'],
  dependencies : [libprt_dep],
  install : true)
