/* Analytic images from the full renderer (compute + raster + background):
 *  1. a convex diffuse sphere of albedo a under a constant environment L = 1
 *     renders a in every covered pixel and 1 (alpha 0) elsewhere;
 *  2. a glossy sphere (k_s = 1, rho_d = 0, Phong s = 8) under the same light
 *     renders at normal incidence the order-N series
 *       V_N = sum_{l<N} f_l (2l + 1) / 2 int_0^1 P_l(t) dt
 *     (the hemisphere's zonal expansion times the lobe's factors f_l), which
 *     tends to int_H P_s = 1 as N grows; orders 2 to 6;
 *  3. --rotate-env semantics: with the environment rotated by R, the pixel
 *     facing the camera (n = +z) shows the unrotated irradiance at R^-1 n and
 *     the background centre pixel shows L(R^-1 (-z)).
 * Float pipeline: relative tolerances 1e-5 (1 and 2) and 2e-4 (3: float
 * rotation of a 9-term sum with the background's nearest texel, see below). */
#include "gpu/gpu_test.h"
#include "core/rotation.h"
#include "image/envmap.h"

static prt_renderer *make(prt_gpu *gpu, prt_file *f, prt_renderer *r)
{
    prt_error err;
    prt_render_params rp = {0};
    if (!prt_renderer_create(r, gpu, f, &rp, &err)) {
        CHECK(false, "create: %s", err.message);
        return NULL;
    }
    return r;
}

static bool render(prt_renderer *r, const prt_render_view *view, const prt_image *env, prt_image *img)
{
    prt_error err;
    prt_offscreen off;
    bool ok = (!env || prt_renderer_set_env_map(r, env, &err)) &&
              prt_offscreen_create(r, (uint32_t)view->camera.width, (uint32_t)view->camera.height, &off, &err);
    if (ok) {
        ok = prt_offscreen_render(r, &off, view, img, &err);
        prt_offscreen_destroy(r, &off);
    }
    CHECK(ok, "render: %s", err.message);
    return ok;
}

static void constant_env(prt_image *env, float value)
{
    prt_error err;
    prt_image_create(env, 16, 8, 3, &err);
    for (int k = 0; k < 16 * 8 * 3; k++)
        env->pixels[k] = value;
}

static void test_diffuse_constant(prt_gpu *gpu)
{
    const float a = 0.6f;
    prt_file f;
    prt_test_sphere_params sp = {.order = 3, .channels = 1, .nlat = 32, .nlon = 64, .rho_d = a};
    prt_test_sphere(&f, &sp);
    prt_renderer r;
    prt_image env, img = {0};
    constant_env(&env, 1.0f);
    double coeffs[27] = {sqrt(4 * M_PI), sqrt(4 * M_PI), sqrt(4 * M_PI)}; /* L = 1 */
    if (make(gpu, &f, &r)) {
        prt_render_view view;
        prt_render_view_default(&r, 96, 64, &view);
        view.env_coeffs = coeffs;
        if (render(&r, &view, &env, &img)) {
            long covered = 0, bad = 0, bg_bad = 0;
            double worst = 0;
            for (long p = 0; p < 96 * 64; p++) {
                const float *px = img.pixels + 4 * p;
                if (px[3] == 1.0f) {
                    covered++;
                    for (int c = 0; c < 3; c++) {
                        double e = fabs(px[c] - a) / a;
                        worst = e > worst ? e : worst;
                        bad += e > 1e-5;
                    }
                } else {
                    bg_bad += px[3] != 0.0f || fabs(px[0] - 1) > 1e-6;
                }
            }
            /* The silhouette: a circle of angular radius asin(r / d) seen
             * through tan(fov/2); the 64-gon loses (1 - sin(2pi/64)/(2pi/64)) < 0.2%. */
            double d = 0;
            for (int i = 0; i < 3; i++)
                d += view.camera.pos[i] * view.camera.pos[i];
            d = sqrt(d);
            double rpx = tan(asin(1 / d)) / view.camera.tan_half_fov * 32.0;
            double expect = M_PI * rpx * rpx;
            printf("diffuse: %ld covered pixels (expected %.0f), max relative error %.2g (albedo %.2f)\n", covered,
                   expect, worst, a);
            CHECK(fabs(covered - expect) < 0.02 * expect, "covered %ld vs %.0f", covered, expect);
            CHECK(bad == 0, "%ld channel values off albedo %.2f by more than 1e-5 (worst %.3g)", bad, a, worst);
            CHECK(bg_bad == 0, "%ld background pixels are not (1, alpha 0)", bg_bad);
        }
        prt_renderer_destroy(&r);
    }
    prt_image_free(&img);
    prt_image_free(&env);
    prt_test_file_free(&f);
}

