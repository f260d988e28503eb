/* The view of the light in prt view's panel: the environment as the
 * renderer sees it. Two small lat-long images side by side, updated when
 * the map, its rotation, the SH window or the order changes:
 *   map: the environment map, rotated (L'(w) = L(R^-1 w), CONVENTIONS.md),
 *        from a copy box-filtered to preview size;
 *   sh:  the order-N reconstruction sum_i w_l L'_i Y_i(w) of the same
 *        rotated light with the window w_l applied, exactly the
 *        coefficients the renderer lights with, so the band limit (blur)
 *        and ringing (negative lobes, drawn purple) are there to see;
 * and one thumbnail per map for the panel's list. All of it lives in one
 * RGBA float atlas (linear radiance; the preview pass applies exposure and
 * sRGB), uploaded whole when it changes (preview.h).
 * CPU only: no GPU or window here. */
#ifndef PRT_VIEW_LIGHTVIEW_H
#define PRT_VIEW_LIGHTVIEW_H

#include <stdbool.h>

#include "core/error.h"
#include "image/image.h"

#define PRT_LIGHTVIEW_W 256          /* each preview: 256 x 128 texels */
#define PRT_LIGHTVIEW_H 128
#define PRT_LIGHTVIEW_THUMB_W 64
#define PRT_LIGHTVIEW_THUMB_H 32
#define PRT_LIGHTVIEW_THUMBS_PER_ROW 8
#define PRT_LIGHTVIEW_MAX_THUMBS 64  /* maps beyond this are listed without one */
#define PRT_LIGHTVIEW_ATLAS_W (2 * PRT_LIGHTVIEW_W)
#define PRT_LIGHTVIEW_ATLAS_H \
    (PRT_LIGHTVIEW_H + PRT_LIGHTVIEW_THUMB_H * (PRT_LIGHTVIEW_MAX_THUMBS / PRT_LIGHTVIEW_THUMBS_PER_ROW))

typedef enum prt_lightview_region {
    PRT_LIGHTVIEW_MAP = 0,
    PRT_LIGHTVIEW_SH,
    PRT_LIGHTVIEW_THUMB,
} prt_lightview_region;

typedef struct prt_lightview {
    float *atlas;           /* ATLAS_W x ATLAS_H x 4 floats, top row first */
    bool dirty;             /* changed since the last upload (the uploader clears it) */
    bool *has_thumb;        /* per map */
    int map_count;
    /* What the previews show now (valid once drawn). */
    bool valid;
    int env, order, window;
    double env_rot[9];
    /* Of the reconstruction's luminance: the fraction of the sphere
     * (solid-angle weighted) where it is negative, and its lowest value
     * over its highest (how deep the ringing goes). */
    double negative_fraction, min_over_max;
} prt_lightview;

bool prt_lightview_create(prt_lightview *lv, int map_count, prt_error *err);
void prt_lightview_destroy(prt_lightview *lv); /* NULL-safe, zeroes */

/* A map box-filtered to the preview size (3 channels), for map previews
 * and thumbnails; small is allocated here. Runs on the loader's thread. */
bool prt_lightview_shrink(const prt_image *map, prt_image *small, prt_error *err);

/* Draws map index's thumbnail from its shrunk copy, once. */
void prt_lightview_thumbnail(prt_lightview *lv, int index, const prt_image *small);

/* Redraws both previews unless they already show exactly this: map env
 * (its shrunk copy small), world-frame coefficients coeffs ([3 i + c],
 * order N, unwindowed), rotation env_rot and window (a prt_sh_window). */
void prt_lightview_update(prt_lightview *lv, int env, const prt_image *small, const double *coeffs, int order,
                          const double env_rot[9], int window);

/* Texture coordinates (u0, v0, u1, v1) of a region in the atlas; index is
 * the map for PRT_LIGHTVIEW_THUMB. False for a map without a thumbnail. */
bool prt_lightview_uv(const prt_lightview *lv, prt_lightview_region region, int index, float uv[4]);

#endif
