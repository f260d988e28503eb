/* White furnace: under a constant environment L, a convex diffuse object of
 * albedo a has exit radiance a L everywhere (unshadowed and shadowed alike,
 * since a convex object never blocks its own upper hemisphere); a glossy
 * surface (k_s = 1, rho_d = 0) has the hemisphere integral of the lobe,
 *   G(gamma) = 1 - (s + 1) / pi * int_0^sin(gamma) t^s acos(t cot(gamma) / sqrt(1 - t^2)) dt,
 * gamma the angle between n and v (= between n and R), so G(0) = 1, and for
 * s = 0 exactly G = 1 - gamma / pi (a lune of two hemispheres). */
#include "ref_scenes.h"
#include "test.h"

/* G(gamma) by composite Gauss-Legendre on [0, sin gamma] (the integrand's
 * only kink is at the upper end, where acos reaches 0 like a square root:
 * substituting t = sin(gamma) (1 - x^2) makes it smooth). */
static double glossy_hemisphere_integral(double s, double gamma)
{
    if (gamma <= 0)
        return 1;
    double sg = sin(gamma), cg = cos(gamma) / sg;
    static const double gx[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                 0.5384693101056831, 0.9061798459386640};
    static const double gw[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889,
                                 0.4786286704993665, 0.2369268850561891};
    int pieces = 2000;
    double sum = 0;
    for (int k = 0; k < pieces; k++)
        for (int q = 0; q < 5; q++) {
            double x = (k + 0.5 * (gx[q] + 1)) / pieces; /* x in [0, 1] */
            double t = sg * (1 - x * x), dt = sg * 2 * x;
            double c = t * cg / sqrt(1 - t * t);
            double a = c >= 1 ? 0 : acos(c);
            sum += gw[q] * 0.5 / pieces * pow(t, s) * a * dt;
        }
    return 1 - (s + 1) / M_PI * sum;
}

static void furnace_diffuse_camera(prt_policy policy)
{
    /* Flat facets: shading normal = geometric normal, so the tessellated
     * sphere is exactly convex for the shadow rays too. */
    prt_scene scene = {0};
    double c[3] = {0.3, -0.2, 0.1};
    uint32_t m = ref_scene_material(&scene, 0.7, 0, 0, 0);
    ref_scene_sphere(&scene, c, 1.0, 24, 12, 0, m);
    prt_image env = ref_constant_env(16, 8, 2.0);
    prt_reference *ref = NULL;
    prt_error err;
    prt_reference_params p = {.policy = policy};
    bool ok = prt_reference_create(&ref, &scene, &env, &p, &err);
    CHECK(ok, "create: %s", err.message);
    if (ok) {
        prt_camera cam = {.width = 32, .height = 32};
        float lo[3] = {-0.7f, -1.2f, -0.9f}, hi[3] = {1.3f, 0.8f, 1.1f};
        prt_camera_frame_bounds(&cam, lo, hi);
        prt_image img;
        prt_reference_render_params rp = {.spp = 16, .seed = 7, .pixel_centers = true};
        ok = prt_reference_render(ref, &cam, &rp, &img, &err);
        CHECK(ok, "render: %s", err.message);
        double sum = 0, sum2 = 0, worst = 0;
        long covered = 0, background_bad = 0;
        for (int y = 0; ok && y < img.height; y++)
            for (int x = 0; x < img.width; x++) {
                float *px = prt_image_pixel(&img, x, y);
                if (px[3] == 1) {
                    double v = (px[0] + px[1] + px[2]) / 3;
                    sum += v;
                    sum2 += v * v;
                    covered++;
                    worst = fmax(worst, fabs(v - 1.4));
                } else if (px[3] == 0) {
                    /* The background is the environment itself. */
                    if (px[0] != 2.0f || px[1] != 2.0f || px[2] != 2.0f)
                        background_bad++;
                } else {
                    background_bad++; /* pixel centres give coverage 0 or 1 */
                }
            }
        CHECK(covered > 150, "only %ld covered pixels", covered);
        CHECK(background_bad == 0, "%ld background pixels are not the environment", background_bad);
        /* The image mean over covered pixels: a L = 1.4, each pixel an average
         * of 16 * 3 samples; 5 standard errors of the mean (from the pixel
         * spread) plus float rounding. */
        if (covered > 1) {
            double mean = sum / covered;
            double sd = sqrt(fmax(0.0, (sum2 - covered * mean * mean) / (covered - 1)));
            CHECK_NEAR(mean, 1.4, 5 * sd / sqrt((double)covered) + 1e-6, "furnace image mean");
            /* No pixel far off: a per-pixel bound at 6 pixel standard deviations. */
            CHECK(worst <= 6 * sd + 1e-6, "a pixel is %g off (pixel sd %g)", worst, sd);
        }
        prt_image_free(&img);
    }
    prt_reference_destroy(&ref);
    prt_image_free(&env);
    ref_scene_free(&scene);
}

