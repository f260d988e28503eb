/* --env-order N: lighting by the order-N SH reconstruction L_N of the map and
 * the glossy lobe truncated to its order-N zonal expansion K_N.
 * 1. Constant environment: L_N = L for N >= 1, so shadowed diffuse results
 *    equal the full-map ones (sphere over plane, analytic a (1 - r^2 h / D^3)).
 * 2. The Phong zonal factors f_l = (s + 1) int_0^1 t^s P_l(t) dt against
 *    quadrature, and the clamped cosine's 1, 2/3, 1/4, 0, -1/24 at s = 1.
 * 3. Unshadowed diffuse under a non-constant map: exactly
 *    rho / pi * sum_lm A_l L_lm Y_lm(n), A_l = pi f_l(s = 1) (Ramamoorthi and
 *    Hanrahan's irradiance formula).
 * 4. Unshadowed glossy: the Monte Carlo estimate of
 *    k_s int_{n.w > 0} L_N(w) K_N(R.w) dw against a deterministic quadrature.
 * 5. Interreflection with the control variate (indirect minus L_N at hits):
 *    the hemispherical bowl of test_ref_interreflect under a constant sky,
 *    a F sum_{k <= B} (a (1 - F))^k with F = 1/2, at order 2.
 * 6. Shadowed glossy, occluded, toward oblique views (what the truth
 *    harness's hit_point_check takes at a glossy hit): a point under a disk
 *    that hides the cone of half-angle alpha about its normal, constant sky
 *    c, so the open directions are a zone about n (cos theta in (0, x),
 *    x = cos alpha) and by Funk-Hecke
 *      k_s c sum_l f_l P_l(n.v) (2l + 1) / 2 int_0^x P_l(t) dt
 *    = k_s c sum_l f_l P_l(n.v) / 2 [P_(l+1) - P_(l-1)]_0^x  (P_(-1) = 0). */
#include "image/envmap.h"
#include "reference/reference_internal.h"
#include "ref_scenes.h"
#include "test.h"

