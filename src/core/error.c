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
    msg[sizeof msg - 1] = 0;
    int n = snprintf(err->message, sizeof err->message, "%s: ", what);
    size_t off = n < 0 ? 0 : (size_t)n < sizeof err->message ? (size_t)n : sizeof err->message - 1;
    size_t len = strlen(msg), room = sizeof err->message - 1 - off;
    if (len > room)
        len = room; /* cut, still one terminated line */
    memcpy(err->message + off, msg, len);
    err->message[off + len] = 0;
    return false;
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
