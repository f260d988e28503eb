/* Benchmarks behind `prt bench SECTION` (cmd_bench.c dispatches). Each prints
 * medians of several runs with ratios against a baseline measured in the same
 * run, and returns an exit status. Benchmarks are never timed tests. */
#ifndef PRT_APP_BENCH_BENCH_H
#define PRT_APP_BENCH_BENCH_H

int prt_bench_sh(int argc, char **argv);     /* projection and rotation (bench_sh.c) */
int prt_bench_bake(int argc, char **argv);   /* bake rays/s against bare Embree (bench_bake.c) */
int prt_bench_render(int argc, char **argv); /* GPU frame time, compute vs memory floor (bench_render.c) */
int prt_bench_table(int argc, char **argv);  /* speed against error table (bench_table.c) */
int prt_bench_compress(int argc, char **argv); /* compressed against uncompressed (bench_compress.c) */

#include <stdbool.h>

#include "gpu/gpu.h"
#include "prtfile/prtfile.h"

/* Best wall-clock milliseconds of the relight pass and of the whole frame
 * (relight + raster) over `frames` frames of a turning environment
 * (bench_render.c). */
bool prt_bench_frame_times(prt_gpu *gpu, const prt_file *file, prt_policy policy, int width, int height, int frames,
                           double *relight_ms, double *frame_ms, prt_error *err);

#endif
