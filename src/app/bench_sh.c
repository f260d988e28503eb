/* prt bench sh: not written yet. */
#include <stdio.h>

#include "app/bench.h"

int prt_bench_sh(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "prt: bench sh: not available in this build yet\n");
    return 1;
}
