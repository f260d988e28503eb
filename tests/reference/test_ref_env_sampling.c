/* Environment importance sampling and MIS.
 * 1. The distribution: sampled directions fall in each texel with
 *    probability lum * solid angle / total, and the returned density equals
 *    prt_env_dist_pdf at the sample.
 * 2. A single bright texel (a "sun") lighting a diffuse point: the exact
 *    radiance is rho / pi * L_sun * int_texel max(n.w, 0) dw (integrated
 *    here by a fine midpoint rule in u and cos(theta), where dw = du dcos);
 *    env-only, lobe-only and MIS estimates agree with it and MIS has a much
 *    smaller error than lobe sampling alone. */
#include "reference/env_sample.h"
#include "image/envmap.h"
#include "ref_scenes.h"
#include "test.h"

static void distribution(void)
{
    prt_image env;
    prt_image_create(&env, 8, 4, 3, NULL);
    for (int j = 0; j < 4; j++)
        for (int i = 0; i < 8; i++) {
            float *p = prt_image_pixel(&env, i, j);
            p[0] = (float)((i * 7 + j * 3) % 5); /* some texels black */
            p[1] = (float)(0.5 * i);
            p[2] = (float)j;
        }
    prt_env_dist d;
    prt_error err;
    CHECK(prt_env_dist_build(&d, &env, &err), "build: %s", err.message);
    int counts[32] = {0};
    const int n = 200000;
    uint64_t x = 12345;
    int bad_pdf = 0;
    for (int k = 0; k < n; k++) {
        double xi[4];
        for (int q = 0; q < 4; q++) {
            x = x * 6364136223846793005ull + 1442695040888963407ull;
            xi[q] = (double)(x >> 11) * 0x1.0p-53;
        }
        double dir[3];
        double pdf = prt_env_dist_sample(&d, xi, dir);
        int i, j;
        prt_env_dist_texel(&d, dir, &i, &j);
        counts[j * 8 + i]++;
        if (fabs(pdf - prt_env_dist_pdf(&d, dir)) > 1e-12 * pdf)
            bad_pdf++;
    }
    /* Each texel's frequency within 5 binomial standard deviations. */
    for (int j = 0; j < 4; j++)
        for (int i = 0; i < 8; i++) {
            double want = d.lum[j * 8 + i] * prt_latlong_pixel_solid_angle(j, 8, 4) / d.total;
            double sd = sqrt(want * (1 - want) / n);
            CHECK_NEAR((double)counts[j * 8 + i] / n, want, 5 * sd + 1e-12, "texel frequency");
        }
    /* Rounding at texel borders may move a handful of samples to a neighbour. */
    CHECK(bad_pdf < 20, "%d samples whose density disagrees with the lookup", bad_pdf);
    prt_env_dist_free(&d);
    prt_image_free(&env);
}

static void sun(void)
{
    const int W = 32, H = 16, si = 21, sj = 4;
    const double lsun = 50, rho = 0.8;
    prt_image env = ref_constant_env(W, H, 0.0);
    for (int c = 0; c < 3; c++)
        prt_image_pixel(&env, si, sj)[c] = (float)lsun;
    double n[3] = {0.3, 0.9, -0.2};
    double nl = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int i = 0; i < 3; i++)
        n[i] /= nl;
    /* Exact: int max(n.w, 0) over the texel, w = (sqrt(1-z^2) cos phi, z, sqrt(1-z^2) sin phi). */
    double exact = 0;
    const int m = 400;
    double z0 = cos(M_PI * sj / H), z1 = cos(M_PI * (sj + 1) / H);
    for (int a = 0; a < m; a++)
        for (int b = 0; b < m; b++) {
            double u = (si + (a + 0.5) / m) / W, z = z0 + (z1 - z0) * (b + 0.5) / m;
            double phi = (u - 0.5) * 2 * M_PI, st = sqrt(1 - z * z);
            double w[3] = {st * cos(phi), z, st * sin(phi)};
            double cs = n[0] * w[0] + n[1] * w[1] + n[2] * w[2];
            exact += cs > 0 ? cs : 0;
        }
    exact *= (2 * M_PI / W) * (z0 - z1) / ((double)m * m);
    exact *= rho / M_PI * lsun;
    CHECK(exact > 0.1, "the sun must be above the horizon (%g)", exact);

    prt_scene scene = {0};
    double se_mode[3];
    const char *names[3] = {"MIS", "env only", "lobe only"};
    for (int mode = 0; mode < 3; mode++) {
        prt_reference *ref = NULL;
        prt_error err;
        prt_reference_params p = {.sampling = (prt_reference_sampling)mode};
        bool ok = prt_reference_create(&ref, &scene, &env, &p, &err);
        CHECK(ok, "create: %s", err.message);
        if (!ok)
            continue;
        prt_reference_point pt = {.n = {n[0], n[1], n[2]}, .ng = {n[0], n[1], n[2]},
                                  .rho_d = {rho, rho, rho}};
        double mean[3], se[3];
        prt_reference_exit_radiance(ref, &pt, n, mode == 2 ? 200000 : 20000, 5, mean, se);
        if (mode == 0) { /* MIS with the control variate: unbiased too */
            prt_reference *cvref = NULL;
            prt_reference_params pc = {.control_variate_order = 4};
            double cm[3], cse[3];
            CHECK(prt_reference_create(&cvref, &scene, &env, &pc, &err), "create: %s", err.message);
            if (cvref)
                prt_reference_exit_radiance(cvref, &pt, n, 20000, 6, cm, cse);
            CHECK(cvref && fabs(cm[0] - exact) <= 5 * cse[0], "control variate: %g +- %g vs %g",
                  cm[0], cse[0], exact);
            prt_reference_destroy(&cvref);
        }
        se_mode[mode] = se[0] / sqrt(mode == 2 ? 10.0 : 1.0); /* per 20000 samples */
        char what[64];
        snprintf(what, sizeof what, "sun irradiance, %s", names[mode]);
        CHECK_NEAR(mean[0], exact, 5 * se[0] + 1e-9 * exact, what);
        printf("%-9s %.6f +- %.6f (exact %.6f)\n", names[mode], mean[0], se[0], exact);
        prt_reference_destroy(&ref);
    }
    /* Low variance: at equal sample counts MIS is at least 10x more precise
     * than lobe sampling alone here (the texel covers 0.6% of the
     * cosine-weighted hemisphere). */
    CHECK(se_mode[0] * 10 < se_mode[2], "MIS error %g vs lobe-only %g", se_mode[0], se_mode[2]);
    /* The sun below the horizon: nothing. */
    {
        prt_reference *ref = NULL;
        prt_error err;
        CHECK(prt_reference_create(&ref, &scene, &env, NULL, &err), "create: %s", err.message);
        prt_reference_point pt = {.n = {-n[0], -n[1], -n[2]}, .ng = {-n[0], -n[1], -n[2]},
                                  .rho_d = {rho, rho, rho}};
        double v[3] = {-n[0], -n[1], -n[2]}, mean[3];
        prt_reference_exit_radiance(ref, &pt, v, 1000, 3, mean, NULL);
        CHECK(mean[0] == 0, "sun behind the surface gives %g", mean[0]);
        prt_reference_destroy(&ref);
    }
    prt_image_free(&env);
}

int main(void)
{
    distribution();
    sun();
    return prt_test_end("ref_env_sampling");
}
