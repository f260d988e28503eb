/* The prt subcommands, one file each (cmd_<name>.c; bench/cmd_bench.c for
 * prt bench, beside the benchmarks it dispatches to). Each takes the argument
 * vector starting at its own name and returns the exit status:
 * 0 success, 1 runtime error (bad input file, no device), 2 usage error. */
#ifndef PRT_APP_COMMANDS_H
#define PRT_APP_COMMANDS_H

int prt_cmd_project(int argc, char **argv);
int prt_cmd_bake(int argc, char **argv);
int prt_cmd_compress(int argc, char **argv);
int prt_cmd_info(int argc, char **argv);
int prt_cmd_render(int argc, char **argv);
int prt_cmd_view(int argc, char **argv);
int prt_cmd_reference(int argc, char **argv);
int prt_cmd_compare(int argc, char **argv);
int prt_cmd_bench(int argc, char **argv);
int prt_cmd_sky(int argc, char **argv);
int prt_cmd_scene(int argc, char **argv);

#endif