static double legendre(int l, double t)
{
    double p0 = 1, p1 = t;
    if (l == 0)
        return 1;
    for (int k = 2; k <= l; k++) {
        double p2 = ((2 * k - 1) * t * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    return p1;
}

static prt_image test_env(void)
{
    prt_image env;
    prt_image_create(&env, 64, 32, 3, NULL);
    for (int j = 0; j < 32; j++)
        for (int i = 0; i < 64; i++) {
            double d[3];
            prt_latlong_to_dir((i + 0.5) / 64, (j + 0.5) / 32, d);
            float *p = prt_image_pixel(&env, i, j);
            double bright = d[0] * 0.6 + d[1] * 0.7 + d[2] * 0.3 > 0.8 ? 5.0 : 0.0;
            p[0] = (float)(0.5 + 0.4 * d[1] + bright);
            p[1] = (float)(0.4 + 0.2 * d[0] + 0.5 * bright);
            p[2] = (float)(0.3 + 0.3 * d[2] * d[2]);
        }
    return env;
}

static void constant_env(void)
{
    const double a = 0.6, r = 1.0, h = 1.5;
    prt_scene scene = {0};
    uint32_t ms = ref_scene_material(&scene, 0.9, 0, 0, 0);
    uint32_t mp = ref_scene_material(&scene, a, 0, 0, 0);
    double c[3] = {0, h, 0};
    ref_scene_sphere(&scene, c, r, 96, 48, 1, ms);
    ref_scene_floor(&scene, 0, 0, 0, 6, mp);
    prt_image env = ref_constant_env(32, 16, 1.0);
    const int orders[2] = {1, 3};
    for (int o = 0; o < 2; o++) {
        prt_reference *ref = NULL;
        prt_error err;
        prt_reference_params p = {.policy = PRT_POLICY_SHADOWED, .env_order = orders[o]};
        bool ok = prt_reference_create(&ref, &scene, &env, &p, &err);
        CHECK(ok, "create: %s", err.message);
        for (int k = 0; ok && k < 3; k++) {
            double d = k * 0.8, D = sqrt(h * h + d * d);
            double want = a * (1 - r * r * h / (D * D * D));
            prt_reference_point pt = {.p = {d, 0, 0}, .n = {0, 1, 0}, .ng = {0, 1, 0},
                                      .rho_d = {a, a, a}};
            double v[3] = {0, 1, 0}, mean[3], se[3];
            prt_reference_exit_radiance(ref, &pt, v, 20000, k, mean, se);
            char what[64];
            snprintf(what, sizeof what, "constant env, order %d, d = %.1f", orders[o], d);
            /* 5 standard errors + tessellation (1e-3 a) + the projection's
             * quadrature error for bands >= 2 of a constant 32 x 16 map. */
            CHECK_NEAR(mean[0], want, 5 * se[0] + 2e-3 * a, what);
        }
        prt_reference_destroy(&ref);
    }
    prt_image_free(&env);
    ref_scene_free(&scene);
}

static void phong_factors(void)
{
    const double ss[4] = {0, 1, 7.5, 400};
    for (int e = 0; e < 4; e++) {
        double f[10];
        prt_ref_phong_factors(10, ss[e], f);
        for (int l = 0; l < 10; l++) {
            /* Gauss-Legendre, 400 pieces of 5 points on [0, 1]. */
            static const double gx[5] = {-0.9061798459386640, -0.5384693101056831, 0.0,
                                         0.5384693101056831, 0.9061798459386640};
            static const double gw[5] = {0.2369268850561891, 0.4786286704993665,
                                         0.5688888888888889, 0.4786286704993665,
                                         0.2369268850561891};
            double sum = 0;
            for (int k = 0; k < 400; k++)
                for (int q = 0; q < 5; q++) {
                    double t = (k + 0.5 * (gx[q] + 1)) / 400;
                    sum += gw[q] * 0.5 / 400 * pow(t, ss[e]) * legendre(l, t);
                }
            CHECK_NEAR(f[l], (ss[e] + 1) * sum, 1e-9, "Phong zonal factor");
        }
        if (ss[e] == 1) {
            CHECK_NEAR(f[1], 2.0 / 3, 1e-15, "clamped cosine f_1");
            CHECK_NEAR(f[2], 0.25, 1e-15, "clamped cosine f_2");
            CHECK_NEAR(f[3], 0, 1e-15, "clamped cosine f_3");
            CHECK_NEAR(f[4], -1.0 / 24, 1e-15, "clamped cosine f_4");
        }
    }
}

static void nonconstant(void)
{
    prt_image env = test_env();
    prt_scene scene = {0};
    const int order = 4;
    prt_reference *ref = NULL;
    prt_error err;
    prt_reference_params p = {.env_order = order};
    bool ok = prt_reference_create(&ref, &scene, &env, &p, &err);
    CHECK(ok, "create: %s", err.message);
    if (!ok)
        return;
    double n[3] = {0.48, 0.6, 0.64}, v[3] = {0, 0.6, 0.8};
    /* 3. Diffuse: rho / pi sum A_l L_lm Y_lm(n). */
    double fcos[PRT_SH_MAX_ORDER], y[PRT_SH_MAX_COEFFS], want[3] = {0, 0, 0};
    prt_ref_phong_factors(order, 1, fcos);
    prt_sh_eval_d(order, n, y);
    for (int l = 0; l < order; l++)
        for (int m = -l; m <= l; m++)
            for (int c = 0; c < 3; c++)
                want[c] += 0.7 / M_PI * M_PI * fcos[l] * ref->sh[3 * prt_sh_index(l, m) + c] *
                           y[prt_sh_index(l, m)];
    prt_reference_point pt = {.n = {n[0], n[1], n[2]}, .ng = {n[0], n[1], n[2]},
                              .rho_d = {0.7, 0.7, 0.7}};
    double mean[3], se[3];
    prt_reference_exit_radiance(ref, &pt, v, 40000, 1, mean, se);
    for (int c = 0; c < 3; c++)
        CHECK_NEAR(mean[c], want[c], 5 * se[c] + 1e-9, "order-4 diffuse, irradiance formula");

    /* 4. Glossy, s = 12: quadrature of L_N [n.w > 0] K_N(R.w) on a fine grid. */
    const double s = 12;
    double f[PRT_SH_MAX_ORDER];
    prt_ref_phong_factors(order, s, f);
    double nv = n[0] * v[0] + n[1] * v[1] + n[2] * v[2], r[3];
    for (int i = 0; i < 3; i++)
        r[i] = 2 * nv * n[i] - v[i];
    double quad[3] = {0, 0, 0};
    const int gw = 720, gh = 360;
    for (int j = 0; j < gh; j++)
        for (int i = 0; i < gw; i++) {
            double w[3], l[3];
            prt_latlong_to_dir((i + 0.5) / gw, (j + 0.5) / gh, w);
            double cn = n[0] * w[0] + n[1] * w[1] + n[2] * w[2];
            if (cn <= 0)
                continue;
            double t = r[0] * w[0] + r[1] * w[1] + r[2] * w[2], k = 0;
            for (int b = 0; b < order; b++)
                k += f[b] * (2 * b + 1) / (4 * M_PI) * legendre(b, t);
            prt_reference_env_radiance(ref, w, l);
            double dw = prt_latlong_pixel_solid_angle(j, gw, gh);
            for (int c = 0; c < 3; c++)
                quad[c] += l[c] * k * dw;
        }
    prt_reference_point gp = {.n = {n[0], n[1], n[2]}, .ng = {n[0], n[1], n[2]},
                              .k_s = {1, 1, 1}, .phong_s = s};
    prt_reference_exit_radiance(ref, &gp, v, 40000, 2, mean, se);
    /* 5 standard errors + the grid's error (the mask's edge at 720 x 360). */
    for (int c = 0; c < 3; c++)
        CHECK_NEAR(mean[c], quad[c], 5 * se[c] + 2e-3 * fabs(quad[c]), "order-4 glossy vs quadrature");
    prt_reference_destroy(&ref);
    prt_image_free(&env);
}

static void bowl(void)
{
    const double a = 0.8;
    const int bounces = 2;
    prt_scene scene = {0};
    uint32_t m = ref_scene_material(&scene, a, 0, 0, 0);
    double c[3] = {0, 0, 0};
    ref_scene_sphere_part(&scene, c, 1.0, 64, 16, M_PI / 2, M_PI, 1, 0, m);
    prt_image env = ref_constant_env(16, 8, 1.0);
    prt_reference *ref = NULL;
    prt_error err;
    prt_reference_params p = {.policy = PRT_POLICY_INTERREFLECTED, .bounces = bounces,
                              .env_order = 2};
    bool ok = prt_reference_create(&ref, &scene, &env, &p, &err);
    CHECK(ok, "create: %s", err.message);
    double want = a * 0.5 * (1 + a * 0.5 + a * a * 0.25);
    for (uint32_t t = 5; ok && t < scene.triangle_count; t += 401) {
        prt_reference_point pt = {.rho_d = {a, a, a}};
        const uint32_t *tri = scene.indices + 3 * t;
        for (int i = 0; i < 3; i++) {
            pt.p[i] = (scene.positions[3 * tri[0] + i] + scene.positions[3 * tri[1] + i] +
                       scene.positions[3 * tri[2] + i]) / 3.0;
            pt.n[i] = pt.ng[i] = scene.normals[3 * tri[0] + i];
        }
        double mean[3], se[3];
        prt_reference_exit_radiance(ref, &pt, pt.n, 20000, t, mean, se);
        /* 5 standard errors + faceting (as in test_ref_interreflect) + the
         * order-2 projection of a constant 16 x 8 map (band 1 vanishes). */
        CHECK_NEAR(mean[0], want, 5 * se[0] + 3e-3, "env-order bowl");
    }
    prt_reference_destroy(&ref);
    prt_image_free(&env);
    ref_scene_free(&scene);
}

static void occluded_glossy(void)
{
    const double ks = 0.4, height = 0.5, radius = 0.6, x = height / sqrt(height * height + radius * radius);
    prt_scene scene = {0};
    uint32_t m = ref_scene_material(&scene, 0, ks, 4, 0);
    /* The disk: a fan of 512 triangles facing down (its circumference's
     * polygon hides a solid angle 1 - 2.5e-5 of the disk's). */
    const int fan = 512;
    const double down[3] = {0, -1, 0};
    uint32_t centre = ref_scene_vertex(&scene, (double[3]){0, height, 0}, down, m);
    for (int i = 0; i < fan; i++) {
        double a = 2 * M_PI * i / fan;
        ref_scene_vertex(&scene, (double[3]){radius * cos(a), height, radius * sin(a)}, down, m);
    }
    for (int i = 0; i < fan; i++)
        ref_scene_triangle(&scene, centre, centre + 1 + (uint32_t)((i + 1) % fan), centre + 1 + (uint32_t)i);
    prt_image env = ref_constant_env(64, 32, 1.0);
    const int orders[2] = {3, 5};
    const double phong_s[2] = {4, 30}, nv[3] = {1, 0.5, 0.15};
    for (int o = 0; o < 2; o++) {
        prt_reference *ref = NULL;
        prt_error err;
        prt_reference_params p = {.policy = PRT_POLICY_SHADOWED, .env_order = orders[o]};
        bool ok = prt_reference_create(&ref, &scene, &env, &p, &err);
        CHECK(ok, "create: %s", err.message);
        for (int e = 0; ok && e < 2; e++)
            for (int k = 0; k < 3; k++) {
                double f[PRT_SH_MAX_ORDER], want = 0, open = 0; /* open: without the disk (x = 1) */
                prt_ref_phong_factors(orders[o], phong_s[e], f);
                for (int l = 0; l < orders[o]; l++) {
                    const double at0 = legendre(l + 1, 0) - (l > 0 ? legendre(l - 1, 0) : 0);
                    want += ks * f[l] * legendre(l, nv[k]) / 2 *
                            (legendre(l + 1, x) - (l > 0 ? legendre(l - 1, x) : 0) - at0);
                    open += ks * f[l] * legendre(l, nv[k]) / 2 * (1 - (l > 0 ? 1 : 0) - at0);
                }
                prt_reference_point pt = {.n = {0, 1, 0}, .ng = {0, 1, 0}, .k_s = {ks, ks, ks},
                                          .phong_s = phong_s[e]};
                double v[3] = {sqrt(1 - nv[k] * nv[k]), nv[k], 0}, mean[3], se[3];
                prt_reference_exit_radiance(ref, &pt, v, 200000, 60 + 3 * e + k, mean, se);
                char what[96];
                snprintf(what, sizeof what, "occluded glossy, order %d, s %.0f, n.v %.2f", orders[o], phong_s[e],
                         nv[k]);
                /* 5 standard errors + the projection's quadrature error of a
                 * constant 64 x 32 map and the fan's polygon (both < 1e-3). */
                for (int c = 0; c < 3; c++)
                    CHECK_NEAR(mean[c], want, 5 * se[c] + 2e-3 * fabs(want), what);
                /* The case has power: toward the normal (the lobe inside
                 * the hidden cone) the estimate tells the disk from none. */
                if (k == 0)
                    CHECK(open - mean[0] > 10 * se[0] && open - want > 0.2 * open,
                          "%s: the disk hides too little (%.4f open, %.4f)", what, open, want);
            }
        prt_reference_destroy(&ref);
    }
    prt_image_free(&env);
    ref_scene_free(&scene);
}

int main(void)
{
    occluded_glossy();
    constant_env();
    bowl();
    phong_factors();
    nonconstant();
    return prt_test_end("ref_env_order");
}
