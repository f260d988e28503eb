/* The reference's per-pixel noise (prt_reference_render_params.variance_out),
 * which the integration metric subtracts: it must be the actual variance of
 * a pixel's mean. K independent renders (seeds 1..K) of the sphere over a
 * floor, interreflected, under a map with a hot texel: the spread of the K
 * means about their average estimates Var(mean) with K - 1 degrees of
 * freedom in every pixel channel; summed over the image, against the sum of
 * the renders' own variance_out, the ratio is 1 within about
 * sqrt(2 / ((K - 1) n_eff)) (n_eff: the effective count of pixel channels,
 * a few hundred here), so 1 +- 0.15 at K = 16. Also: with one sample per
 * pixel there is no variance to give (zeros), and the mean it comes with is
 * the render without variance_out, bit for bit. */
#include "ref_scenes.h"
#include "test.h"

#define K 16

int main(void)
{
    prt_scene scene = {0};
    ref_scene_sphere_over_floor(&scene);
    prt_image env = ref_constant_env(16, 8, 1.0);
    prt_image_pixel(&env, 3, 2)[0] = 40;
    prt_reference *ref = NULL;
    prt_error err;
    prt_reference_params p = {.policy = PRT_POLICY_INTERREFLECTED, .bounces = 1};
    CHECK(prt_reference_create(&ref, &scene, &env, &p, &err), "create: %s", err.message);
    prt_camera cam = {.width = 24, .height = 16, .pos = {0.5, 2.5, 4}, .target = {0, 0.5, 0}};
    prt_camera_update(&cam);
    size_t n = (size_t)cam.width * cam.height * 4;
    double *sum = calloc(n, sizeof(double)), *sum2 = calloc(n, sizeof(double)), *var = calloc(n, sizeof(double));
    prt_image plain = {0};
    bool ok = ref && sum && sum2 && var;
    for (int k = 0; ok && k < K; k++) {
        prt_image img = {0}, v = {0};
        prt_reference_render_params rp = {.spp = 32, .threads = 2, .seed = 1 + k, .pixel_centers = true,
                                          .variance_out = &v};
        ok = prt_reference_render(ref, &cam, &rp, &img, &err);
        CHECK(ok, "render: %s", err.message);
        if (ok && k == 0) {
            rp.variance_out = NULL;
            CHECK(prt_reference_render(ref, &cam, &rp, &plain, &err), "render: %s", err.message);
            CHECK(plain.pixels && memcmp(plain.pixels, img.pixels, n * sizeof(float)) == 0,
                  "the mean does not depend on variance_out");
        }
        for (size_t i = 0; ok && i < n; i++) {
            if (i % 4 == 3)
                continue;
            sum[i] += img.pixels[i];
            sum2[i] += (double)img.pixels[i] * img.pixels[i];
            var[i] += v.pixels[i] / K;
        }
        prt_image_free(&img);
        prt_image_free(&v);
    }
    double spread = 0, stated = 0;
    for (size_t i = 0; ok && i < n; i++) {
        if (i % 4 == 3)
            continue;
        double m = sum[i] / K;
        spread += (sum2[i] - K * m * m) / (K - 1);
        stated += var[i];
    }
    printf("variance of the pixel means: actual %.6g (over %d seeds), stated %.6g, ratio %.3f\n", spread, K,
           stated, spread / stated);
    CHECK(stated > 0 && fabs(spread / stated - 1) < 0.15, "variance_out is the mean's variance: ratio %.3f",
          spread / stated);

    prt_image one = {0}, v1 = {0};
    prt_reference_render_params r1 = {.spp = 1, .threads = 2, .seed = 3, .pixel_centers = true, .variance_out = &v1};
    CHECK(prt_reference_render(ref, &cam, &r1, &one, &err), "render: %s", err.message);
    double vmax = 0;
    for (size_t i = 0; v1.pixels && i < n; i++)
        vmax = fmax(vmax, v1.pixels[i]);
    CHECK(v1.pixels && vmax == 0, "one sample: variance 0 (%g)", vmax);
    prt_image_free(&one);
    prt_image_free(&v1);
    prt_image_free(&plain);
    free(sum);
    free(sum2);
    free(var);
    prt_reference_destroy(&ref);
    prt_image_free(&env);
    ref_scene_free(&scene);
    return prt_test_end("test_ref_variance");
}
