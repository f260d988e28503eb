/* The .prt file: everything rendering needs (mesh, materials, textures) and
 * one or more baked transfers (one per policy), written atomically.
 *
 * The reader validates every count and offset against the file size and the
 * payload checksum, and reports corruption naming the file. Transfer data is
 * stored as float32 or, on request, float16; in memory it is always float32. */
#ifndef PRT_PRTFILE_PRTFILE_H
#define PRT_PRTFILE_PRTFILE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "prtfile/transfer.h"
#include "core/error.h"
#include "scene/scene.h"

typedef struct prt_file {
    prt_scene scene;
    uint32_t transfer_count;
    prt_transfer *transfers;
    char source[512];       /* the glTF file the bake read */
    int32_t stored_half;    /* set by the reader: transfer data was float16 */
    uint32_t format_version; /* set by the reader: 1, or 2 (compressed sections possible) */
} prt_file;

typedef struct prt_write_options {
    bool half;              /* store transfer data as float16 */
} prt_write_options;

bool prt_file_write(const char *path, const prt_file *f, const prt_write_options *opt, prt_error *err);
bool prt_file_read(const char *path, prt_file *f, prt_error *err);
/* The same from memory; name is used in messages (the fuzz target's entry). */
bool prt_file_read_memory(const void *data, size_t size, const char *name, prt_file *f, prt_error *err);
/* Frees the scene and transfers and zeroes the struct; NULL-safe. */
void prt_file_free(prt_file *f);
/* The float16 rounding error the writer would store for t (see
 * prt_transfer.half_max_rel_error); for the bake's report. */
void prt_transfer_half_error(const prt_transfer *t, double *max_rel, double *rms_rel);
/* Rounds every transfer value to float16 in place: what a --half file
 * holds when read back (its prt_file.stored_half set). */
void prt_transfer_round_half(prt_transfer *t);
/* Bytes the file stores for t's front transfer (diffuse, glossy slots,
 * glossy, compressed or not; section headers and back sides left out) with
 * value_bytes (4 or 2) per value: what the compression ratio compares. */
uint64_t prt_file_transfer_bytes(const prt_transfer *t, uint32_t value_bytes);

/* Whether a fit record holds anything (all zero: not recorded, and not
 * written: the 'FITP' section is optional). */
bool prt_fit_record_present(const prt_fit_record *r);
/* The transfer of a policy, or NULL. */
const prt_transfer *prt_file_find(const prt_file *f, prt_policy policy);

#endif
