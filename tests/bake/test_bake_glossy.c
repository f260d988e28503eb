/* Glossy matrices M_jk = int Y_j(w) L_in-transfer_k(w) dw:
 *  - convex sphere: shadowed = unshadowed bit for bit, and every entry of
 *    every vertex's M is the hemisphere integral int_{n.w > 0} Y_j Y_k dw
 *    (every_entry below: an exact quadrature, and the bake's actual error
 *    measured over independent seeds);
 *  - glossy plane under a sphere: (M L_const)_00 = Y_00 times the visible
 *    solid angle 2 pi sqrt(1 - r^2 / D^2) (the hidden cap is a cone);
 *  - shadowed M symmetric and positive semi-definite (a sum of V y y^T);
 *  - interreflected, one bounce, sphere albedo (0.2, 0.5, 0.8): the added
 *    light is linear in the sphere's albedo, so blue gains 4x red, green 2.5x;
 *  - the bounce's magnitude in closed form: a glossy integrating sphere
 *    (integrating_sphere below). */
#include "sh/sh_util.h"
#include "test.h"
#include "test_meshes.h"

#define ORDER 4
#define N2 (ORDER * ORDER)

/* int_{n.w > 0} Y_j(w) Y_k(w) dw for every j, k (N2 x N2). Y_j Y_k is a
 * polynomial of degree <= 2 (ORDER - 1) = 6 in w; in the frame of n the
 * azimuthal integral kills the terms with odd powers of sqrt(1 - z^2), and
 * the rest is a polynomial in z: Gauss-Legendre in z (exact to degree
 * 2 x 12 - 1) times the trapezoid rule in phi (exact for harmonics below 24)
 * is exact up to rounding. */
static void hemisphere_gram(const double n[3], double *out)
{
    enum { NZ = 12, NP = 24 };
    double zx[NZ], zw[NZ], t[3], b[3];
    sh_gauss_legendre(NZ, zx, zw);
    for (int i = 0; i < NZ; i++) { /* [-1, 1] to [0, 1] */
        zx[i] = 0.5 * (zx[i] + 1);
        zw[i] *= 0.5;
    }
    double a[3] = {fabs(n[0]) < 0.9 ? 1.0 : 0.0, fabs(n[0]) < 0.9 ? 0.0 : 1.0, 0};
    t[0] = a[1] * n[2] - a[2] * n[1];
    t[1] = a[2] * n[0] - a[0] * n[2];
    t[2] = a[0] * n[1] - a[1] * n[0];
    double tl = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    for (int k = 0; k < 3; k++)
        t[k] /= tl;
    b[0] = n[1] * t[2] - n[2] * t[1];
    b[1] = n[2] * t[0] - n[0] * t[2];
    b[2] = n[0] * t[1] - n[1] * t[0];
    memset(out, 0, sizeof(double) * N2 * N2);
    for (int i = 0; i < NZ; i++)
        for (int q = 0; q < NP; q++) {
            double z = zx[i], r = sqrt(1 - z * z), ph = 2 * M_PI * (q + 0.5) / NP, y[N2], d[3];
            for (int k = 0; k < 3; k++)
                d[k] = r * cos(ph) * t[k] + r * sin(ph) * b[k] + z * n[k];
            prt_sh_eval_d(ORDER, d, y);
            double wgt = zw[i] * 2 * M_PI / NP;
            for (int j = 0; j < N2; j++)
                for (int k = 0; k < N2; k++)
                    out[j * N2 + k] += wgt * y[j] * y[k];
        }
}

/* Every entry of the unshadowed M of a convex sphere's vertices against
 * hemisphere_gram. The tolerance is the bake's actual error, not its iid
 * estimate (glossy_stderr, an upper bound for the stratified samples):
 * SEEDS bakes differ only in their Cranley-Patterson shifts, so each entry's
 * error is an independent zero-mean draw per seed, and its spread over the
 * seeds measures it. With e_s the error of seed s and sd its sample standard
 * deviation, t = mean(e) / (sd / sqrt(SEEDS)) is Student-t with SEEDS - 1
 * degrees of freedom for an unbiased bake: E t^2 = 7 / 5 for 8 seeds. The
 * mean of t^2 over all entries must stay below 2 (a bias of half an entry's
 * standard error of the mean adds 0.25 per entry; a wrong entry far more),
 * entries with no spread (the constant Y_00 Y_00 column) must be exact to
 * float rounding, and the iid estimate must be an upper bound of the
 * actual RMS error, as bake.h says. */
