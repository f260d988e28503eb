/* Small helpers shared by the subcommands and benchmarks, one of each:
 * JSON string output, file-name suffix tests, --policy lists, progress bars,
 * and the transfer a command uses when no --policy is given.
 * (src/view/viewer.c has its own default policy choice, on a bitmask of
 * stored policies.) */
#ifndef PRT_APP_APP_UTIL_H
#define PRT_APP_APP_UTIL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "prtfile/prtfile.h"

/* Prints s to stdout as a JSON string: in quotes, with quotes and
 * backslashes escaped and control characters as \u00XX. */
void prt_json_string(const char *s);

/* Whether s ends with suffix, byte for byte. */
bool prt_has_suffix(const char *s, const char *suffix);
/* Whether s ends with suffix, ignoring ASCII case (".exr" matches "A.EXR"). */
bool prt_has_suffix_nocase(const char *s, const char *suffix);

/* The file's most complete transfer: glossy-interreflected, else
 * interreflected, else shadowed, else unshadowed; NULL when it holds none. */
const prt_transfer *prt_most_complete_transfer(const prt_file *f);

/* Parses "shadowed,interreflected" or "all" into policy bits
 * (PRT_BAKE_POLICY_BIT); false with the offending word in bad otherwise. */
bool prt_parse_policies(const char *text, uint32_t *bits, char *bad, size_t n);

/* A progress bar's text: PRT_BAR_WIDTH characters, '#' for the part done. */
#define PRT_BAR_WIDTH 30
void prt_progress_bar_text(double fraction, char bar[PRT_BAR_WIDTH + 1]);

#endif
