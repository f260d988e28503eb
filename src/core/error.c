#include "core/error.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static bool quiet_warnings;

static void set(prt_error *err, prt_error_code code, const char *fmt, va_list ap)
{
    err->code = code;
    vsnprintf(err->message, sizeof err->message, fmt, ap); /* cut, still one terminated line */
}

bool prt_fail(prt_error *err, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        set(err, PRT_ERROR_FAILED, fmt, ap);
        va_end(ap);
    }
    return false;
}

bool prt_fail_code(prt_error *err, prt_error_code code, const char *fmt, ...)
{
    if (err) {
        va_list ap;
        va_start(ap, fmt);
        set(err, code, fmt, ap);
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
    return prt_fail_code(err, err->code, "%s: %s", what, msg);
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
