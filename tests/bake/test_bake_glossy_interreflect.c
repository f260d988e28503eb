/* Glossy-interreflected transfer against the reference path tracer at the
 * vertices (bake.h "Glossy interreflection", reference.h).
 *
 * Scene: a glossy sphere (rho 0.2, k_s 0.7, Phong 12; radius 0.6 at y = 0.8)
 * over a plate (4 x 4, two 12 x 24 grids of their own vertices: x < 0
 * Lambertian, rho 0.5; x > 0 glossy, rho 0.5, k_s 0.3, Phong 6), under a sky
 * brighter above than below with a warm patch toward +X. So every kind of
 * path the policy adds is here: glossy-to-diffuse (the sphere's lobe
 * lighting the diffuse half: a caustic), glossy-to-glossy (the glossy half
 * seen in the sphere's lobe and back). Order 3, 2 bounces.
 *
 * PRT at a vertex: rho_d T.L + k_s sum_j f_j Y_j(R) (M L)_j toward a view
 * direction v, L the map's order-3 coefficients. The reference with
 * --env-order 3 and the same policy estimates exactly that integral (the
 * lobe truncated to K_3 at every bounce, as the bake applies it), so the two
 * differ by the bake's Monte Carlo noise and the interpolation of the hit
 * points' transfer over the triangles only.
 *
 * Metric: relative RMSE over the checked vertices, noise-corrected (the
 * reference's variance subtracted): the project's 1% target (the issue's
 * "within 1%"). The estimate e^2 = (sum d^2 - sum se^2) / sum ref^2 has a
 * standard deviation from the reference's noise, sigma = sqrt(2 sum_v
 * (sum_c se_vc^2)^2) / sum ref^2 (each d_vc^2 - se_vc^2 has variance
 * 2 se_vc^4; a vertex's channels counted as fully correlated, an upper
 * bound), so the check is e^2 + 3 sigma <= 1%^2: a measurement that cannot
 * resolve the limit fails. The check only means something where the policy
 * changes the answer, so the glossy light it adds (glossy-interreflected
 * minus interreflected, RMS over the plate's vertices, and over its
 * Lambertian half alone) must be at least 3x the limit.
 *
 * Also: without glossy materials the policy equals interreflected bit for
 * bit, and its bake does not depend on the thread count. */
#include "../reference/ref_scenes.h"
#include "bake/bake.h"
#include "sh/sh.h"
#include "test.h"

#define ORDER 3
#define N2 (ORDER * ORDER)
#define BOUNCES 2
#define SAMPLES 2048
#define REF_SAMPLES 24000
#define BITS_SAMPLES 256 /* the bit-for-bit checks need no accuracy */
#define LIMIT 0.01

/* An (nx + 1) x (nz + 1) grid over [x0, x1] x [-2, 2] in the plane y = 0,
 * facing +Y. */
static void plate(prt_scene *s, double x0, double x1, int nx, int nz, uint32_t material)
{
    const uint32_t first = s->vertex_count;
    const double up[3] = {0, 1, 0};
    for (int i = 0; i <= nx; i++)
        for (int k = 0; k <= nz; k++) {
            double p[3] = {x0 + (x1 - x0) * i / nx, 0, -2.0 + 4.0 * k / nz};
            ref_scene_vertex(s, p, up, material);
        }
    for (int i = 0; i < nx; i++)
        for (int k = 0; k < nz; k++) {
            uint32_t a = first + i * (nz + 1) + k, b = a + 1, c = a + (nz + 1) + 1, d = a + (nz + 1);
            ref_scene_triangle(s, a, b, c);
            ref_scene_triangle(s, a, c, d);
        }
}

