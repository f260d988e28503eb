/* Error reporting shared by every module.
 *
 * Functions that can fail on user input return bool (true = success) and fill a
 * caller-owned prt_error with one line the user can act on, normally
 * "FILE: what is wrong". Nothing in the library prints an error or exits; the
 * command-line front end prints "prt: <message>" and chooses the exit status. */
#ifndef PRT_CORE_ERROR_H
#define PRT_CORE_ERROR_H

#include <stdbool.h>

#define PRT_ERROR_MAX 1024

/* What kind of failure, for callers that act on it (a test skips where no
 * Vulkan device exists); the message stays the user's account of it. */
typedef enum prt_error_code {
    PRT_ERROR_FAILED = 0, /* anything else: the message says what */
    PRT_ERROR_NO_DEVICE,  /* no Vulkan driver or no usable device */
    PRT_ERROR_LIMIT,      /* the input exceeds a device limit (binding size, texel count) */
} prt_error_code;

typedef struct prt_error {
    prt_error_code code;
    char message[PRT_ERROR_MAX];
} prt_error;

#if defined(__GNUC__)
#define PRT_PRINTF(fmt, args) __attribute__((format(printf, fmt, args)))
#else
#define PRT_PRINTF(fmt, args)
#endif

/* Sets err (may be NULL) to the formatted message (code PRT_ERROR_FAILED)
 * and returns false, so that `return prt_fail(err, "%s: truncated", path);`
 * reads naturally. */
bool prt_fail(prt_error *err, const char *fmt, ...) PRT_PRINTF(2, 3);

/* prt_fail with a code other than PRT_ERROR_FAILED. */
bool prt_fail_code(prt_error *err, prt_error_code code, const char *fmt, ...) PRT_PRINTF(3, 4);

/* Prefixes err's message with "what: " (the file a lower layer's failure
 * concerns, when that layer does not know its name), keeps its code and
 * returns false. */
bool prt_fail_in(prt_error *err, const char *what);

/* Prints "prt: warning: <message>" on stderr unless warnings are silenced. */
void prt_warn(const char *fmt, ...) PRT_PRINTF(1, 2);

/* Silences prt_warn (tests that provoke warnings on purpose). */
void prt_set_quiet(bool quiet);

#endif
