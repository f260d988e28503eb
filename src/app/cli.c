#include "app/cli.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

prt_cli prt_cli_begin(const char *command, int argc, char **argv, const char *usage)
{
    return (prt_cli){.command = command, .usage = usage, .argc = argc, .argv = argv,
                     .index = 0, .status = -1};
}

bool prt_cli_next(prt_cli *cli)
{
    if (cli->status >= 0)
        return false;
    cli->index++;
    cli->inline_value = NULL;
    cli->matched = false;
    if (cli->index >= cli->argc)
        return false;
    const char *a = cli->argv[cli->index];
    if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
        fputs(cli->usage, stdout);
        cli->status = 0;
        return false;
    }
    return true;
}

int prt_cli_usage_error(prt_cli *cli, const char *fmt, ...)
{
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    fprintf(stderr, "prt: %s: %s (see 'prt %s --help')\n", cli->command, msg, cli->command);
    cli->status = 2;
    return 2;
}

/* Matches "--name" or "--name=value"; sets inline_value for the latter. */
static bool match_name(prt_cli *cli, const char *name)
{
    if (cli->status >= 0 || cli->matched)
        return false;
    const char *a = cli->argv[cli->index];
    size_t n = strlen(name);
    if (strncmp(a, name, n) != 0)
        return false;
    if (a[n] == '\0')
        return true;
    if (a[n] == '=') {
        cli->inline_value = a + n + 1;
        return true;
    }
    return false;
}

bool prt_cli_flag(prt_cli *cli, const char *name)
{
    if (!match_name(cli, name))
        return false;
    cli->matched = true;
    if (cli->inline_value) {
        prt_cli_usage_error(cli, "%s takes no value", name);
        return false;
    }
    return true;
}

static const char *take_value(prt_cli *cli, const char *name)
{
    cli->matched = true;
    if (cli->inline_value)
        return cli->inline_value;
    if (cli->index + 1 >= cli->argc) {
        prt_cli_usage_error(cli, "%s needs a value", name);
        return NULL;
    }
    return cli->argv[++cli->index];
}

bool prt_cli_string(prt_cli *cli, const char *name, const char **out)
{
    if (!match_name(cli, name))
        return false;
    const char *v = take_value(cli, name);
    if (!v)
        return false;
    *out = v;
    return true;
}

bool prt_cli_int(prt_cli *cli, const char *name, int lo, int hi, int *out)
{
    const char *v;
    if (!prt_cli_string(cli, name, &v))
        return false;
    char *end;
    errno = 0;
    long x = strtol(v, &end, 10);
    if (end == v || *end != '\0' || errno || x < lo || x > hi) {
        prt_cli_usage_error(cli, "%s must be an integer from %d to %d, got '%s'", name, lo, hi, v);
        return false;
    }
    *out = (int)x;
    return true;
}

bool prt_cli_double(prt_cli *cli, const char *name, double lo, double hi, double *out)
{
    const char *v;
    if (!prt_cli_string(cli, name, &v))
        return false;
    char *end;
    double x = strtod(v, &end);
    if (end == v || *end != '\0' || !isfinite(x) || x < lo || x > hi) {
        prt_cli_usage_error(cli, "%s must be a number from %g to %g, got '%s'", name, lo, hi, v);
        return false;
    }
    *out = x;
    return true;
}

bool prt_cli_vec3(prt_cli *cli, const char *name, double out[3])
{
    const char *v;
    if (!prt_cli_string(cli, name, &v))
        return false;
    const char *p = v;
    for (int i = 0; i < 3; i++) {
        char *end;
        out[i] = strtod(p, &end);
        bool sep_ok = (i < 2) ? (*end == ',') : (*end == '\0');
        if (end == p || !sep_ok || !isfinite(out[i])) {
            prt_cli_usage_error(cli, "%s expects X,Y,Z, got '%s'", name, v);
            return false;
        }
        p = end + 1;
    }
    return true;
}

bool prt_cli_positional(prt_cli *cli, const char **out)
{
    if (cli->status >= 0 || cli->matched)
        return false;
    const char *a = cli->argv[cli->index];
    if (a[0] == '-' && a[1] != '\0')
        return false;
    cli->matched = true;
    if (*out) {
        prt_cli_usage_error(cli, "unexpected argument '%s'", a);
        return false;
    }
    *out = a;
    return true;
}

bool prt_cli_positional_list(prt_cli *cli, const char **list, int *count, int max)
{
    if (cli->status >= 0 || cli->matched)
        return false;
    const char *a = cli->argv[cli->index];
    if (a[0] == '-' && a[1] != '\0')
        return false;
    cli->matched = true;
    if (*count >= max) {
        prt_cli_usage_error(cli, "too many arguments (at most %d)", max);
        return false;
    }
    list[(*count)++] = a;
    return true;
}

void prt_cli_unknown(prt_cli *cli)
{
    if (cli->status >= 0 || cli->matched)
        return;
    const char *a = cli->argv[cli->index];
    prt_cli_usage_error(cli, "unknown flag '%s'", a);
}

int prt_report(const prt_error *err)
{
    fprintf(stderr, "prt: %s\n", err->message[0] ? err->message : "unknown error");
    return 1;
}
