/* The view of the light (lightview.h). */
#include "view/lightview.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/rotation.h"
#include "image/envmap.h"
#include "sh/sh.h"

bool prt_lightview_create(prt_lightview *lv, int map_count, prt_error *err)
{
    memset(lv, 0, sizeof *lv);
    lv->atlas = calloc((size_t)PRT_LIGHTVIEW_ATLAS_W * PRT_LIGHTVIEW_ATLAS_H * 4, sizeof(float));
    lv->has_thumb = calloc((size_t)(map_count > 0 ? map_count : 1), sizeof(bool));
    if (!lv->atlas || !lv->has_thumb) {
        prt_lightview_destroy(lv);
        return prt_fail(err, "out of memory");
    }
    lv->map_count = map_count;
    for (size_t i = 3; i < (size_t)PRT_LIGHTVIEW_ATLAS_W * PRT_LIGHTVIEW_ATLAS_H * 4; i += 4)
        lv->atlas[i] = 1;
    lv->dirty = true;
    return true;
}

void prt_lightview_destroy(prt_lightview *lv)
{
    if (!lv)
        return;
    free(lv->atlas);
    free(lv->has_thumb);
    memset(lv, 0, sizeof *lv);
}

/* Box filter: every source texel goes to the destination texel its centre
 * falls in, weighted by its solid angle (rows near the poles are small). */
static bool box_filter(const prt_image *src, int w, int h, float *dst, int dst_stride, int channels)
{
    double *acc = calloc((size_t)w * h * 4, sizeof(double));
    if (!acc)
        return false;
    for (int y = 0; y < src->height; y++) {
        int dy = (int)(((double)y + 0.5) * h / src->height);
        double sa = prt_latlong_pixel_solid_angle(y, src->width, src->height);
        for (int x = 0; x < src->width; x++) {
            int dx = (int)(((double)x + 0.5) * w / src->width);
            const float *p = prt_image_pixel(src, x, y);
            double *a = acc + 4 * ((size_t)dy * w + dx);
            for (int c = 0; c < 3; c++)
                a[c] += sa * p[c];
            a[3] += sa;
        }
    }
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            const double *a = acc + 4 * ((size_t)y * w + x);
            float *d = dst + (size_t)y * dst_stride + (size_t)x * channels;
            for (int c = 0; c < 3; c++)
                d[c] = a[3] > 0 ? (float)(a[c] / a[3]) : 0.0f;
        }
    free(acc);
    return true;
}

bool prt_lightview_shrink(const prt_image *map, prt_image *small, prt_error *err)
{
    int w = map->width < PRT_LIGHTVIEW_W ? map->width : PRT_LIGHTVIEW_W;
    int h = map->height < PRT_LIGHTVIEW_H ? map->height : PRT_LIGHTVIEW_H;
    if (!prt_image_create(small, w, h, 3, err))
        return false;
    if (!box_filter(map, w, h, small->pixels, w * 3, 3)) {
        prt_image_free(small);
        return prt_fail(err, "out of memory");
    }
    return true;
}

static float *atlas_at(prt_lightview *lv, int x, int y)
{
    return lv->atlas + 4 * ((size_t)y * PRT_LIGHTVIEW_ATLAS_W + x);
}

void prt_lightview_thumbnail(prt_lightview *lv, int index, const prt_image *small)
{
    if (index < 0 || index >= lv->map_count || index >= PRT_LIGHTVIEW_MAX_THUMBS || lv->has_thumb[index])
        return;
    int x0 = (index % PRT_LIGHTVIEW_THUMBS_PER_ROW) * PRT_LIGHTVIEW_THUMB_W;
    int y0 = PRT_LIGHTVIEW_H + (index / PRT_LIGHTVIEW_THUMBS_PER_ROW) * PRT_LIGHTVIEW_THUMB_H;
    if (!box_filter(small, PRT_LIGHTVIEW_THUMB_W, PRT_LIGHTVIEW_THUMB_H, atlas_at(lv, x0, y0),
                    PRT_LIGHTVIEW_ATLAS_W * 4, 4))
        return; /* out of memory: listed without a thumbnail */
    lv->has_thumb[index] = true;
    lv->dirty = true;
}

/* Bilinear lookup of a lat-long image at (u, v): wraps in u, clamps in v. */
static void sample(const prt_image *img, double u, double v, double out[3])
{
    double fx = u * img->width - 0.5, fy = v * img->height - 0.5;
    double x0 = floor(fx), y0 = floor(fy), tx = fx - x0, ty = fy - y0;
    out[0] = out[1] = out[2] = 0;
    for (int j = 0; j < 2; j++) {
        int y = (int)y0 + j;
        y = y < 0 ? 0 : y >= img->height ? img->height - 1 : y;
        for (int i = 0; i < 2; i++) {
            int x = (((int)x0 + i) % img->width + img->width) % img->width;
            double w = (i ? tx : 1 - tx) * (j ? ty : 1 - ty);
            const float *p = prt_image_pixel(img, x, y);
            for (int c = 0; c < 3; c++)
                out[c] += w * p[c];
        }
    }
}