static void build_scene(prt_scene *s, bool glossy)
{
    uint32_t ms = ref_scene_material(s, 0.2, glossy ? 0.7 : 0, 12, 0);
    uint32_t md = ref_scene_material(s, 0.5, 0, 0, 0);
    uint32_t mg = ref_scene_material(s, 0.5, glossy ? 0.3 : 0, 6, 0);
    double c[3] = {0, 0.8, 0};
    ref_scene_sphere(s, c, 0.6, 32, 16, 1, ms);
    plate(s, -2.0, 0.0, 12, 24, md);
    plate(s, 0.0, 2.0, 12, 24, mg);
}

/* Sky 2 above, 0.2 below, a warm patch around +X. */
static prt_image sky(void)
{
    prt_image img;
    prt_image_create(&img, 64, 32, 3, NULL);
    for (int j = 0; j < 32; j++)
        for (int i = 0; i < 64; i++) {
            float *px = img.pixels + 3 * ((size_t)j * 64 + i);
            double up = j < 16 ? 2.0 : 0.2;
            bool patch = j >= 8 && j < 16 && i >= 28 && i < 36; /* u = 0.5: +X */
            px[0] = (float)(up + (patch ? 6 : 0));
            px[1] = (float)(up + (patch ? 3 : 0));
            px[2] = (float)up;
        }
    return img;
}

/* PRT exit radiance of vertex v of transfer t toward view direction view. */
static void prt_exit(const prt_scene *s, const prt_transfer *t, const double *coeffs, uint32_t v,
                     const double view[3], double out[3])
{
    const prt_material *m = &s->materials[s->vertex_material[v]];
    const float *n = s->normals + 3 * (size_t)v;
    double nv = n[0] * view[0] + n[1] * view[1] + n[2] * view[2];
    double r[3], y[N2], f[ORDER];
    for (int i = 0; i < 3; i++)
        r[i] = 2 * nv * n[i] - view[i];
    prt_sh_eval_d(ORDER, r, y);
    prt_sh_kernel_phong(ORDER, m->phong_s, f);
    for (int c = 0; c < 3; c++) {
        const float *td = t->diffuse + ((size_t)v * t->channels + (t->channels == 3 ? c : 0)) * N2;
        double d = 0;
        for (int i = 0; i < N2; i++)
            d += td[i] * coeffs[3 * i + c];
        out[c] = m->rho_d[c] * d;
        int32_t g = t->glossy_slot[v];
        if (g < 0)
            continue;
        const float *mg = t->glossy + ((size_t)g * t->channels + (t->channels == 3 ? c : 0)) * N2 * N2;
        double gl = 0;
        for (int j = 0; j < N2; j++) {
            int l = (int)sqrt((double)j);
            double cj = 0;
            for (int k = 0; k < N2; k++)
                cj += mg[j * N2 + k] * coeffs[3 * k + c];
            gl += f[l] * y[j] * cj;
        }
        out[c] += m->k_s[c] * gl;
    }
}

static bool bake(const prt_scene *s, uint32_t policies, int threads, int samples, prt_transfer *out)
{
    prt_bake_params p = {.policies = policies, .bounces = BOUNCES, .order = ORDER, .samples = samples,
                         .threads = threads, .seed = 7};
    prt_error err;
    bool ok = prt_bake(s, &p, out, NULL, &err);
    CHECK(ok, "bake: %s", err.message);
    return ok;
}

/* The checked vertices: every 8th of the plate within 1.2 of the sphere's
 * foot, every 12th of the sphere's lower half (what sees the other object).
 * Fewer vertices with more samples each: the bound's sigma falls as
 * 1 / (samples sqrt(vertices)) at a cost of samples x vertices. */
static bool checked(const prt_scene *s, uint32_t v, bool *on_plate)
{
    const float *p = s->positions + 3 * (size_t)v;
    *on_plate = s->vertex_material[v] >= 1;
    if (*on_plate)
        return p[0] * p[0] + p[2] * p[2] < 1.44 && ((v * 7) % 8 == 0);
    return p[1] < 0.8 && (v % 12 == 0);
}

