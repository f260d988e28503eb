/* Hard environment maps: a sun 10^5 times brighter than the sky, a black map
 * and a 2x1 map. Checks that projections stay finite, reports the ringing the
 * sun causes (the minimum of the order-N reconstruction over the sphere) and
 * checks that the Hann and Lanczos windows reduce it. */
#include "image/image.h"
#include "sh/sh.h"
#include "test.h"

/* Minimum of the reconstruction sum_i c_i Y_i over 20000 Fibonacci directions. */
static double reconstruction_min(int order, const double *coeffs)
{
    double lo = INFINITY, y[PRT_SH_MAX_COEFFS];
    const int n = 20000;
    for (int k = 0; k < n; k++) {
        double z = 1 - (2.0 * k + 1) / n, r = sqrt(1 - z * z), phi = k * 2.399963229728653;
        double d[3] = {r * cos(phi), r * sin(phi), z};
        prt_sh_eval_d(order, d, y);
        double v = 0;
        for (int i = 0; i < order * order; i++)
            v += coeffs[3 * i] * y[i];
        lo = fmin(lo, v);
    }
    return lo;
}

int main(void)
{
    prt_image img;
    prt_error err;
    CHECK(prt_image_create(&img, 256, 128, 3, &err), "create");
    for (long k = 0; k < 256L * 128 * 3; k++)
        img.pixels[k] = 1.0f;
    float *sun = prt_image_pixel(&img, 100, 40);
    sun[0] = sun[1] = sun[2] = 1e5f;

    static double c[3 * PRT_SH_MAX_COEFFS], w[3 * PRT_SH_MAX_COEFFS];
    const int orders[] = {3, 6, 10};
    for (int o = 0; o < 3; o++) {
        int order = orders[o];
        prt_sh_project_latlong(&img, order, c);
        bool finite = true;
        for (int i = 0; i < 3 * order * order; i++)
            finite = finite && isfinite(c[i]);
        CHECK(finite, "order %d: finite coefficients under a 1e5 sun", order);
        double min_none = reconstruction_min(order, c);
        double mins[3] = {min_none, 0, 0};
        for (int win = 1; win <= 2; win++) {
            for (int l = 0; l < order; l++)
                for (int m = -l; m <= l; m++)
                    for (int ch = 0; ch < 3; ch++) {
                        int i = prt_sh_index(l, m);
                        w[3 * i + ch] = c[3 * i + ch] * prt_sh_window_weight((prt_sh_window)win, l, order);
                    }
            mins[win] = reconstruction_min(order, w);
            CHECK(w[0] == c[0], "windows keep the average (w_0 = 1)");
        }
        /* The sky is 1 everywhere: any reconstruction below 1 is ringing, and
         * the sun's lobes make it negative (nonphysical radiance) unwindowed. */
        printf("order %2d: reconstruction minimum none %.1f, hann %.1f, lanczos %.1f (sky is 1)\n",
               order, mins[0], mins[1], mins[2]);
        CHECK(min_none < 0, "order %d: the sun rings below zero without a window (%g)", order, min_none);
        CHECK(mins[1] > min_none && mins[2] > min_none,
              "order %d: windows reduce ringing (none %g, hann %g, lanczos %g)", order, mins[0],
              mins[1], mins[2]);
    }

    /* Black map: every coefficient exactly zero. */
    for (long k = 0; k < 256L * 128 * 3; k++)
        img.pixels[k] = 0.0f;
    prt_sh_project_latlong(&img, 10, c);
    bool zero = true;
    for (int i = 0; i < 300; i++)
        zero = zero && c[i] == 0.0;
    CHECK(zero, "a black map projects to exactly zero");
    prt_image_free(&img);

    /* 2x1 map: two hemispheres (u < 0.5: z < 0; u > 0.5: z > 0) of radiance a
     * and b. L_00 = 2 pi (a + b) Y_00 exactly (exact solid angles, constant
     * Y_00); higher bands are one midpoint sample per hemisphere: only finite. */
    CHECK(prt_image_create(&img, 2, 1, 3, &err), "create 2x1");
    double a = 0.25, b = 3.0;
    for (int ch = 0; ch < 3; ch++) {
        img.pixels[ch] = (float)a;
        img.pixels[3 + ch] = (float)b;
    }
    prt_sh_project_latlong(&img, 4, c);
    double y00 = 0.28209479177387814;
    CHECK_NEAR(c[0], 2 * M_PI * (a + b) * y00, 1e-12, "2x1 map: L_00");
    bool finite = true;
    for (int i = 0; i < 48; i++)
        finite = finite && isfinite(c[i]);
    CHECK(finite, "2x1 map: finite coefficients");
    printf("2x1 map: L_00 %.6f, L_1-1 %.6f, L_10 %.6f, L_11 %.6f\n", c[0], c[3], c[6], c[9]);
    prt_image_free(&img);
    return prt_test_end("test_hard_env");
}