static void test_glossy_constant(prt_gpu *gpu)
{
    const double s = 8;
    for (int order = 2; order <= 6; order++) {
        prt_file f;
        prt_test_sphere_params sp = {.order = order, .channels = 1, .nlat = 16, .nlon = 32,
                                     .glossy = PRT_TEST_GLOSSY_HEMISPHERE, .k_s = 1, .phong_s = (float)s};
        prt_test_sphere(&f, &sp);
        double fl[16], expect = 0;
        prt_sh_kernel_phong(order, s, fl);
        for (int l = 0; l < order; l++)
            expect += fl[l] * (2 * l + 1) / 2.0 * prt_test_legendre_half_integral(l);
        prt_renderer r;
        prt_image img = {0};
        double coeffs[3 * 36] = {sqrt(4 * M_PI), sqrt(4 * M_PI), sqrt(4 * M_PI)};
        if (make(gpu, &f, &r)) {
            /* Odd size: the centre pixel's ray is exactly -w, hits the pole
             * vertex (n = +z) at normal incidence: R = n = v. */
            prt_render_view view;
            prt_render_view_default(&r, 65, 65, &view);
            view.env_coeffs = coeffs;
            if (render(&r, &view, NULL, &img)) {
                const float *px = prt_image_pixel(&img, 32, 32);
                printf("glossy order %d, s = %g: closed form V_N = %.7f (limit 1), rendered %.7f\n", order, s,
                       expect, px[0]);
                CHECK(px[3] == 1.0f, "centre pixel covered");
                for (int c = 0; c < 3; c++)
                    CHECK(fabs(px[c] - expect) <= 1e-5 * expect, "order %d channel %d: %.7f vs closed form %.7f",
                          order, c, px[c], expect);
            }
            prt_renderer_destroy(&r);
        }
        prt_image_free(&img);
        prt_test_file_free(&f);
    }
}

/* A smooth non-constant map: brighter towards +x, bluer towards +y. */
static void gradient_env(prt_image *env)
{
    prt_error err;
    prt_image_create(env, 64, 32, 3, &err);
    for (int j = 0; j < 32; j++)
        for (int i = 0; i < 64; i++) {
            double d[3];
            prt_latlong_to_dir((i + 0.5) / 64, (j + 0.5) / 32, d);
            float *p = prt_image_pixel(env, i, j);
            p[0] = (float)(1.0 + 0.8 * d[0] + 0.3 * d[2]);
            p[1] = (float)(0.8 + 0.5 * d[0] * d[1]);
            p[2] = (float)(0.6 + 0.5 * d[1] + 0.4 * d[2] * d[2]);
        }
}

static void test_rotate_env(prt_gpu *gpu)
{
    prt_file f;
    prt_test_sphere_params sp = {.order = 3, .channels = 1, .nlat = 16, .nlon = 32, .rho_d = 1};
    prt_test_sphere(&f, &sp);
    prt_image env, img = {0};
    gradient_env(&env);
    double coeffs[27];
    prt_sh_project_latlong(&env, 3, coeffs);
    prt_renderer r;
    if (make(gpu, &f, &r)) {
        prt_render_view view;
        prt_render_view_default(&r, 65, 65, &view);
        view.env_coeffs = coeffs;
        double axis[3] = {1, 2, 0.5};
        prt_rot_axis_angle(axis, 70, view.env_rotation);
        if (render(&r, &view, &env, &img)) {
            double n[3] = {0, 0, 1}, rn[3], y[9];
            double rinv[9];
            prt_rot_transpose(view.env_rotation, rinv);
            prt_rot_apply(rinv, n, rn);
            prt_sh_eval_d(3, rn, y);
            const float *px = prt_image_pixel(&img, 32, 32);
            for (int c = 0; c < 3; c++) {
                double e = 0;
                for (int i = 0; i < 9; i++)
                    e += prt_test_cosine_lobe((int)sqrt((double)i)) * y[i] * coeffs[3 * i + c];
                CHECK(fabs(px[c] - e) <= 2e-4 * e, "rotated env, front pixel channel %d: %.6f vs %.6f", c, px[c], e);
            }
            /* Background: a corner pixel, whose ray is prt_camera_ray's, shows
             * the texel of R^-1 d (nearest, as the reference path tracer). */
            const float *bg = prt_image_pixel(&img, 0, 0);
            double d[3], rd[3], u, v;
            prt_camera_ray(&view.camera, 0.5, 0.5, d);
            prt_rot_apply(rinv, d, rd);
            prt_dir_to_latlong(rd, &u, &v);
            const float *texel = prt_image_pixel(&env, (int)(u * 64), (int)(v * 32));
            CHECK(bg[3] == 0.0f, "corner is background");
            for (int c = 0; c < 3; c++)
                CHECK(bg[c] == texel[c], "background channel %d: %.6f vs texel %.6f", c, bg[c], texel[c]);
        }
        prt_renderer_destroy(&r);
    }
    prt_image_free(&img);
    prt_image_free(&env);
    prt_test_file_free(&f);
}

int main(void)
{
    prt_gpu gpu;
    prt_test_gpu_open(&gpu);
    test_diffuse_constant(&gpu);
    test_glossy_constant(&gpu);
    test_rotate_env(&gpu);
    prt_test_gpu_close(&gpu);
    return prt_test_end("test_render_analytic");
}
