/* Glossy matrices M_jk = int Y_j(w) L_in-transfer_k(w) dw:
 *  - convex sphere: shadowed = unshadowed bit for bit, and M L_const is the
 *    projection of the normal's hemisphere (H_l Y_lm(n), H_l = 2 pi int_0^1 P_l);
 *  - glossy plane under a sphere: (M L_const)_00 = Y_00 times the visible
 *    solid angle 2 pi sqrt(1 - r^2 / D^2) (the hidden cap is a cone);
 *  - shadowed M symmetric and positive semi-definite (a sum of V y y^T);
 *  - interreflected, one bounce, sphere albedo (0.2, 0.5, 0.8): the added
 *    light is linear in the sphere's albedo, so blue gains 4x red, green 2.5x. */
#include "test.h"
#include "test_meshes.h"

#define ORDER 4
#define N2 (ORDER * ORDER)

static double legendre_int01(int l)
{
    double s = 0;
    const int q = 100000;
    for (int k = 0; k < q; k++) {
        double t = (k + 0.5) / q, p0 = 1, p1 = t;
        if (l == 0)
            p1 = 1;
        for (int j = 2; j <= l; j++) {
            double p2 = ((2 * j - 1) * t * p1 - (j - 1) * p0) / j;
            p0 = p1;
            p1 = p2;
        }
        s += p1 / q;
    }
    return s;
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
    double H[ORDER], se = 0;
    for (int l = 0; l < ORDER; l++)
        H[l] = 2 * M_PI * legendre_int01(l);
    for (uint32_t v = 0; v < s.vertex_count; v++) {
        double n[3] = {s.normals[3 * v], s.normals[3 * v + 1], s.normals[3 * v + 2]}, y[N2];
        prt_sh_eval_d(ORDER, n, y);
        const float *m = t[0].glossy + (size_t)t[0].glossy_slot[v] * n4;
        for (int l = 0; l < ORDER; l++)
            for (int mm = -l; mm <= l; mm++) {
                int j = prt_sh_index(l, mm);
                double e = m[j * N2] * 2 * sqrt(M_PI) - H[l] * y[j];
                se += e * e / (s.vertex_count * N2);
            }
    }
    printf("convex sphere: M L_const vs hemisphere projection, rms %.3g (glossy stderr %.3g)\n", sqrt(se),
           t[0].glossy_stderr);
    /* 3 RMS standard errors of an entry, scaled by |L_00| = 2 sqrt(pi). */
    CHECK(sqrt(se) < 3 * 2 * sqrt(M_PI) * t[0].glossy_stderr, "M L_const = hemisphere projection");
    for (int k = 0; k < 3; k++)
        prt_transfer_free(&t[k]);
    tm_free(&s);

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
