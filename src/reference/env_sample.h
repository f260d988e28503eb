/* Importance sampling of a lat-long environment map (CONVENTIONS.md mapping)
 * by luminance times pixel solid angle: a piecewise-constant distribution
 * over the texels drawn in O(1) by Walker's alias method (one table lookup,
 * so no binary searches through megabytes of CDF), then a direction uniform
 * in solid angle inside the chosen pixel (uniform in u and in cos theta). The density
 * per solid angle is then constant over a pixel: lum(pixel) / sum(lum dw),
 * which matches the nearest-texel lookup exactly. */
#ifndef PRT_REFERENCE_ENV_SAMPLE_H
#define PRT_REFERENCE_ENV_SAMPLE_H

#include <stdbool.h>
#include <stdint.h>

#include "core/error.h"
#include "image/image.h"

typedef struct prt_env_dist {
    int width, height;
    /* Per texel, packed so a sample touches two cache lines: radiance and
     * density (lum / total), and the alias entry (keep k with probability
     * prob, else take alias). */
    struct prt_env_texel { float rgb[3], pdf; } *texel;
    struct prt_env_alias { float prob; uint32_t alias; } *alias;
    double *lum;         /* width * height luminances (Rec. 709 weights) */
    double total;        /* sum of lum * solid angle; 0 = black map, no sampling */
} prt_env_dist;

bool prt_env_dist_build(prt_env_dist *d, const prt_image *env, prt_error *err);
void prt_env_dist_free(prt_env_dist *d);

/* Texel holding direction dir (in the map's frame), nearest lookup. */
void prt_env_dist_texel(const prt_env_dist *d, const double dir[3], int *i, int *j);
/* Radiance of the map toward dir (map frame), nearest texel. */
void prt_env_dist_radiance(const prt_env_dist *d, const double dir[3], double out[3]);
/* Draws a direction (map frame) from four uniform numbers in [0, 1); returns
 * its density per solid angle (> 0). Only valid when total > 0. */
double prt_env_dist_sample(const prt_env_dist *d, const double xi[4], double dir[3]);
/* Density per solid angle of dir (map frame). */
double prt_env_dist_pdf(const prt_env_dist *d, const double dir[3]);

#endif
