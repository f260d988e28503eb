/* prt bench bake: not written yet. */
#include <stdio.h>

#include "app/bench.h"

int prt_bench_bake(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "prt: bench bake: not available in this build yet\n");
    return 1;
}
