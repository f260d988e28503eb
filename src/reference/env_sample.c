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
    d->width = w;
    d->height = h;
    d->rgb = malloc(n * 3 * sizeof(float));
    d->lum = malloc(n * sizeof(double));
    d->row_cdf = malloc(((size_t)h + 1) * sizeof(double));
    d->col_cdf = malloc((size_t)h * ((size_t)w + 1) * sizeof(double));
    if (!d->rgb || !d->lum || !d->row_cdf || !d->col_cdf) {
        prt_env_dist_free(d);
        return prt_fail(err, "environment: out of memory for a %dx%d sampling table", w, h);
    }
    memcpy(d->rgb, env->pixels, n * 3 * sizeof(float));
    d->row_cdf[0] = 0;
    for (int j = 0; j < h; j++) {
        double omega = prt_latlong_pixel_solid_angle(j, w, h);
        double *cdf = d->col_cdf + (size_t)j * (w + 1);
        cdf[0] = 0;
        for (int i = 0; i < w; i++) {
            const float *p = d->rgb + ((size_t)j * w + i) * 3;
            double l = 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
            if (!(l > 0))
                l = 0; /* black (or clamped) texels are never sampled */
            d->lum[(size_t)j * w + i] = l;
            cdf[i + 1] = cdf[i] + l;
        }
        d->row_cdf[j + 1] = d->row_cdf[j] + cdf[w] * omega;
    }
    d->total = d->row_cdf[h];
    return true;
}

void prt_env_dist_free(prt_env_dist *d)
{
    if (!d)
        return;
    free(d->rgb);
    free(d->lum);
    free(d->row_cdf);
    free(d->col_cdf);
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
    const float *p = d->rgb + ((size_t)j * d->width + i) * 3;
    out[0] = p[0];
    out[1] = p[1];
    out[2] = p[2];
}

/* First k in [0, n) with cdf[k + 1] > x (cdf non-decreasing, cdf[0] = 0); the
 * last non-empty interval when rounding puts x at the very top. */
static int search_cdf(const double *cdf, int n, double x)
{
    int lo = 0, hi = n - 1;
    while (lo < hi) {
        int mid = (lo + hi) / 2;
        if (cdf[mid + 1] > x)
            hi = mid;
        else
            lo = mid + 1;
    }
    while (lo > 0 && !(cdf[lo + 1] > cdf[lo]))
        lo--;
    return lo;
}

double prt_env_dist_sample(const prt_env_dist *d, const double xi[4], double dir[3])
{
    int w = d->width, h = d->height;
    int j = search_cdf(d->row_cdf, h, xi[0] * d->total);
    const double *cdf = d->col_cdf + (size_t)j * (w + 1);
    int i = search_cdf(cdf, w, xi[1] * cdf[w]);
    double phi = ((i + xi[2]) / w - 0.5) * 2.0 * M_PI;
    double c0 = cos(M_PI * j / h), c1 = cos(M_PI * (j + 1) / h);
    double ct = c0 + xi[3] * (c1 - c0);
    double st = sqrt(fmax(0.0, 1.0 - ct * ct));
    dir[0] = st * cos(phi);
    dir[1] = ct;
    dir[2] = st * sin(phi);
    return d->lum[(size_t)j * w + i] / d->total;
}

double prt_env_dist_pdf(const prt_env_dist *d, const double dir[3])
{
    if (!(d->total > 0))
        return 0;
    int i, j;
    prt_env_dist_texel(d, dir, &i, &j);
    return d->lum[(size_t)j * d->width + i] / d->total;
}
