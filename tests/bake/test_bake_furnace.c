/* White-furnace cases under a constant environment of radiance 1
 * (L_00 = 2 sqrt(pi), others 0), exit radiance rho_d sum T_i L_i:
 *  - convex sphere: exactly rho_d for every policy (nothing is hit);
 *  - closed sphere seen from inside: 0 (no light enters, no leaks);
 *  - open "integrating" sphere seen from inside, a hole of fractional area f:
 *    from any point on a sphere the cosine-weighted form factor to a region is
 *    its fraction of the area, so the direct light is a f and each bounce
 *    multiplies by a (1 - f): exit(B) = a f sum_{k=0..B} (a (1 - f))^k,
 *    which tends to 1 for a = 1. */
#include "test.h"
#include "test_meshes.h"

static bool bake(prt_scene *s, uint32_t policies, int bounces, int samples, prt_transfer *out)
{
    prt_bake_params p = {.policies = policies, .bounces = bounces, .order = 3, .samples = samples,
                         .threads = 2, .seed = 11};
    prt_error err;
    bool ok = prt_bake(s, &p, out, NULL, &err);
    CHECK(ok, "bake: %s", err.message);
    return ok;
}

/* Mean and largest deviation from `want` of the exit radiance over all vertices. */
static void exit_stats(const prt_scene *s, const prt_transfer *t, double want, double *mean, double *maxdev)
{
    *mean = 0;
    *maxdev = 0;
    for (uint32_t v = 0; v < s->vertex_count; v++)
        for (int c = 0; c < 3; c++) {
            double e = tm_furnace_exit(s, t, v, c);
            *mean += e / (3.0 * s->vertex_count);
            *maxdev = fmax(*maxdev, fabs(e - want));
        }
}

int main(void)
{
    const uint32_t all = PRT_BAKE_ALL_POLICIES;
    prt_transfer t[3];
    double mean, dev;

    /* Convex sphere, albedo 0.6: exact (cosine-weighted samples give Y_00 exactly). */
    prt_scene s;
    tm_begin(&s, 1);
    tm_material(&s, 0, 0.6f, 0, 0);
    double c0[3] = {0, 0, 0};
    tm_sphere(&s, c0, 1.0, 0, 16, 32, 0, 0);
    tm_bounds(&s);
    if (bake(&s, all, 3, 64, t)) {
        for (int k = 0; k < 3; k++) {
            exit_stats(&s, &t[k], 0.6, &mean, &dev);
            CHECK(dev < 1e-5, "convex sphere, policy %d: exit = albedo (max dev %g)", k, dev);
            prt_transfer_free(&t[k]);
        }
    }
    tm_free(&s);

    /* Closed sphere from inside: dark for shadowed and interreflected. */
    tm_begin(&s, 1);
    tm_sphere(&s, c0, 1.0, 1, 16, 32, 0, 0);
    tm_bounds(&s);
    if (bake(&s, PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED) | PRT_BAKE_POLICY_BIT(PRT_POLICY_INTERREFLECTED),
             4, 128, t)) {
        for (int k = 0; k < 2; k++) {
            exit_stats(&s, &t[k], 0, &mean, &dev);
            CHECK(dev == 0, "closed sphere inside, policy %d: no light leaks in (max %g)", k, dev);
            prt_transfer_free(&t[k]);
        }
    }
    tm_free(&s);

    /* Integrating sphere: hole of half-angle 60 degrees about +y, f = (1 - cos 60) / 2. */
    const double f = 0.25;
    const float albedos[2] = {0.5f, 1.0f};
    for (int ai = 0; ai < 2; ai++) {
        double a = albedos[ai];
        tm_begin(&s, 1);
        tm_material(&s, 0, albedos[ai], 0, 0);
        tm_sphere(&s, c0, 1.0, 1, 24, 48, 60, 0);
        tm_bounds(&s);
        const int bounce_list[4] = {1, 2, 4, ai ? 40 : 12};
        double prev_mean = 0;
        for (int bi = 0; bi < 4; bi++) {
            int B = bounce_list[bi];
            double want = 0, term = a * f;
            for (int k = 0; k <= B; k++, term *= a * (1 - f))
                want += term;
            if (!bake(&s, PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED) | PRT_BAKE_POLICY_BIT(PRT_POLICY_INTERREFLECTED),
                      B, 128, t))
                break;
            if (bi == 0) {
                exit_stats(&s, &t[0], a * f, &mean, &dev);
                printf("a=%.2f shadowed: mean %.5f want %.5f (max dev %.4f)\n", a, mean, a * f, dev);
                /* Faceting (48 segments) and rim vertices: 1% of the direct light on
                 * the mean; at the worst vertex the hole's edge against 128 samples
                 * (5 samples of 128 seen: 20%). */
                CHECK_NEAR(mean, a * f, 0.01 * a * f, "integrating sphere direct light, mean");
                CHECK(dev < 0.2 * a * f, "integrating sphere direct light, worst vertex %g", dev);
            }
            exit_stats(&s, &t[1], want, &mean, &dev);
            printf("a=%.2f B=%d: mean %.5f want %.5f (max dev %.4f)\n", a, B, mean, want, dev);
            /* The bounces add the same relative faceting error again: 1.5% of the
             * value on the mean, 10% at the worst vertex. */
            CHECK_NEAR(mean, want, 0.015 * want, "integrating sphere, interreflected mean");
            CHECK(dev < 0.1 * want, "integrating sphere, interreflected worst vertex %g", dev);
            CHECK(mean > prev_mean, "each bounce adds light");
            prev_mean = mean;
            prt_transfer_free(&t[0]);
            prt_transfer_free(&t[1]);
        }
        tm_free(&s);
    }

    /* Albedo 0.99, 50 bounces: finite and converging geometrically (the
     * increments shrink by about a (1 - f) = 0.7425 per bounce). */
    tm_begin(&s, 1);
    tm_material(&s, 0, 0.99f, 0, 0);
    tm_sphere(&s, c0, 1.0, 1, 24, 48, 60, 0);
    tm_bounds(&s);
    double e[3];
    const int bl[3] = {5, 10, 50};
    for (int k = 0; k < 3; k++) {
        if (!bake(&s, PRT_BAKE_POLICY_BIT(PRT_POLICY_INTERREFLECTED), bl[k], 64, t))
            break;
        exit_stats(&s, &t[0], 0, &e[k], &dev);
        CHECK(isfinite(e[k]) && e[k] < 1, "albedo 0.99, %d bounces: finite, below 1 (%g)", bl[k], e[k]);
        prt_transfer_free(&t[0]);
    }
    double limit = 0.99 * f / (1 - 0.99 * (1 - f));
    printf("albedo 0.99: B=5 %.6f B=10 %.6f B=50 %.6f limit %.6f\n", e[0], e[1], e[2], limit);
    CHECK(e[1] > e[0] && e[2] > e[1], "increasing in B");
    /* 5 more bounces after B = 5 add more than 40 more after B = 10. */
    CHECK((e[2] - e[1]) < (e[1] - e[0]), "increments shrink");
    CHECK_NEAR(e[2], limit, 0.02 * limit, "converges to a f / (1 - a (1 - f))");
    tm_free(&s);
    return prt_test_end("test_bake_furnace");
}
