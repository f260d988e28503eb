/* prt bake: not written yet (see the open issues). */
#include <stdio.h>

#include "app/commands.h"

int prt_cmd_bake(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "prt: bake: not available in this build yet\n");
    return 1;
}
