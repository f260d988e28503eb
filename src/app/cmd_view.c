/* prt view: not written yet (see the open issues). */
#include <stdio.h>

#include "app/commands.h"

int prt_cmd_view(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "prt: view: not available in this build yet\n");
    return 1;
}
