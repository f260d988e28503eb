/* prt bench SECTION: dispatches to one benchmark (bench.h). */
#include <stdio.h>
#include <string.h>

#include "app/bench/bench.h"
#include "app/commands.h"

static const char usage[] =
    "usage: prt bench SECTION [ARGS...]\n"
    "\n"
    "sections:\n"
    "  sh      SH projection throughput and rotation time per order\n"
    "  bake    bake rays/s against a bare Embree occlusion loop on the same mesh\n"
    "  render  GPU time per frame (compute and raster) against the memory floor\n"
    "  table   speed against error: bake, frame time, size, error, reference time\n"
    "  compress clustered PCA against uncompressed: bytes, image error, relight and frame time\n"
    "\n"
    "Each reports medians of several runs; `prt bench SECTION --help` for its flags.\n";

int prt_cmd_bench(int argc, char **argv)
{
    if (argc < 2) {
        fputs(usage, stderr);
        return 2;
    }
    const char *s = argv[1];
    if (strcmp(s, "--help") == 0 || strcmp(s, "-h") == 0) {
        fputs(usage, stdout);
        return 0;
    }
    if (strcmp(s, "sh") == 0)
        return prt_bench_sh(argc - 1, argv + 1);
    if (strcmp(s, "bake") == 0)
        return prt_bench_bake(argc - 1, argv + 1);
    if (strcmp(s, "render") == 0)
        return prt_bench_render(argc - 1, argv + 1);
    if (strcmp(s, "compress") == 0)
        return prt_bench_compress(argc - 1, argv + 1);
    if (strcmp(s, "table") == 0)
        return prt_bench_table(argc - 1, argv + 1);
    fprintf(stderr, "prt: bench: unknown section '%s' (see 'prt bench --help')\n", s);
    return 2;
}
