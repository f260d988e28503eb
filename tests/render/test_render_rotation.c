/* --rotate-object R renders the same image as --rotate-env R^-1 with the
 * camera turned with the object (CONVENTIONS.md: rotating the object by R is
 * rotating the environment by R^-1), background included. Sphere with the
 * analytic diffuse transfer plus a glossy part with M = I (both rotation
 * covariant), order 4, a non-constant map.
 *
 * Metric: per pixel, max over RGB of |a - b| / max(b, 1e-3) <= 1e-4 (the two
 * paths differ only in float rounding of matrix products), allowing at most
 * 0.3% of pixels to differ more (coverage flips on the silhouette and
 * nearest-texel flips of the background where a ray lands on a texel edge). */
#include "core/rotation.h"
#include "gpu/gpu_test.h"
#include "image/envmap.h"

static bool render(prt_renderer *r, const prt_render_view *view, prt_image *img)
{
    prt_error err;
    prt_offscreen off;
    bool ok = prt_offscreen_create(r, (uint32_t)view->camera.width, (uint32_t)view->camera.height, &off, &err);
    if (ok) {
        ok = prt_offscreen_render(r, &off, view, img, &err);
        prt_offscreen_destroy(r, &off);
    }
    CHECK(ok, "render: %s", err.message);
    return ok;
}

int main(void)
{
    prt_gpu gpu;
    prt_test_gpu_open(&gpu);
    prt_error err;
    prt_file f;
    prt_test_sphere_params sp = {.order = 4, .channels = 1, .nlat = 24, .nlon = 48,
                                 .glossy = PRT_TEST_GLOSSY_IDENTITY, .rho_d = 0.5f, .k_s = 0.5f, .phong_s = 4};
    prt_test_sphere(&f, &sp);
    prt_image env;
    prt_image_create(&env, 128, 64, 3, &err);
    for (int j = 0; j < 64; j++)
        for (int i = 0; i < 128; i++) {
            double d[3];
            prt_latlong_to_dir((i + 0.5) / 128, (j + 0.5) / 64, d);
            float *p = prt_image_pixel(&env, i, j);
            double blob = exp(8 * (d[0] * 0.6 + d[1] * 0.64 + d[2] * 0.48 - 1));
            p[0] = (float)(0.5 + 0.4 * d[0] + 3 * blob);
            p[1] = (float)(0.5 + 0.3 * d[1] + 2 * blob);
            p[2] = (float)(0.6 + 0.3 * d[2] * d[0] + blob);
        }
    double coeffs[48];
    prt_sh_project_latlong(&env, 4, coeffs);
    prt_renderer r;
    prt_render_params rp = {0};
    CHECK(prt_renderer_create(&r, &gpu, &f, &rp, &err) && prt_renderer_set_env_map(&r, &env, &err), "create: %s",
          err.message);
    double axis[3] = {0.3, 1, 0.2}, rot[9], rinv[9];
    prt_rot_axis_angle(axis, 50, rot);
    prt_rot_transpose(rot, rinv);

    prt_render_view a, b;
    prt_render_view_default(&r, 80, 60, &a);
    b = a;
    b.env_coeffs = a.env_coeffs = coeffs;
    /* a: object and camera turned by R */
    memcpy(a.object_rotation, rot, sizeof rot);
    double p[3];
    prt_rot_apply(rot, a.camera.pos, p);
    memcpy(a.camera.pos, p, sizeof p);
    prt_rot_apply(rot, b.camera.u, a.camera.u);
    prt_rot_apply(rot, b.camera.v, a.camera.v);
    prt_rot_apply(rot, b.camera.w, a.camera.w);
    /* b: the environment turned by R^-1 */
    memcpy(b.env_rotation, rinv, sizeof rinv);
    prt_image ia = {0}, ib = {0};
    if (render(&r, &a, &ia) && render(&r, &b, &ib)) {
        long n = 80 * 60, off = 0, covered = 0;
        double worst = 0;
        for (long k = 0; k < n; k++) {
            const float *x = ia.pixels + 4 * k, *y = ib.pixels + 4 * k;
            covered += y[3] == 1.0f;
            double e = x[3] != y[3] ? 1.0 : 0.0;
            for (int c = 0; c < 3; c++) {
                double d = fabs(x[c] - y[c]) / fmax(y[c], 1e-3);
                e = d > e ? d : e;
            }
            if (e > 1e-4)
                off++;
            else if (e > worst)
                worst = e;
        }
        printf("object R vs env R^-1: %ld of %ld pixels (%ld covered) differ by more than 1e-4; the rest by at most %.2g\n",
               off, n, covered, worst);
        CHECK(covered > n / 10, "the sphere is in view (%ld pixels)", covered);
        CHECK(off <= n * 3 / 1000, "%ld pixels differ (allowed %ld)", off, n * 3 / 1000);
        /* The rotation matters: the unrotated render differs from both. */
        prt_render_view c = b;
        prt_rot_identity(c.env_rotation);
        prt_image ic = {0};
        if (render(&r, &c, &ic)) {
            long differ = 0;
            for (long k = 0; k < n; k++)
                differ += ic.pixels[4 * k + 3] == 1.0f && fabs(ic.pixels[4 * k] - ib.pixels[4 * k]) > 1e-2;
            CHECK(differ > covered / 2, "without the rotation %ld of %ld covered pixels change", differ, covered);
        }
        prt_image_free(&ic);
    }
    prt_image_free(&ia);
    prt_image_free(&ib);
    prt_renderer_destroy(&r);
    prt_image_free(&env);
    prt_test_file_free(&f);
    prt_test_gpu_close(&gpu);
    return prt_test_end("test_render_rotation");
}
