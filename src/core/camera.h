/* The pinhole camera shared by `prt render`, `prt view` and `prt reference`,
 * so that the rasteriser and the path tracer see exactly the same pixels.
 *
 * World space is glTF's (+Y up). The camera looks from pos to target with +Y
 * as the up hint (+Z when looking straight up or down); fov is vertical, in
 * degrees. Pixel (x, y) has its centre at (x + 0.5, y + 0.5), y down from the
 * top row. Without camera flags the camera frames the scene's bounding
 * sphere from +Z looking at its centre (prt_camera_frame_bounds). */
#ifndef PRT_CORE_CAMERA_H
#define PRT_CORE_CAMERA_H

#include <stdbool.h>

#include "core/error.h"

typedef struct prt_camera {
    double pos[3], target[3];
    double fov_deg;     /* vertical field of view */
    int width, height;  /* image size in pixels */
    /* Derived by prt_camera_update: orthonormal basis, right-handed, looking along -w. */
    double u[3], v[3], w[3];
    double tan_half_fov;
} prt_camera;

#define PRT_CAMERA_DEFAULT_FOV 40.0

/* Places the camera on +Z of the box centre at a distance where the bounding
 * sphere fills 90% of the smaller image extent; fov keeps its value (or the
 * default when 0). Calls prt_camera_update. */
void prt_camera_frame_bounds(prt_camera *cam, const float bmin[3], const float bmax[3]);
/* The camera of the command-line flags shared by render, view and reference:
 * frames the box (prt_camera_frame_bounds) at width x height with fov (0 =
 * default), then pos and target, where not NULL, replace the framed ones.
 * Fails (naming the flags) when they coincide. */
bool prt_camera_from_flags(prt_camera *cam, int width, int height, double fov, const double *pos,
                           const double *target, const float bmin[3], const float bmax[3], prt_error *err);
/* Recomputes the basis after pos, target, fov or size changed. */
void prt_camera_update(prt_camera *cam);
/* Primary ray through image position (px, py) in pixels (pixel centres at
 * +0.5): origin = pos, dir unit length. */
void prt_camera_ray(const prt_camera *cam, double px, double py, double dir[3]);
/* Column-major 4x4 view and projection matrices for Vulkan (clip y down,
 * depth 0 at near to 1 at far), consistent with prt_camera_ray. */
void prt_camera_view_matrix(const prt_camera *cam, float m[16]);
void prt_camera_proj_matrix(const prt_camera *cam, double znear, double zfar, float m[16]);

#endif
