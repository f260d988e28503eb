/* Interreflection.
 * 1. A hemispherical bowl (the lower half of a sphere, open to the sky),
 *    diffuse albedo a, constant sky 1. Inside a sphere the form factor from
 *    any point to a patch is area / (4 pi R^2), whatever the point; so every
 *    interior point sees the opening with F = 1/2 and the bowl with 1 - F,
 *    the exit radiance stays uniform bounce after bounce, and with B bounces
 *      L_B = a F sum_{k=0..B} (a (1 - F))^k      (B = 0: shadowed, a F).
 *    Checked for B = 0, 1, 2, 5 and for a = 0.99 with 50 bounces (finite,
 *    close to the limit a F / (1 - a (1 - F))).
 * 2. A closed box seen from inside gets no light at all, at any bounce count:
 *    exactly 0 (a leak test for the ray offsets at edges and corners). */
#include "ref_scenes.h"
#include "test.h"

static void bowl(double a, int bounces, int samples, double extra_tol, int cv)
{
    prt_scene scene = {0};
    uint32_t m = ref_scene_material(&scene, a, 0, 0, 0);
    double c[3] = {0, 0, 0};
    ref_scene_sphere_part(&scene, c, 1.0, 64, 16, M_PI / 2, M_PI, 1, 0, m);
    prt_image env = ref_constant_env(16, 8, 1.0);
    prt_reference *ref = NULL;
    prt_error err;
    prt_reference_params p = {.policy = PRT_POLICY_INTERREFLECTED, .bounces = bounces,
                              .control_variate_order = cv};
    bool ok = prt_reference_create(&ref, &scene, &env, &p, &err);
    CHECK(ok, "create: %s", err.message);
    const double F = 0.5;
    double want = 0, term = a * F;
    for (int k = 0; k <= bounces; k++, term *= a * (1 - F))
        want += term;
    for (uint32_t t = 5; ok && t < scene.triangle_count; t += 211) {
        prt_reference_point pt = {.rho_d = {a, a, a}};
        const uint32_t *tri = scene.indices + 3 * t;
        for (int i = 0; i < 3; i++) {
            pt.p[i] = (scene.positions[3 * tri[0] + i] + scene.positions[3 * tri[1] + i] +
                       scene.positions[3 * tri[2] + i]) / 3.0;
            pt.n[i] = pt.ng[i] = scene.normals[3 * tri[0] + i];
        }
        CHECK(pt.n[1] > -1e-6 || pt.p[1] < 0, "inward normals");
        double mean[3], se[3];
        prt_reference_exit_radiance(ref, &pt, pt.n, samples, t, mean, se);
        char what[96];
        snprintf(what, sizeof what, "bowl a = %.2f, B = %d, triangle %u", a, bounces, t);
        /* 5 standard errors plus the faceting: flat facets of 64 x 16 sit up
         * to 1 - cos(pi / 32) = 0.5% inside the sphere. */
        CHECK_NEAR(mean[0], want, 5 * se[0] + extra_tol, what);
        if (getenv("PRT_TEST_VERBOSE"))
            printf("%s: %.5f +- %.5f, want %.5f\n", what, mean[0], se[0], want);
        CHECK(isfinite(mean[0]), "finite");
    }
    prt_reference_destroy(&ref);
    prt_image_free(&env);
    ref_scene_free(&scene);
}

static void closed_box(void)
{
    prt_scene scene = {0};
    uint32_t m = ref_scene_material(&scene, 0.9, 0.1, 20, 0);
    double lo[3] = {-1, -0.5, -2}, hi[3] = {1.5, 1, 0.5};
    ref_scene_box_inward(&scene, lo, hi, m);
    /* Every face must point into the box. */
    for (uint32_t t = 0; t < scene.triangle_count; t++) {
        const uint32_t *tri = scene.indices + 3 * t;
        double dotc = 0;
        for (int i = 0; i < 3; i++) {
            double centre = 0.5 * (lo[i] + hi[i]);
            dotc += scene.normals[3 * tri[0] + i] * (centre - scene.positions[3 * tri[0] + i]);
        }
        CHECK(dotc > 0, "triangle %u faces out", t);
    }
    prt_image env = ref_constant_env(16, 8, 1.0);
    for (int b = 0; b <= 3; b += 3) {
        prt_reference *ref = NULL;
        prt_error err;
        prt_reference_params p = {.policy = PRT_POLICY_INTERREFLECTED, .bounces = b};
        bool ok = prt_reference_create(&ref, &scene, &env, &p, &err);
        CHECK(ok, "create: %s", err.message);
        prt_camera cam = {.width = 24, .height = 16, .pos = {0.2, 0.3, -0.6},
                          .target = {-1, -0.5, -2}, .fov_deg = 100};
        prt_camera_update(&cam);
        prt_image img;
        prt_reference_render_params rp = {.spp = 8, .seed = 1};
        ok = ok && prt_reference_render(ref, &cam, &rp, &img, &err);
        CHECK(ok, "render: %s", err.message);
        double maxv = 0, minalpha = 1;
        for (long k = 0; ok && k < (long)img.width * img.height; k++) {
            for (int c = 0; c < 3; c++)
                maxv = fmax(maxv, img.pixels[4 * k + c]);
            minalpha = fmin(minalpha, img.pixels[4 * k + 3]);
        }
        CHECK(maxv == 0, "light leaks into the closed box (B = %d): %g", b, maxv);
        CHECK(minalpha == 1, "a camera ray escaped the box: coverage %g", minalpha);
        if (ok)
            prt_image_free(&img);
        prt_reference_destroy(&ref);
    }
    prt_image_free(&env);
    ref_scene_free(&scene);
}

int main(void)
{
    bowl(0.8, 0, 30000, 3e-3, 0);
    bowl(0.8, 1, 30000, 3e-3, 0);
    bowl(0.8, 2, 30000, 3e-3, 0);
    bowl(0.8, 5, 30000, 3e-3, 0);
    bowl(0.99, 50, 2000, 1e-2, 0);
    bowl(0.8, 2, 30000, 3e-3, 4); /* with the control variate: still unbiased */
    closed_box();
    return prt_test_end("ref_interreflect");
}