static void against_reference(void)
{
    prt_scene s = {0};
    build_scene(&s, true);
    prt_image env = sky();
    double coeffs[3 * N2];
    prt_sh_project_latlong(&env, ORDER, coeffs);
    const uint32_t both = PRT_BAKE_POLICY_BIT(PRT_POLICY_INTERREFLECTED) |
                          PRT_BAKE_POLICY_BIT(PRT_POLICY_GLOSSY_INTERREFLECTED);
    prt_transfer t[2] = {{0}};
    if (!bake(&s, both, 0, SAMPLES, t)) {
        ref_scene_free(&s);
        prt_image_free(&env);
        return;
    }
    CHECK(t[1].policy == PRT_POLICY_GLOSSY_INTERREFLECTED && t[1].channels == 3 && t[1].bounces == BOUNCES,
          "transfer 1 is glossy-interreflected, 3 channels, %d bounces", BOUNCES);
    prt_reference *ref = NULL;
    prt_error err;
    prt_reference_params rp = {.policy = PRT_POLICY_GLOSSY_INTERREFLECTED, .bounces = BOUNCES, .env_order = ORDER};
    bool ok = prt_reference_create(&ref, &s, &env, &rp, &err);
    CHECK(ok, "reference: %s", err.message);
    double se2 = 0, d2 = 0, r2 = 0, add2 = 0, plate_r2 = 0, var4 = 0, add2_d = 0, diffuse_r2 = 0;
    int count = 0, plate_count = 0;
    const double view_plate[3] = {0.36, 0.9, 0.24};
    for (uint32_t v = 0; ok && v < s.vertex_count; v++) {
        bool on_plate;
        if (!checked(&s, v, &on_plate))
            continue;
        const prt_material *m = &s.materials[s.vertex_material[v]];
        prt_reference_point pt = {.phong_s = m->phong_s};
        const float *n = s.normals + 3 * (size_t)v;
        double view[3];
        for (int i = 0; i < 3; i++) {
            pt.p[i] = s.positions[3 * (size_t)v + i];
            pt.n[i] = pt.ng[i] = n[i];
            pt.rho_d[i] = m->rho_d[i];
            pt.k_s[i] = m->k_s[i];
            view[i] = on_plate ? view_plate[i] : n[i];
        }
        double vl = sqrt(view[0] * view[0] + view[1] * view[1] + view[2] * view[2]);
        for (int i = 0; i < 3; i++)
            view[i] /= vl;
        double want[3], se[3], got[3], old[3];
        prt_reference_exit_radiance(ref, &pt, view, REF_SAMPLES, v, want, se);
        prt_exit(&s, &t[1], coeffs, v, view, got);
        prt_exit(&s, &t[0], coeffs, v, view, old);
        double vse2 = 0;
        for (int c = 0; c < 3; c++) {
            vse2 += se[c] * se[c];
            d2 += (got[c] - want[c]) * (got[c] - want[c]);
            se2 += se[c] * se[c];
            r2 += want[c] * want[c];
            if (on_plate) {
                add2 += (got[c] - old[c]) * (got[c] - old[c]);
                plate_r2 += want[c] * want[c];
            }
            if (on_plate && m->k_s[c] == 0) { /* the Lambertian half: the sphere's caustic */
                add2_d += (got[c] - old[c]) * (got[c] - old[c]);
                diffuse_r2 += want[c] * want[c];
            }
        }
        var4 += 2 * vse2 * vse2;
        count++;
        plate_count += on_plate;
        if (getenv("PRT_TEST_VERBOSE"))
            printf("v %5u %s: PRT %.4f %.4f %.4f  reference %.4f %.4f %.4f (+- %.4f)  interreflected %.4f\n", v,
                   on_plate ? "plate " : "sphere", got[0], got[1], got[2], want[0], want[1], want[2], se[0], old[0]);
    }
    CHECK(count > 40 && plate_count > 15, "%d vertices checked (%d on the plate)", count, plate_count);
    double e2 = (d2 - se2) / r2, sigma = sqrt(var4) / r2, added = sqrt(add2 / plate_r2);
    double caustic = diffuse_r2 > 0 ? sqrt(add2_d / diffuse_r2) : 0;
    double rel = sqrt(fmax(0.0, e2)), bound = sqrt(fmax(0.0, e2 + 3 * sigma));
    printf("glossy-interreflected vs reference: relative RMSE %.4f (noise-corrected; 3 sigma bound %.4f), "
           "reference noise %.4f per vertex, glossy light added on the plate %.4f (on its Lambertian half %.4f; "
           "%d vertices)\n", rel, bound, sqrt(se2 / r2), added, caustic, count);
    CHECK(e2 + 3 * sigma <= LIMIT * LIMIT, "relative RMSE %.4f, with 3 sigma %.4f > %.3f", rel, bound, LIMIT);
    CHECK(added >= 3 * LIMIT, "the policy adds only %.4f on the plate: the check cannot tell it apart", added);
    CHECK(caustic >= 3 * LIMIT, "the policy adds only %.4f on the Lambertian half", caustic);
    prt_reference_destroy(&ref);
    prt_transfer_free(&t[0]);
    prt_transfer_free(&t[1]);
    ref_scene_free(&s);
    prt_image_free(&env);
}

