#include "image/image.h"

#include <stdlib.h>

bool prt_image_create(prt_image *img, int width, int height, int channels, prt_error *err)
{
    img->width = width;
    img->height = height;
    img->channels = channels;
    img->pixels = calloc((size_t)width * (size_t)height * (size_t)channels, sizeof(float));
    if (!img->pixels) {
        *img = (prt_image){0};
        return prt_fail(err, "out of memory for a %dx%d image", width, height);
    }
    return true;
}

void prt_image_free(prt_image *img)
{
    if (!img)
        return;
    free(img->pixels);
    *img = (prt_image){0};
}
