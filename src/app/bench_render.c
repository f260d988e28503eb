/* prt bench render: not written yet. */
#include <stdio.h>

#include "app/bench.h"

int prt_bench_render(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "prt: bench render: not available in this build yet\n");
    return 1;
}