/* No glossy material: the same bits as interreflected. With glossy ones,
 * the same bits on 1 and 2 threads. */
static void bits(void)
{
    prt_scene s = {0};
    build_scene(&s, false);
    const uint32_t both = PRT_BAKE_POLICY_BIT(PRT_POLICY_INTERREFLECTED) |
                          PRT_BAKE_POLICY_BIT(PRT_POLICY_GLOSSY_INTERREFLECTED);
    prt_transfer t[2] = {{0}}, g[1] = {{0}};
    if (bake(&s, both, 2, BITS_SAMPLES, t) &&
        bake(&s, PRT_BAKE_POLICY_BIT(PRT_POLICY_GLOSSY_INTERREFLECTED), 1, BITS_SAMPLES, g)) {
        size_t n = (size_t)s.vertex_count * 3 * N2 * sizeof(float);
        CHECK(t[1].glossy_count == 0 && memcmp(t[0].diffuse, t[1].diffuse, n) == 0,
              "diffuse-only scene: glossy-interreflected differs from interreflected");
        CHECK(memcmp(g[0].diffuse, t[1].diffuse, n) == 0, "diffuse-only scene: alone vs with interreflected");
    }
    for (int k = 0; k < 2; k++)
        prt_transfer_free(&t[k]);
    prt_transfer_free(&g[0]);
    ref_scene_free(&s);

    build_scene(&s, true);
    prt_transfer a[1] = {{0}}, b[1] = {{0}};
    const uint32_t gi = PRT_BAKE_POLICY_BIT(PRT_POLICY_GLOSSY_INTERREFLECTED);
    if (bake(&s, gi, 1, BITS_SAMPLES, a) && bake(&s, gi, 2, BITS_SAMPLES, b)) {
        size_t nd = (size_t)s.vertex_count * 3 * N2 * sizeof(float);
        size_t ng = (size_t)a[0].glossy_count * 3 * N2 * N2 * sizeof(float);
        CHECK(a[0].glossy_count > 0 && b[0].glossy_count == a[0].glossy_count, "glossy vertices");
        CHECK(memcmp(a[0].diffuse, b[0].diffuse, nd) == 0 && memcmp(a[0].glossy, b[0].glossy, ng) == 0,
              "1 and 2 threads give different bits");
        CHECK(a[0].diffuse_stderr > 0 && a[0].glossy_stderr > 0, "error estimate set");
    }
    prt_transfer_free(&a[0]);
    prt_transfer_free(&b[0]);
    ref_scene_free(&s);
}

int main(void)
{
    bits();
    against_reference();
    return prt_test_end("test_bake_glossy_interreflect");
}
