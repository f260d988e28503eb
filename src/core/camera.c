#include "core/camera.h"

#include <math.h>

static void normalize3(double v[3])
{
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (n > 0)
        for (int i = 0; i < 3; i++)
            v[i] /= n;
}

static void cross3(const double a[3], const double b[3], double out[3])
{
    double t[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    for (int i = 0; i < 3; i++)
        out[i] = t[i];
}

void prt_camera_update(prt_camera *cam)
{
    if (cam->fov_deg <= 0)
        cam->fov_deg = PRT_CAMERA_DEFAULT_FOV;
    for (int i = 0; i < 3; i++)
        cam->w[i] = cam->pos[i] - cam->target[i];
    normalize3(cam->w);
    double up[3] = {0, 1, 0};
    if (fabs(cam->w[1]) > 0.999999)
        up[1] = 0, up[2] = 1;
    cross3(up, cam->w, cam->u);
    normalize3(cam->u);
    cross3(cam->w, cam->u, cam->v);
    cam->tan_half_fov = tan(cam->fov_deg * M_PI / 360.0);
}

void prt_camera_frame_bounds(prt_camera *cam, const float bmin[3], const float bmax[3])
{
    double c[3], r = 0;
    for (int i = 0; i < 3; i++) {
        c[i] = 0.5 * ((double)bmin[i] + (double)bmax[i]);
        double h = 0.5 * ((double)bmax[i] - (double)bmin[i]);
        r += h * h;
    }
    r = sqrt(r);
    if (!(r > 0))
        r = 1;
    if (cam->fov_deg <= 0)
        cam->fov_deg = PRT_CAMERA_DEFAULT_FOV;
    double aspect = (cam->width > 0 && cam->height > 0) ? (double)cam->width / cam->height : 1.0;
    double half = cam->fov_deg * M_PI / 360.0;
    double half_min = aspect < 1 ? atan(tan(half) * aspect) : half; /* the narrower half-angle */
    double dist = r / (0.9 * sin(half_min));
    for (int i = 0; i < 3; i++) {
        cam->target[i] = c[i];
        cam->pos[i] = c[i];
    }
    cam->pos[2] += dist;
    prt_camera_update(cam);
}

bool prt_camera_from_flags(prt_camera *cam, int width, int height, double fov, const double *pos,
                           const double *target, const float bmin[3], const float bmax[3], prt_error *err)
{
    *cam = (prt_camera){.width = width, .height = height, .fov_deg = fov > 0 ? fov : PRT_CAMERA_DEFAULT_FOV};
    prt_camera_frame_bounds(cam, bmin, bmax);
    for (int i = 0; i < 3; i++) {
        if (pos)
            cam->pos[i] = pos[i];
        if (target)
            cam->target[i] = target[i];
    }
    double d = 0;
    for (int i = 0; i < 3; i++)
        d += (cam->pos[i] - cam->target[i]) * (cam->pos[i] - cam->target[i]);
    if (!(d > 0))
        return prt_fail(err, "--camera-pos and --camera-target must differ");
    prt_camera_update(cam);
    return true;
}

void prt_camera_ray(const prt_camera *cam, double px, double py, double dir[3])
{
    double aspect = (double)cam->width / cam->height;
    double sx = (2.0 * px / cam->width - 1.0) * cam->tan_half_fov * aspect;
    double sy = (1.0 - 2.0 * py / cam->height) * cam->tan_half_fov;
    for (int i = 0; i < 3; i++)
        dir[i] = sx * cam->u[i] + sy * cam->v[i] - cam->w[i];
    normalize3(dir);
}

void prt_camera_view_matrix(const prt_camera *cam, float m[16])
{
    /* Rows of the rotation are u, v, w; translation -R pos. Column-major. */
    const double *b[3] = {cam->u, cam->v, cam->w};
    for (int r = 0; r < 3; r++) {
        double t = 0;
        for (int k = 0; k < 3; k++) {
            m[k * 4 + r] = (float)b[r][k];
            t += b[r][k] * cam->pos[k];
        }
        m[12 + r] = (float)-t;
    }
    m[3] = m[7] = m[11] = 0;
    m[15] = 1;
}

void prt_camera_proj_matrix(const prt_camera *cam, double znear, double zfar, float m[16])
{
    /* View space looks along -z; Vulkan clip space has y down and z in [0, 1]. */
    double aspect = (double)cam->width / cam->height;
    double f = 1.0 / cam->tan_half_fov;
    for (int i = 0; i < 16; i++)
        m[i] = 0;
    m[0] = (float)(f / aspect);
    m[5] = (float)-f;
    m[10] = (float)(zfar / (znear - zfar));
    m[11] = -1;
    m[14] = (float)(znear * zfar / (znear - zfar));
}
