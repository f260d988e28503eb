/* The bake's table-driven SH evaluator and its sample directions. */
#include "bake/bake_internal.h"
#include "sh/sh.h"
#include "test.h"

int main(void)
{
    /* Fast evaluator = prt_sh_eval_d to float rounding: values reach ~3 at
     * order 8, float recurrences lose a few ulps per band: 2e-5 absolute. */
    for (int order = 1; order <= PRT_BAKE_MAX_ORDER; order++) {
        prt_bake_sh t;
        prt_bake_sh_init(&t, order);
        double worst = 0;
        for (int k = 0; k < 2000; k++) {
            double z = 1 - 2 * (k + 0.5) / 2000, ph = k * 2.399963229728653;
            double r = sqrt(1 - z * z);
            double d[3] = {r * cos(ph), r * sin(ph), z};
            if (k == 0) { d[0] = 0; d[1] = 0; d[2] = 1; }
            if (k == 1) { d[0] = 0; d[1] = 0; d[2] = -1; }
            float f[3] = {(float)d[0], (float)d[1], (float)d[2]};
            double ref[PRT_SH_MAX_COEFFS];
            float got[PRT_BAKE_MAX_ORDER * PRT_BAKE_MAX_ORDER];
            prt_sh_eval_d(order, d, ref);
            prt_bake_sh_eval(&t, f, got);
            for (int i = 0; i < order * order; i++)
                worst = fmax(worst, fabs(got[i] - ref[i]));
        }
        CHECK(worst <= 2e-5, "order %d: fast SH differs by %g", order, worst);
    }

    /* Directions: unit, above the tangent plane, and the cosine-weighted set
     * has mean cos 2/3, the uniform one 1/2 (exact for these stratified sets
     * to O(1/S)). */
    prt_bake_samples tab;
    prt_error err;
    CHECK(prt_bake_samples_init(&tab, 1024, &err), "samples");
    float o[3] = {0, 0, 0}, n[3] = {0.48f, -0.6f, 0.64f};
    for (int uniform = 0; uniform <= 1; uniform++) {
        prt_bake_frame f;
        prt_bake_frame_init(&f, o, n, 7, 42, uniform);
        double mean = 0, worst_len = 0, min_cos = 1;
        for (int s = 0; s < 1024; s++) {
            float d[3];
            prt_bake_frame_dir(&f, &tab, s, d);
            double c = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
            mean += c / 1024;
            min_cos = fmin(min_cos, c);
            worst_len = fmax(worst_len, fabs(sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) - 1));
        }
        CHECK(worst_len < 1e-6, "unit directions (%g)", worst_len);
        CHECK(min_cos > 0, "above the tangent plane (%g)", min_cos);
        CHECK_NEAR(mean, uniform ? 0.5 : 2.0 / 3.0, 2e-3, "mean cosine");
    }
    /* Different points get different shifts; the same point the same. */
    float h1[2], h2[2], h3[2];
    prt_bake_hash2(1, 5, h1);
    prt_bake_hash2(1, 5, h2);
    prt_bake_hash2(1, 6, h3);
    CHECK(h1[0] == h2[0] && h1[1] == h2[1], "hash deterministic");
    CHECK(h1[0] != h3[0] && h1[1] != h3[1], "hash differs between points");
    prt_bake_samples_free(&tab);
    return prt_test_end("test_bake_sh");
}
