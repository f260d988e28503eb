/* The reference computes the SH projection of the map and the Phong lobe's
 * zonal factors itself, independently of the SH library, so that --env-order
 * checks the library: both must agree (projection to 1e-9 relative to the
 * largest coefficient, factors to 1e-7 absolute: the library may use a
 * different stable formula for large s). */
#include "image/envmap.h"
#include "reference/reference_internal.h"
#include "ref_scenes.h"
#include "test.h"

int main(void)
{
    prt_image env;
    prt_image_create(&env, 48, 24, 3, NULL);
    for (int j = 0; j < 24; j++)
        for (int i = 0; i < 48; i++) {
            float *p = prt_image_pixel(&env, i, j);
            p[0] = (float)(1 + sin(0.3 * i) * cos(0.2 * j));
            p[1] = (float)((i * 13 + j * 7) % 11) * 0.1f;
            p[2] = (i == 30 && j == 5) ? 100.0f : 0.2f;
        }
    const int order = 8;
    prt_scene scene = {0};
    prt_reference *ref = NULL;
    prt_error err;
    prt_reference_params p = {.env_order = order};
    CHECK(prt_reference_create(&ref, &scene, &env, &p, &err), "create: %s", err.message);
    double lib[3 * PRT_SH_MAX_COEFFS];
    prt_sh_project_latlong(&env, order, lib);
    double big = 0, worst = 0;
    for (int k = 0; k < 3 * order * order; k++)
        big = fmax(big, fabs(lib[k]));
    for (int k = 0; ref && k < 3 * order * order; k++)
        worst = fmax(worst, fabs(lib[k] - ref->sh[k]));
    CHECK(ref && worst <= 1e-9 * big, "projection differs by %g (largest %g)", worst, big);

    const double ss[6] = {0, 1, 3.7, 60, 2000, 1e4};
    for (int e = 0; e < 6; e++) {
        double a[PRT_SH_MAX_ORDER], b[PRT_SH_MAX_ORDER];
        prt_ref_phong_factors(10, ss[e], a);
        prt_sh_kernel_phong(10, ss[e], b);
        for (int l = 0; l < 10; l++)
            CHECK_NEAR(a[l], b[l], 1e-7, "Phong factor vs the SH library");
    }
    prt_reference_destroy(&ref);
    prt_image_free(&env);
    return prt_test_end("ref_sh_crosscheck");
}
