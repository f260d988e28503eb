/* prt: precomputed radiance transfer. Dispatches to one subcommand. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <embree3/rtcore_config.h>

#include "app/commands.h"
#include "core/cpu.h"

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} command;

static const command commands[] = {
    {"project", prt_cmd_project, "print the SH coefficients of an environment map"},
    {"bake", prt_cmd_bake, "precompute transfer for a glTF scene into a .prt file"},
    {"compress", prt_cmd_compress, "clustered-PCA compression of a .prt file's transfer"},
    {"info", prt_cmd_info, "describe what a .prt file holds"},
    {"render", prt_cmd_render, "render a .prt file under an environment to EXR (offscreen)"},
    {"view", prt_cmd_view, "the windowed real-time demo"},
    {"reference", prt_cmd_reference, "Monte Carlo ground truth with the same shading model"},
    {"compare", prt_cmd_compare, "error metrics between two EXR images"},
    {"bench", prt_cmd_bench, "speed against error"},
    {"sky", prt_cmd_sky, "write the analytic sky-with-sun environment (the bundled default)"},
    {"scene", prt_cmd_scene, "write the generated default glTF scene"},
};

static void print_help(FILE *f)
{
    fprintf(f, "usage: prt COMMAND [ARGS...]   (prt COMMAND --help for each)\n\ncommands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(f, "  %-10s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\n  --version  print the version, the CPU and the Embree kernels it runs\n  --help     this text\n");
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        print_help(stderr);
        return 2;
    }
    const char *name = argv[1];
    if (strcmp(name, "--help") == 0 || strcmp(name, "-h") == 0 || strcmp(name, "help") == 0) {
        print_help(stdout);
        return 0;
    }
    if (strcmp(name, "--version") == 0) {
        /* The machine too: results are meant not to depend on it, and a report should say. */
        char cpu[256];
        prt_cpu_model(cpu, sizeof cpu);
        prt_error err;
        int isa = prt_embree_isa(&err);
        printf("prt %s\nCPU: %s\nEmbree %s: %s kernels%s\n", PRT_VERSION, cpu, RTC_VERSION_STRING,
               isa < 0 ? "(none)" : prt_embree_isa_names[isa], getenv("PRT_EMBREE_ISA") ? " (PRT_EMBREE_ISA)" : "");
        if (isa < 0) {
            fprintf(stderr, "prt: %s\n", err.message);
            return 1;
        }
        return 0;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (strcmp(commands[i].name, name) == 0)
            return commands[i].run(argc - 1, argv + 1);
    fprintf(stderr, "prt: unknown command '%s' (see 'prt --help')\n", name);
    return 2;
}