static void every_entry(const prt_scene *s)
{
    enum { SEEDS = 8 };
    const size_t n4 = (size_t)N2 * N2, n = (size_t)s->vertex_count * n4;
    double *exact = malloc(sizeof(double) * n), *sum = calloc(n, sizeof(double)), *sq = calloc(n, sizeof(double));
    CHECK(exact && sum && sq, "out of memory");
    if (!exact || !sum || !sq) {
        free(exact);
        free(sum);
        free(sq);
        return;
    }
    for (uint32_t v = 0; v < s->vertex_count; v++) {
        double nv[3] = {s->normals[3 * v], s->normals[3 * v + 1], s->normals[3 * v + 2]};
        double l = sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
        for (int k = 0; k < 3; k++)
            nv[k] /= l;
        hemisphere_gram(nv, exact + v * n4);
    }
    double iid = 0, single = 0;
    for (int seed = 0; seed < SEEDS; seed++) {
        prt_transfer t;
        prt_error err;
        prt_bake_params p = {.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_UNSHADOWED), .order = ORDER,
                             .samples = 256, .threads = 2, .seed = 100 + (uint32_t)seed};
        bool ok = prt_bake(s, &p, &t, NULL, &err);
        CHECK(ok, "bake: %s", err.message);
        if (!ok)
            break;
        double se = 0;
        for (uint32_t v = 0; v < s->vertex_count; v++) {
            const float *m = t.glossy + (size_t)t.glossy_slot[v] * n4;
            for (size_t i = 0; i < n4; i++) {
                double e = m[i] - exact[v * n4 + i];
                sum[v * n4 + i] += e;
                sq[v * n4 + i] += e * e;
                se += e * e;
            }
        }
        if (seed == 0) {
            single = sqrt(se / n);
            iid = t.glossy_stderr;
        }
        prt_transfer_free(&t);
    }
    double t2 = 0, fixed_worst = 0;
    size_t spread = 0;
    for (size_t i = 0; i < n; i++) {
        double mean = sum[i] / SEEDS, var = (sq[i] - SEEDS * mean * mean) / (SEEDS - 1);
        if (var > 1e-12) {
            t2 += mean * mean / (var / SEEDS);
            spread++;
        } else {
            fixed_worst = fmax(fixed_worst, fabs(mean));
        }
    }
    t2 /= spread ? (double)spread : 1;
    printf("convex sphere, every entry of M against the exact hemisphere integral: mean t^2 %.3f over %zu "
           "entries (1.4 expected, limit 2), entries without spread within %.2g; one bake's RMS error %.3g, "
           "its iid estimate %.3g (%.0fx)\n",
           t2, spread, fixed_worst, single, iid, iid / single);
    CHECK(spread > n / 2 && t2 < 2.0, "M unbiased in every entry: mean t^2 = %.3f", t2);
    CHECK(fixed_worst < 1e-5, "entries without spread exact: %.3g", fixed_worst);
    CHECK(single <= iid, "glossy_stderr bounds the actual error: %.3g > %.3g", single, iid);
    free(exact);
    free(sum);
    free(sq);
}

/* Inside an open sphere (a hole of area fraction f) under a constant sky of
 * radiance 1, every wall point gets the same direct irradiance: from any
 * point on a sphere the cosine-weighted form factor to a region is its
 * fraction of the area, so the DIFFUSE light leaving the wall after B
 * bounces is E_B = rho f sum_(k<B) (rho (1 - f))^k (test_bake_furnace). A
 * glossy vertex on the wall then sees E_B wherever its rays hit the wall,
 * the sky where they leave through the hole, so column 0 of its matrices
 * (the constant light Y_00) obeys, for every row j,
 *   (M_I - M_S)_j0 = E_(B) (M_U - M_S)_j0     (interreflected with B bounces)
 * with no free constant: the magnitude of the bounce, per channel. E is the
 * least-squares slope over every row and glossy vertex. Tolerance: the
 * furnace's faceting bound for bounced light on a 24 x 48 sphere (1.5% of
 * the value, test_bake_furnace) plus 3 standard deviations of the walls' own
 * Monte Carlo noise (binomial escape counts, S cosine samples per wall
 * vertex, averaged over the walls the rays hit: 0.56% here). Measured
 * -0.25% in every channel at B = 1 and 2. */