static void furnace_points(void)
{
    /* Point queries on a flat-faceted sphere (shading normal = facet normal),
     * diffuse, shadowed: exactly a L, within 5 standard errors. */
    prt_scene scene = {0};
    double c[3] = {0, 0, 0};
    uint32_t m = ref_scene_material(&scene, 0.5, 0, 0, 0);
    ref_scene_sphere(&scene, c, 1.0, 16, 8, 0, m);
    prt_image env = ref_constant_env(32, 16, 1.0);
    prt_error err;
    for (int pol = 0; pol < 2; pol++) {
        prt_reference *ref = NULL;
        prt_reference_params p = {.policy = pol ? PRT_POLICY_SHADOWED : PRT_POLICY_UNSHADOWED};
        bool ok = prt_reference_create(&ref, &scene, &env, &p, &err);
        CHECK(ok, "create: %s", err.message);
        for (uint32_t t = 0; ok && t < scene.triangle_count; t += 37) {
            prt_reference_point pt = {.rho_d = {0.5, 0.5, 0.5}};
            const uint32_t *tri = scene.indices + 3 * t;
            for (int i = 0; i < 3; i++) {
                pt.p[i] = (scene.positions[3 * tri[0] + i] + scene.positions[3 * tri[1] + i] +
                           scene.positions[3 * tri[2] + i]) / 3.0;
                pt.n[i] = pt.ng[i] = scene.normals[3 * tri[0] + i];
            }
            double mean[3], se[3];
            prt_reference_exit_radiance(ref, &pt, pt.n, 4000, t, mean, se);
            CHECK_NEAR(mean[0], 0.5, 5 * se[0] + 1e-9, "diffuse furnace point");
        }
        prt_reference_destroy(&ref);
    }
    prt_image_free(&env);
    ref_scene_free(&scene);
}

static void furnace_glossy(void)
{
    /* The closed form itself: s = 0 is the lune 1 - gamma / pi. */
    for (double g = 0.1; g < 1.5; g += 0.35)
        CHECK_NEAR(glossy_hemisphere_integral(0, g), 1 - g / M_PI, 1e-7, "lune formula");

    /* An unshadowed glossy point (no geometry needed) against G(gamma). */
    prt_scene scene = {0};
    prt_image env = ref_constant_env(32, 16, 1.0);
    prt_error err;
    /* Also with the control variate (its glossy part: P_s over the whole
     * sphere minus the Monte Carlo of what the horizon removes). */
    for (int cv = 0; cv <= 3; cv += 3) {
        prt_reference *ref = NULL;
        bool ok = prt_reference_create(&ref, &scene, &env,
                                       &(prt_reference_params){.control_variate_order = cv}, &err);
        CHECK(ok, "create: %s", err.message);
        const double exps[3] = {0, 10, 300};
        for (int e = 0; ok && e < 3; e++)
            for (double gamma = 0; gamma < 1.5; gamma += 0.3) {
                prt_reference_point pt = {.p = {0, 0, 0}, .n = {0, 1, 0}, .ng = {0, 1, 0},
                                          .k_s = {1, 1, 1}, .phong_s = exps[e]};
                double v[3] = {sin(gamma), cos(gamma), 0}, mean[3], se[3];
                prt_reference_exit_radiance(ref, &pt, v, 4000, 11 + e, mean, se);
                double want = glossy_hemisphere_integral(exps[e], gamma);
                char what[64];
                snprintf(what, sizeof what, "glossy furnace s=%g gamma=%.1f", exps[e], gamma);
                CHECK_NEAR(mean[0], want, 5 * se[0] + 1e-9, what);
                if (gamma == 0)
                    CHECK_NEAR(mean[0], 1, 5 * se[0] + 1e-9, "glossy at normal incidence");
            }
        prt_reference_destroy(&ref);
    }
    prt_image_free(&env);
}

int main(void)
{
    furnace_diffuse_camera(PRT_POLICY_UNSHADOWED);
    furnace_diffuse_camera(PRT_POLICY_SHADOWED);
    furnace_points();
    furnace_glossy();
    return prt_test_end("ref_furnace");
}
