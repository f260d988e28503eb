/* prt project: not written yet (issue 2). */
#include <stdio.h>

#include "app/commands.h"

int prt_cmd_project(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "prt: project: not available in this build yet\n");
    return 1;
}
