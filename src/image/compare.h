/* Image error metrics for `prt compare` and golden-image tests.
 *
 * A is the image under test, B the reference. Only RGB enters the metrics;
 * alpha is coverage (a missing alpha channel counts as fully covered). A
 * pixel is compared when its alpha exceeds PRT_COMPARE_COVERED in both
 * images: edge pixels, whose colour mixes surface and background in
 * proportions that depend on the sampling, are left out.
 *   relative RMSE = sqrt(sum |a - b|^2 / sum |b|^2)   (sums over compared
 *                   pixels and the three channels; B is the reference)
 *   RMSE          = sqrt(sum |a - b|^2 / (3 n))
 *   PSNR          = 10 log10(peak^2 / RMSE^2), peak = the largest channel
 *                   value of B over the compared pixels (scene-referred
 *                   images have no fixed white)
 *   max error     = max |a - b| over compared pixels and channels, and where. */
#ifndef PRT_IMAGE_COMPARE_H
#define PRT_IMAGE_COMPARE_H

#include <stdbool.h>

#include "core/error.h"
#include "image/image.h"

#define PRT_COMPARE_COVERED 0.999

typedef struct prt_compare_result {
    long compared;        /* pixels covered in both */
    long total;           /* width * height */
    double rel_rmse;      /* INFINITY when B is zero there and A is not; 0 when both are */
    double rmse;
    double psnr;          /* INFINITY for identical images */
    double peak;
    double max_error;
    int max_x, max_y, max_channel;
    double sum_sq_diff, sum_sq_ref; /* the sums behind rel_rmse */
} prt_compare_result;

/* Compares a (under test) with b (reference); name_a / name_b are used in
 * messages. Errors: different sizes, fewer than 3 channels, NaN or Inf in
 * either image, no pixel covered in both. */
bool prt_image_compare(const prt_image *a, const prt_image *b, const char *name_a,
                       const char *name_b, prt_compare_result *res, prt_error *err);

/* False-colour difference image (RGBA, 3 + 1 channels) for viewing: per pixel
 * e = sqrt(mean over channels of (a - b)^2) / scale mapped through black,
 * blue, magenta, orange, yellow, white (scale <= 0: the largest e); pixels not
 * compared are mid grey. Values are display-referred, ready for PNG. */
bool prt_image_diff_false_colour(const prt_image *a, const prt_image *b, double scale,
                                 prt_image *out, prt_error *err);

/* Linear difference image (RGBA float): |a - b| per channel, alpha 1 where
 * compared and 0 elsewhere (for EXR). */
bool prt_image_diff_abs(const prt_image *a, const prt_image *b, prt_image *out, prt_error *err);

#endif
