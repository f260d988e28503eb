/* Lat-long environment maps as in CONVENTIONS.md.
 *
 * Direction to texel: u = 0.5 + atan2(z, x) / (2 pi), v = acos(y) / pi; pixel
 * (i, j) covers u in [i/W, (i+1)/W], v in [j/H, (j+1)/H]; u = 0.5 is +X,
 * u = 0.75 is +Z, the top row is +Y. A pixel's solid angle is exactly
 * (2 pi / W) (cos(pi j / H) - cos(pi (j + 1) / H)). */
#ifndef PRT_IMAGE_ENVMAP_H
#define PRT_IMAGE_ENVMAP_H

#include <stdbool.h>

#include "core/error.h"
#include "image/image.h"

/* Loads an environment map as 3-channel linear radiance and checks it:
 *  - NaN or Inf texels: error (the projection would be meaningless);
 *  - negative texels: warning, clamped to 0 (radiance cannot be negative);
 *  - width != 2 height: warning (the mapping is defined for any size);
 *  - empty image: error. */
bool prt_envmap_load(const char *path, prt_image *img, prt_error *err);

/* Direction of lat-long coordinates (u, v) in [0, 1]^2. */
void prt_latlong_to_dir(double u, double v, double dir[3]);
/* Lat-long coordinates of a direction (need not be unit length, non-zero). */
void prt_dir_to_latlong(const double dir[3], double *u, double *v);
/* Exact solid angle of a pixel in row j of a W x H map. */
double prt_latlong_pixel_solid_angle(int j, int width, int height);

#endif
