/* Compressing a loaded .prt file's transfers with a progress bar and one
 * summary line each: shared by prt compress and prt bake --compress. */
#ifndef PRT_APP_COMPRESS_RUN_H
#define PRT_APP_COMPRESS_RUN_H

#include <stdbool.h>
#include <stdint.h>

#include "compress/compress.h"
#include "prtfile/prtfile.h"

/* Compresses the transfers whose policy bit (1 << policy) is in policies
 * (0: all), recompressing (expanding first) those already compressed; the
 * float16 rounding follows the file (f->stored_half, or half when writing
 * half). Prints a summary line per transfer on stderr. */
bool prt_app_compress_file(prt_file *f, const prt_compress_params *p, uint32_t policies, bool half, prt_error *err);

#endif
