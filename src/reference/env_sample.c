/* The environment's sampling distribution (see env_sample.h): a
 * piecewise-constant density over a lat-long map's texels, built once into
 * Walker/Vose alias tables, drawn in O(1), and its density and nearest-texel
 * lookups. Generic over maps: ref_light.c builds one for the full map and one
 * for |L_N|. */
#include "reference/env_sample.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "image/envmap.h"

bool prt_env_dist_build(prt_env_dist *d, const prt_image *env, prt_error *err)
{
    *d = (prt_env_dist){0};
    if (!env || env->width < 1 || env->height < 1 || env->channels != 3 || !env->pixels)
        return prt_fail(err, "environment: expected a non-empty 3-channel lat-long map");
    int w = env->width, h = env->height;
    size_t n = (size_t)w * (size_t)h;
    if (n > UINT32_MAX)
        return prt_fail(err, "environment: %dx%d is too large to sample", w, h);
    d->width = w;
    d->height = h;
    d->texel = malloc(n * sizeof *d->texel);
    d->lum = malloc(n * sizeof(double));
    d->alias = malloc(n * sizeof *d->alias);
    double *scaled = malloc(n * sizeof(double));
    uint32_t *small = malloc(n * sizeof(uint32_t)), *large = malloc(n * sizeof(uint32_t));
    if (!d->texel || !d->lum || !d->alias || !scaled || !small || !large) {
        free(scaled);
        free(small);
        free(large);
        prt_env_dist_free(d);
        return prt_fail(err, "environment: out of memory for a %dx%d sampling table", w, h);
    }
    double total = 0;
    for (int j = 0; j < h; j++) {
        double omega = prt_latlong_pixel_solid_angle(j, w, h);
        for (int i = 0; i < w; i++) {
            size_t k = (size_t)j * w + i;
            const float *p = env->pixels + k * 3;
            for (int c = 0; c < 3; c++)
                d->texel[k].rgb[c] = p[c];
            double l = 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
            if (!(l > 0))
                l = 0; /* black (or clamped) texels are never sampled */
            d->lum[k] = l;
            scaled[k] = l * omega;
            total += l * omega;
        }
    }
    d->total = total;
    for (size_t k = 0; k < n; k++)
        d->texel[k].pdf = total > 0 ? (float)(d->lum[k] / total) : 0.0f;
    if (total > 0) {
        /* Vose's alias method: texels above the mean lend to those below. */
        size_t ns = 0, nl = 0;
        for (size_t k = 0; k < n; k++) {
            scaled[k] *= (double)n / total;
            if (scaled[k] < 1)
                small[ns++] = (uint32_t)k;
            else
                large[nl++] = (uint32_t)k;
        }
        while (ns && nl) {
            uint32_t s = small[--ns], l = large[nl - 1];
            d->alias[s].prob = (float)scaled[s];
            d->alias[s].alias = l;
            scaled[l] -= 1 - scaled[s];
            if (scaled[l] < 1) {
                nl--;
                small[ns++] = l;
            }
        }
        /* Left-overs are 1 up to rounding. */
        while (nl) {
            uint32_t l = large[--nl];
            d->alias[l].prob = 1;
            d->alias[l].alias = l;
        }
        while (ns) {
            uint32_t s = small[--ns];
            d->alias[s].prob = 1;
            d->alias[s].alias = s;
        }
        /* A zero-weight texel must never be drawn, even through rounding. */
        for (size_t k = 0; k < n; k++)
            if (d->lum[k] == 0) {
                d->alias[k].prob = 0;
                if (d->lum[d->alias[k].alias] == 0 && d->lum[large[0]] > 0)
                    d->alias[k].alias = large[0];
            }
    }
    free(scaled);
    free(small);
    free(large);
    return true;
}

void prt_env_dist_free(prt_env_dist *d)
{
    if (!d)
        return;
    free(d->texel);
    free(d->lum);
    free(d->alias);
    *d = (prt_env_dist){0};
}

void prt_env_dist_texel(const prt_env_dist *d, const double dir[3], int *i, int *j)
{
    double u, v;
    prt_dir_to_latlong(dir, &u, &v);
    int x = (int)floor(u * d->width), y = (int)floor(v * d->height);
    /* u wraps (u = 1 is u = 0); v clamps at the poles. */
    x = x >= d->width ? x - d->width : x < 0 ? x + d->width : x;
    if (x < 0 || x >= d->width)
        x = 0;
    y = y < 0 ? 0 : y >= d->height ? d->height - 1 : y;
    *i = x;
    *j = y;
}

void prt_env_dist_radiance(const prt_env_dist *d, const double dir[3], double out[3])
{
    int i, j;
    prt_env_dist_texel(d, dir, &i, &j);
    const float *p = d->texel[(size_t)j * d->width + i].rgb;
    out[0] = p[0];
    out[1] = p[1];
    out[2] = p[2];
}

double prt_env_dist_sample(const prt_env_dist *d, const double xi[4], double dir[3])
{
    int w = d->width, h = d->height;
    size_t n = (size_t)w * h;
    size_t k = (size_t)(xi[0] * (double)n);
    if (k >= n)
        k = n - 1;
    if (!(xi[1] < d->alias[k].prob))
        k = d->alias[k].alias;
    int i = (int)(k % (size_t)w), j = (int)(k / (size_t)w);
    double phi = ((i + xi[2]) / w - 0.5) * 2.0 * M_PI;
    double c0 = cos(M_PI * j / h), c1 = cos(M_PI * (j + 1) / h);
    double ct = c0 + xi[3] * (c1 - c0);
    double st = sqrt(fmax(0.0, 1.0 - ct * ct));
    dir[0] = st * cos(phi);
    dir[1] = ct;
    dir[2] = st * sin(phi);
    return d->texel[k].pdf;
}

double prt_env_dist_pdf(const prt_env_dist *d, const double dir[3])
{
    if (!(d->total > 0))
        return 0;
    int i, j;
    prt_env_dist_texel(d, dir, &i, &j);
    return d->texel[(size_t)j * d->width + i].pdf;
}
