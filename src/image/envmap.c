#include "image/envmap.h"

#include <math.h>

bool prt_envmap_load(const char *path, prt_image *img, prt_error *err)
{
    if (!prt_image_read(path, 3, img, err))
        return false;
    long n = (long)img->width * img->height * 3;
    long negative = 0;
    for (long k = 0; k < n; k++) {
        float v = img->pixels[k];
        if (!isfinite(v)) {
            long p = k / 3;
            prt_fail(err, "%s: texel (%ld, %ld) is %s; environment maps must be finite", path,
                     p % img->width, p / img->width, isnan(v) ? "NaN" : "infinite");
            prt_image_free(img);
            return false;
        }
        if (v < 0) {
            img->pixels[k] = 0;
            negative++;
        }
    }
    if (negative)
        prt_warn("%s: %ld negative texel values clamped to 0", path, negative);
    if (img->width != 2 * img->height)
        prt_warn("%s: %dx%d is not 2:1; mapping it as lat-long anyway", path, img->width, img->height);
    return true;
}

void prt_latlong_to_dir(double u, double v, double dir[3])
{
    double phi = (u - 0.5) * 2.0 * M_PI; /* atan2(z, x) */
    double theta = v * M_PI;             /* acos(y) */
    double st = sin(theta);
    dir[0] = st * cos(phi);
    dir[1] = cos(theta);
    dir[2] = st * sin(phi);
}

void prt_dir_to_latlong(const double dir[3], double *u, double *v)
{
    double len = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    double y = dir[1] / len;
    if (y > 1)
        y = 1;
    if (y < -1)
        y = -1;
    *u = 0.5 + atan2(dir[2], dir[0]) / (2.0 * M_PI);
    *v = acos(y) / M_PI;
}

double prt_latlong_pixel_solid_angle(int j, int width, int height)
{
    /* cos a - cos b = 2 sin((a + b) / 2) sin((b - a) / 2): no cancellation at the poles. */
    return (2.0 * M_PI / width) * 2.0 * sin(M_PI * (2 * j + 1) / (2.0 * height)) * sin(M_PI / (2.0 * height));
}
