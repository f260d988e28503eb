/* Images in memory and on disk (OpenImageIO behind a C interface).
 *
 * Pixels are float, row-major, top row first, channels interleaved. Reading
 * accepts whatever OpenImageIO reads (Radiance .hdr, OpenEXR half/float,
 * tiled or scanline, PFM, PNG, ...). Writing picks the format by extension:
 * .exr is written as 32-bit float, .png as 8-bit (values clamped to [0, 1],
 * no transfer function applied here: callers encode sRGB first). Writes go
 * to a temporary file that is renamed over the destination. */
#ifndef PRT_IMAGE_IMAGE_H
#define PRT_IMAGE_IMAGE_H

#include <stdbool.h>

#include "core/error.h"

typedef struct prt_image {
    int width, height, channels;
    float *pixels; /* width * height * channels floats, malloc'd */
} prt_image;

/* Allocates a zeroed image. */
bool prt_image_create(prt_image *img, int width, int height, int channels, prt_error *err);
void prt_image_free(prt_image *img);

/* Reads the first subimage, top mip level. If want_channels > 0 the result has
 * exactly that many channels (grey is replicated, extra channels dropped,
 * missing alpha is 1). */
bool prt_image_read(const char *path, int want_channels, prt_image *img, prt_error *err);

/* Writes by extension (.exr float, .png 8-bit, .hdr, .pfm). */
bool prt_image_write(const char *path, const prt_image *img, prt_error *err);

static inline float *prt_image_pixel(const prt_image *img, int x, int y)
{
    return img->pixels + ((long)y * img->width + x) * img->channels;
}

#endif
