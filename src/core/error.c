#include "core/error.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static bool quiet_warnings;

bool prt_fail(prt_error *err, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(err->message, sizeof err->message, fmt, ap);
        va_end(ap);
    }
    return false;
}

bool prt_fail_in(prt_error *err, const char *what)
{
    if (!err)
        return false;
    char msg[PRT_ERROR_MAX];
    memcpy(msg, err->message, sizeof msg);
    return prt_fail(err, "%s: %s", what, msg); /* vsnprintf: cut, still one terminated line */
}

void prt_warn(const char *fmt, ...)
{
    if (quiet_warnings)
        return;
    va_list ap;
    va_start(ap, fmt);
    fputs("prt: warning: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

void prt_set_quiet(bool quiet)
{
    quiet_warnings = quiet;
}
