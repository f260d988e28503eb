/* prt scene: not written yet (see the open issues). */
#include <stdio.h>

#include "app/commands.h"

int prt_cmd_scene(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "prt: scene: not available in this build yet\n");
    return 1;
}
