/* prt bench: not written yet (see the open issues). */
#include <stdio.h>

#include "app/commands.h"

int prt_cmd_bench(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "prt: bench: not available in this build yet\n");
    return 1;
}
