/* Sphere over a plane, shadowed, constant environment 1: a plane point at
 * horizontal distance d from the foot of a sphere of radius r whose centre is
 * h above the plane sees the sphere as a cap of angular radius asin(r / D),
 * D = sqrt(h^2 + d^2), centred at cos(theta) = h / D; its projected solid
 * angle is pi (r / D)^2 (h / D) while the cap is above the horizon (h > r),
 * so the exit radiance is a (1 - r^2 h / D^3).
 *
 * The same scene at scales 1e-3 and 1e4 and translated by 1e5 (scale 10) must
 * give the same numbers: ray offsets are relative to the scene size and the
 * geometry is rebased before Embree sees it in float. The control variate
 * (an exact SH integral minus its Monte Carlo estimate) must not bias it. */
#include "ref_scenes.h"
#include "test.h"

static void run(double scale, double shift, int cv, const char *label)
{
    const double a = 0.6, r = 1.0, h = 1.5;
    prt_scene scene = {0};
    uint32_t ms = ref_scene_material(&scene, 0.9, 0, 0, 0);
    uint32_t mp = ref_scene_material(&scene, a, 0, 0, 0);
    double c[3] = {0, h, 0};
    /* 96 x 48 facets: the inscribed polyhedron's silhouette is within
     * 1 - cos(pi / 96) = 5e-4 of r, a relative 1e-3 of the blocked part. */
    ref_scene_sphere(&scene, c, r, 96, 48, 1, ms);
    ref_scene_floor(&scene, 0, 0, 0, 6, mp);
    double off[3] = {shift, shift, shift};
    ref_scene_transform(&scene, scale, off);
    prt_image env = ref_constant_env(32, 16, 1.0);
    prt_reference *ref = NULL;
    prt_error err;
    prt_reference_params p = {.policy = PRT_POLICY_SHADOWED, .control_variate_order = cv};
    bool ok = prt_reference_create(&ref, &scene, &env, &p, &err);
    CHECK(ok, "%s: create: %s", label, err.message);
    const double ds[5] = {0, 0.5, 1.0, 2.0, 3.5};
    for (int k = 0; ok && k < 5; k++) {
        double d = ds[k], D = sqrt(h * h + d * d);
        double want = a * (1 - r * r * h / (D * D * D));
        prt_reference_point pt = {.p = {shift + scale * d * 0.6, shift, shift + scale * d * 0.8},
                                  .n = {0, 1, 0}, .ng = {0, 1, 0}, .rho_d = {a, a, a}};
        double v[3] = {0, 1, 0}, mean[3], se[3];
        prt_reference_exit_radiance(ref, &pt, v, 20000, 100 + k, mean, se);
        char what[96];
        snprintf(what, sizeof what, "%s: plane point d = %.1f", label, d);
        /* 5 standard errors plus the tessellation's 1e-3 of the blocked part. */
        CHECK_NEAR(mean[0], want, 5 * se[0] + 1e-3 * a, what);
    }
    prt_reference_destroy(&ref);
    prt_image_free(&env);
    ref_scene_free(&scene);
}

int main(void)
{
    run(1, 0, 0, "unit");
    run(1, 0, 5, "unit, control variate order 5");
    run(1e-3, 0, 0, "scale 1e-3");
    run(1e4, 0, 0, "scale 1e4");
    run(10, 1e5, 0, "scale 10 at 1e5");
    return prt_test_end("ref_sphere_plane");
}
