prt_exe = executable('prt',
  'main.c', 'cli.c', 'app_util.c',
  'cmd_project.c', 'cmd_bake.c', 'cmd_info.c', 'cmd_render.c', 'cmd_view.c',
  'cmd_reference.c', 'cmd_compare.c', 'cmd_sky.c', 'cmd_scene.c', 'cmd_compress.c', 'compress_run.c',
  'bench/cmd_bench.c', 'bench/bench_sh.c', 'bench/bench_bake.c', 'bench/bench_render.c',
  'bench/bench_table.c', 'bench/bench_compress.c',
  c_args : ['-DPRT_VERSION="' + meson.project_version() + '"'],
  dependencies : [libprt_dep],
  install : true)