static void integrating_sphere(void)
{
    const double f = 0.25, rho[3] = {0.2, 0.5, 0.8};
    const int samples = 1024;
    prt_scene s;
    tm_begin(&s, 1);
    tm_material(&s, 0, 0.5f, 0.5f, 0);
    for (int c = 0; c < 3; c++)
        s.materials[0].rho_d[c] = (float)rho[c];
    double c0[3] = {0, 0, 0};
    tm_sphere(&s, c0, 1.0, 1, 24, 48, 60, 0); /* hole of half-angle 60 degrees: f = (1 - cos 60) / 2 */
    tm_bounds(&s);
    for (int bounces = 1; bounces <= 2; bounces++) {
        prt_transfer t[3];
        prt_error err;
        prt_bake_params p = {.policies = PRT_BAKE_ALL_POLICIES, .bounces = bounces, .order = ORDER,
                             .samples = samples, .threads = 2, .seed = 5};
        bool ok = prt_bake(&s, &p, t, NULL, &err);
        CHECK(ok, "bake: %s", err.message);
        if (!ok)
            break;
        size_t n4 = (size_t)N2 * N2;
        double num[3] = {0, 0, 0}, den = 0;
        for (uint32_t v = 0; v < s.vertex_count; v++) {
            int gu = t[0].glossy_slot[v], gs = t[1].glossy_slot[v], gi = t[2].glossy_slot[v];
            if (gu < 0 || gs < 0 || gi < 0)
                continue;
            const float *mu = t[0].glossy + gu * n4, *ms = t[1].glossy + gs * n4, *mi = t[2].glossy + gi * 3 * n4;
            for (int j = 0; j < N2; j++) {
                double hidden = (double)mu[j * N2] - ms[j * N2];
                den += hidden * hidden;
                for (int c = 0; c < 3; c++)
                    num[c] += ((double)mi[c * n4 + j * N2] - ms[j * N2]) * hidden;
            }
        }
        /* Relative sd of one wall vertex's direct light sqrt((1 - f) / (f S)) = 5.4%, of
         * the mean over the walls' vertices 1 / sqrt(count) of it: 3 sd = 0.56%. */
        double noise = 3 * sqrt((1 - f) / (f * samples)) / sqrt((double)s.vertex_count);
        for (int c = 0; c < 3; c++) {
            double want = 0, term = rho[c] * f;
            for (int k = 0; k < bounces; k++, term *= rho[c] * (1 - f))
                want += term;
            double got = den > 0 ? num[c] / den : 0;
            printf("integrating sphere, B = %d, channel %d: bounce light %.5f want %.5f (%+.2f%%, tol %.2f%%)\n",
                   bounces, c, got, want, 100 * (got / want - 1), 100 * (0.015 + noise));
            CHECK_NEAR(got, want, (0.015 + noise) * want, "glossy bounce = the walls' closed-form exit radiance");
        }
        for (int k = 0; k < 3; k++)
            prt_transfer_free(&t[k]);
    }
    tm_free(&s);
}