static double luminance(const double c[3])
{
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

void prt_lightview_update(prt_lightview *lv, int env, const prt_image *small, const double *coeffs, int order,
                          const double env_rot[9], int window)
{
    if (lv->valid && lv->env == env && lv->order == order && lv->window == window &&
        memcmp(lv->env_rot, env_rot, sizeof lv->env_rot) == 0)
        return;
    if (order < 1 || order > PRT_SH_MAX_ORDER)
        return;
    /* The light the renderer is given: rotated, then windowed (a window
     * scales whole bands, so the order of the two does not matter). */
    double blocks[PRT_SH_ROTATION_MAX_SIZE], lit[3 * PRT_SH_MAX_COEFFS], y[PRT_SH_MAX_COEFFS], rt[9];
    int n = order * order;
    prt_sh_rotation_build(order, env_rot, blocks);
    prt_sh_rotate(order, blocks, coeffs, lit, 3);
    prt_sh_apply_window((prt_sh_window)window, order, lit, 3);
    prt_rot_transpose(env_rot, rt);
    double negative = 0, total = 0, lo = 0, hi = 0;
    for (int j = 0; j < PRT_LIGHTVIEW_H; j++) {
        double sa = prt_latlong_pixel_solid_angle(j, PRT_LIGHTVIEW_W, PRT_LIGHTVIEW_H);
        for (int i = 0; i < PRT_LIGHTVIEW_W; i++) {
            double d[3], src[3], u, v, map[3], sh[3] = {0, 0, 0};
            prt_latlong_to_dir((i + 0.5) / PRT_LIGHTVIEW_W, (j + 0.5) / PRT_LIGHTVIEW_H, d);
            prt_rot_apply(rt, d, src); /* L'(w) = L(R^-1 w) */
            prt_dir_to_latlong(src, &u, &v);
            sample(small, u, v, map);
            prt_sh_eval_d(order, d, y);
            for (int k = 0; k < n; k++)
                for (int c = 0; c < 3; c++)
                    sh[c] += lit[3 * k + c] * y[k];
            float *pm = atlas_at(lv, i, j), *ps = atlas_at(lv, PRT_LIGHTVIEW_W + i, j);
            for (int c = 0; c < 3; c++) {
                pm[c] = (float)map[c];
                ps[c] = (float)sh[c];
            }
            double lum = luminance(sh);
            total += sa;
            negative += lum < 0 ? sa : 0;
            lo = lum < lo ? lum : lo;
            hi = lum > hi ? lum : hi;
        }
    }
    lv->negative_fraction = total > 0 ? negative / total : 0;
    lv->min_over_max = hi > 0 ? lo / hi : 0;
    lv->valid = true;
    lv->env = env;
    lv->order = order;
    lv->window = window;
    memcpy(lv->env_rot, env_rot, sizeof lv->env_rot);
    lv->dirty = true;
}

bool prt_lightview_uv(const prt_lightview *lv, prt_lightview_region region, int index, float uv[4])
{
    int x0, y0, w, h;
    switch (region) {
    case PRT_LIGHTVIEW_MAP:
    case PRT_LIGHTVIEW_SH:
        x0 = region == PRT_LIGHTVIEW_SH ? PRT_LIGHTVIEW_W : 0;
        y0 = 0;
        w = PRT_LIGHTVIEW_W;
        h = PRT_LIGHTVIEW_H;
        break;
    default:
        if (index < 0 || index >= lv->map_count || index >= PRT_LIGHTVIEW_MAX_THUMBS || !lv->has_thumb[index])
            return false;
        x0 = (index % PRT_LIGHTVIEW_THUMBS_PER_ROW) * PRT_LIGHTVIEW_THUMB_W;
        y0 = PRT_LIGHTVIEW_H + (index / PRT_LIGHTVIEW_THUMBS_PER_ROW) * PRT_LIGHTVIEW_THUMB_H;
        w = PRT_LIGHTVIEW_THUMB_W;
        h = PRT_LIGHTVIEW_THUMB_H;
        break;
    }
    /* Half a texel in from the edges, so that filtering never reads the
     * neighbouring region. */
    uv[0] = (x0 + 0.5f) / PRT_LIGHTVIEW_ATLAS_W;
    uv[1] = (y0 + 0.5f) / PRT_LIGHTVIEW_ATLAS_H;
    uv[2] = (x0 + w - 0.5f) / PRT_LIGHTVIEW_ATLAS_W;
    uv[3] = (y0 + h - 0.5f) / PRT_LIGHTVIEW_ATLAS_H;
    return true;
}
