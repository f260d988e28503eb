/* The rasteriser's matrices agree with the path tracer's rays: a point on
 * prt_camera_ray(px, py) projects by proj * view to the NDC of pixel
 * (px, py) (Vulkan: x right, y down, both -1 .. 1 across the image), and its
 * depth is in [0, 1] between near and far. Metric: NDC error <= 1e-5 (float
 * matrices; 1e-5 of the half-width is well under a pixel at 16k). */
#include "core/camera.h"
#include "test.h"

static void check_camera(const prt_camera *cam)
{
    float v[16], p[16];
    prt_camera_view_matrix(cam, v);
    prt_camera_proj_matrix(cam, 0.1, 100, p);
    for (int k = 0; k < 50; k++) {
        double px = cam->width * ((k * 0.618034) - (int)(k * 0.618034));
        double py = cam->height * ((k * 0.414214) - (int)(k * 0.414214));
        double d[3];
        prt_camera_ray(cam, px, py, d);
        double t = 1 + k * 0.7;
        double w[4] = {cam->pos[0] + t * d[0], cam->pos[1] + t * d[1], cam->pos[2] + t * d[2], 1};
        double e[4] = {0}, c[4] = {0};
        for (int r = 0; r < 4; r++)
            for (int q = 0; q < 4; q++)
                e[r] += v[q * 4 + r] * w[q];
        for (int r = 0; r < 4; r++)
            for (int q = 0; q < 4; q++)
                c[r] += p[q * 4 + r] * e[q];
        double nx = c[0] / c[3], ny = c[1] / c[3], nz = c[2] / c[3];
        CHECK_NEAR(nx, 2 * px / cam->width - 1, 1e-5, "ndc x");
        CHECK_NEAR(ny, 2 * py / cam->height - 1, 1e-5, "ndc y (down)");
        CHECK(nz >= 0 && nz <= 1, "depth %g in [0, 1]", nz);
        CHECK(c[3] > 0, "in front of the camera");
    }
}

int main(void)
{
    prt_camera cam = {.pos = {1, 2, 5}, .target = {0, 0.5, 0}, .fov_deg = 40, .width = 640, .height = 360};
    prt_camera_update(&cam);
    check_camera(&cam);
    prt_camera tall = {.pos = {-3, 0.2, -1}, .target = {0.5, 0, 0.2}, .fov_deg = 75, .width = 100, .height = 300};
    prt_camera_update(&tall);
    check_camera(&tall);
    prt_camera down = {.pos = {0, 4, 0}, .target = {0, 0, 0}, .fov_deg = 30, .width = 64, .height = 64};
    prt_camera_update(&down); /* looking straight down: up hint +Z */
    check_camera(&down);
    return prt_test_end("test_camera_matrices");
}