int main(void)
{
    prt_error err;
    prt_transfer t[3];
    /* Convex sphere, all glossy. */
    prt_scene s;
    tm_begin(&s, 1);
    tm_material(&s, 0, 0.5f, 0.5f, 0);
    double c0[3] = {0, 0, 0};
    tm_sphere(&s, c0, 1.0, 0, 8, 16, 0, 0);
    tm_bounds(&s);
    prt_bake_params p = {.policies = PRT_BAKE_ALL_POLICIES, .bounces = 1, .order = ORDER, .samples = 1024,
                         .threads = 2, .seed = 9};
    CHECK(prt_bake(&s, &p, t, NULL, &err), "bake: %s", err.message);
    size_t n4 = (size_t)N2 * N2;
    CHECK(t[0].glossy_count == s.vertex_count && t[1].glossy_count == s.vertex_count, "every vertex glossy");
    CHECK(memcmp(t[0].glossy, t[1].glossy, sizeof(float) * n4 * s.vertex_count) == 0,
          "convex: shadowed M = unshadowed M bit for bit");
    for (uint32_t g = 0; g < t[2].glossy_count; g++)
        for (int c = 0; c < 3; c++)
            CHECK(memcmp(t[2].glossy + (g * 3 + c) * n4, t[1].glossy + g * n4, sizeof(float) * n4) == 0,
                  "convex: interreflected M = shadowed M in every channel");
    for (int k = 0; k < 3; k++)
        prt_transfer_free(&t[k]);
    every_entry(&s);
    tm_free(&s);
    integrating_sphere();

    /* Glossy plane under a sphere of albedo (0.2, 0.5, 0.8). */
    const double r = 1, h = 2;
    tm_begin(&s, 2);
    tm_material(&s, 0, 0.5f, 0.5f, 0);
    double o[3] = {-6, 0, -6}, u[3] = {0, 0, 12}, w[3] = {12, 0, 0};
    tm_quad(&s, o, u, w, 6, 0);
    double c[3] = {0, h, 0};
    tm_sphere(&s, c, r, 0, 24, 48, 0, 1);
    s.materials[1].rho_d[0] = 0.2f;
    s.materials[1].rho_d[1] = 0.5f;
    s.materials[1].rho_d[2] = 0.8f;
    tm_bounds(&s);
    prt_bake_params p2 = {.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED) |
                                      PRT_BAKE_POLICY_BIT(PRT_POLICY_INTERREFLECTED),
                          .bounces = 1, .order = ORDER, .samples = 2048, .threads = 2, .seed = 1};
    CHECK(prt_bake(&s, &p2, t, NULL, &err), "bake: %s", err.message);
    const double pts[][2] = {{0, 0}, {2, 0}, {-2, 2}, {4, 0}};
    for (int k = 0; k < 4; k++) {
        double q[3] = {pts[k][0], 0, pts[k][1]};
        uint32_t v = tm_nearest(&s, q);
        int g = t[1].glossy_slot[v];
        CHECK(g >= 0 && t[0].glossy_slot[v] == g, "plane vertex glossy");
        const float *ms = t[0].glossy + (size_t)g * n4;
        double D2 = q[0] * q[0] + h * h + q[2] * q[2];
        double want = 0.28209479177387814 * 2 * M_PI * sqrt(1 - r * r / D2);
        double got = ms[0] * 2 * sqrt(M_PI);
        printf("plane (%g, %g): (M L)_00 %.5f want %.5f\n", q[0], q[2], got, want);
        /* 2048 uniform samples: about 0.3% of the hemisphere's solid angle. */
        CHECK_NEAR(got, want, 0.01, "shadowed (M L_const)_00 = Y_00 x visible solid angle");
        /* Symmetric, positive semi-definite. */
        double xmx = 0;
        for (int j = 0; j < N2; j++)
            for (int i = 0; i < N2; i++) {
                CHECK(ms[j * N2 + i] == ms[i * N2 + j], "shadowed M symmetric");
                xmx += sin(1.0 + j) * ms[j * N2 + i] * sin(1.0 + i);
            }
        CHECK(xmx >= -1e-5, "shadowed M positive semi-definite (x M x = %g)", xmx);
        /* Interreflected - shadowed, per channel: linear in the sphere's albedo. */
        const float *mi = t[1].glossy + (size_t)g * 3 * n4;
        double inc[3];
        for (int ch = 0; ch < 3; ch++)
            inc[ch] = mi[ch * n4] - ms[0];
        CHECK(inc[0] > 0, "interreflection adds light");
        CHECK_NEAR(inc[2] / inc[0], 4.0, 1e-3, "glossy bounce linear in albedo (blue / red)");
        CHECK_NEAR(inc[1] / inc[0], 2.5, 1e-3, "glossy bounce linear in albedo (green / red)");
        const float *ti = t[1].diffuse + (size_t)v * 3 * N2, *ts = t[0].diffuse + (size_t)v * N2;
        CHECK_NEAR((ti[2 * N2] - ts[0]) / (ti[0] - ts[0]), 4.0, 1e-3, "diffuse bounce linear in albedo");
    }
    for (int k = 0; k < 2; k++)
        prt_transfer_free(&t[k]);
    tm_free(&s);
    return prt_test_end("test_bake_glossy");
}
