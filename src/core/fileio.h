/* File helpers: whole-file reads and crash-safe writes.
 *
 * Outputs are never written in place: a writer creates a temporary file in the
 * destination's directory (same extension, so format-by-extension libraries
 * still work), writes it completely, then renames it over the destination. A
 * failure at any point leaves what the user had untouched. */
#ifndef PRT_CORE_FILEIO_H
#define PRT_CORE_FILEIO_H

#include <stdbool.h>
#include <stddef.h>

#include "core/error.h"

/* Reads a whole file into a malloc'd buffer (NUL-terminated for convenience;
 * *size excludes the NUL). The caller frees *data. */
bool prt_read_file(const char *path, unsigned char **data, size_t *size, prt_error *err);

/* Fills tmp (capacity n) with a unique temporary path beside `path`:
 * "<dir>/.<name>.tmp<pid>-<k><ext>" where <ext> is path's extension. */
bool prt_temp_path(const char *path, char *tmp, size_t n, prt_error *err);

/* Renames tmp over path (atomic on POSIX file systems); on failure removes tmp. */
bool prt_commit_temp(const char *tmp, const char *path, prt_error *err);

/* Writes size bytes to path through a temporary file and rename. */
bool prt_write_file_atomic(const char *path, const void *data, size_t size, prt_error *err);

/* True if path names an existing regular file. */
bool prt_file_exists(const char *path);

#endif
