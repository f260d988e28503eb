/* Command-line parsing shared by the subcommands.
 *
 * Each subcommand loops:
 *     prt_cli cli = prt_cli_begin("project", argc, argv, usage);
 *     while (prt_cli_next(&cli)) {
 *         if (prt_cli_flag(&cli, "--json")) json = true;
 *         else if (prt_cli_int(&cli, "--order", 1, 16, &order)) {}
 *         else if (prt_cli_string(&cli, "--rotate", &rotate)) {}
 *         else if (prt_cli_positional(&cli, &path)) {}
 *         else prt_cli_unknown(&cli);
 *     }
 *     if (cli.status >= 0) return cli.status;   // --help (0) or a usage error (2)
 * Flags take "--flag value" or "--flag=value". Usage errors print one line,
 * "prt: COMMAND: what is wrong (see 'prt COMMAND --help')", and set status 2. */
#ifndef PRT_APP_CLI_H
#define PRT_APP_CLI_H

#include <stdbool.h>

#include "core/error.h"

typedef struct prt_cli {
    const char *command;
    const char *usage;
    int argc;
    char **argv;
    int index;           /* current argument */
    const char *inline_value; /* value after '=' in --flag=value */
    int status;          /* -1 while parsing is fine; 0 after --help; 2 on a usage error */
    bool matched;
} prt_cli;

prt_cli prt_cli_begin(const char *command, int argc, char **argv, const char *usage);
/* Advances to the next argument; false when done or after an error/--help. */
bool prt_cli_next(prt_cli *cli);
bool prt_cli_flag(prt_cli *cli, const char *name);
bool prt_cli_string(prt_cli *cli, const char *name, const char **out);
bool prt_cli_int(prt_cli *cli, const char *name, int lo, int hi, int *out);
bool prt_cli_double(prt_cli *cli, const char *name, double lo, double hi, double *out);
/* Parses "X,Y,Z" into out. */
bool prt_cli_vec3(prt_cli *cli, const char *name, double out[3]);
/* A non-flag argument; *out is set if it was NULL, else it is "unexpected". */
bool prt_cli_positional(prt_cli *cli, const char **out);
/* Appends a non-flag argument to a list (capacity max). */
bool prt_cli_positional_list(prt_cli *cli, const char **list, int *count, int max);
void prt_cli_unknown(prt_cli *cli);
/* Reports a usage error (status 2). Returns 2. */
int prt_cli_usage_error(prt_cli *cli, const char *fmt, ...) PRT_PRINTF(2, 3);

/* Prints "prt: <message>" and returns 1 (the exit status of a runtime error). */
int prt_report(const prt_error *err);

#endif
