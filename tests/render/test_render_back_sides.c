/* Back sides of double-sided materials, end to end (transfer.h "Back
 * sides"): a thin double-sided sheet (the plane z = 0, 13 x 13 vertices,
 * half-size 1, rho_d 0.8, normals +Z) under a map that lights its two sides
 * differently (warm and bright on +Z, dim and blue on -Z).
 *
 * Parts 1-3 run for every policy that shades diffuse transfer (unshadowed,
 * shadowed, interreflected with one bounce): each bakes and stores back
 * sides of double-sided materials (unshadowed and shadowed did not, and
 * showed back faces the front's light: the Cornell box's ceiling).
 * 1. The bake (order 3) keeps a back side for
 *    every vertex, and the back sides' diffuse exit rho_d T_back.L matches
 *    the reference path tracer at the vertices with normal -Z (env order 3:
 *    the same band-limited light, so only the bake's noise is left), as the
 *    front's does with +Z. Metric: relative RMSE over the vertices, noise
 *    corrected, within the project's 1%, with a 3-sigma bound from the
 *    reference's noise (tests/bake/test_bake_glossy_interreflect.c gives the
 *    derivation); and the two sides differ by far more than that (>= 3x the
 *    limit), or the check would not tell them apart.
 * 2. The .prt file keeps them: written and read back, the same bits.
 * 3. prt render shows them: seen from -Z every covered pixel lies within
 *    the range of the back sides' values over the vertices (interpolation is
 *    a convex combination; 1e-4 relative for float rounding), and from +Z
 *    within the front's; the ranges are disjoint, so showing the front's
 *    transfer on back faces fails.
 * 4. The glossy term of back faces (glossy-interreflected stores back-side
 *    matrices): a hand-built transfer on the same sheet, glossy (k_s 0.5,
 *    Phong 10), no diffuse transfer, front matrices 0 and back matrices I,
 *    under a constant sky c = 1: a back face shows k_s sum f_l L_lm Y_lm(R)
 *    = k_s f_0 L_00 Y_00 = k_s c = 0.5 exactly (f_0 = 1) and a front face 0;
 *    relative 1e-4 for float rounding.
 * 5. The bake's back-side matrices (glossy-interreflected, the sheet made
 *    glossy): alone, the sheet's sides see their own hemispheres, so entry
 *    (Y_00, Y_00) of M is int_H Y_00^2 = 1/2 on both and (Y_10, Y_00) is
 *    int_H Y_10 Y_00 = +-sqrt(3) / 4 (z > 0 in front, z < 0 behind), within
 *    5 of the bake's iid standard-error estimates (an upper estimate,
 *    bake.h). */
#include "../reference/ref_scenes.h"
#include "bake/bake.h"
#include "gpu/gpu_test.h"
#include "image/image.h"
#include "reference/reference.h"

#define ORDER 3
#define N2 (ORDER * ORDER)
#define LIMIT 0.01
#define GRID 12

static void sheet(prt_scene *s)
{
    uint32_t m = ref_scene_material(s, 0.8, 0, 0, 1);
    const double up[3] = {0, 0, 1};
    for (int i = 0; i <= GRID; i++)
        for (int k = 0; k <= GRID; k++) {
            double p[3] = {-1 + 2.0 * i / GRID, -1 + 2.0 * k / GRID, 0};
            ref_scene_vertex(s, p, up, m);
        }
    for (int i = 0; i < GRID; i++)
        for (int k = 0; k < GRID; k++) {
            uint32_t a = i * (GRID + 1) + k, b = a + (GRID + 1), c = b + 1, d = a + 1;
            ref_scene_triangle(s, a, b, c); /* counter-clockwise seen from +Z */
            ref_scene_triangle(s, a, c, d);
        }
}

/* u = 0.5 + atan2(z, x) / (2 pi): the right half of the map is z > 0. */
static prt_image two_sided_sky(void)
{
    prt_image img;
    prt_image_create(&img, 64, 32, 3, NULL);
    for (int j = 0; j < 32; j++)
        for (int i = 0; i < 64; i++) {
            float *px = img.pixels + 3 * ((size_t)j * 64 + i);
            bool front = i >= 32;
            px[0] = front ? 3.0f : 0.2f;
            px[1] = front ? 2.0f : 0.3f;
            px[2] = front ? 1.0f : 0.6f;
        }
    return img;
}

/* rho_d T.L of one row of channels x N2 (interreflected: three channels,
 * otherwise one for all colours). */
static void exit_of(const float *row, int channels, const double *coeffs, double rho, double out[3])
{
    for (int c = 0; c < 3; c++) {
        double d = 0;
        for (int i = 0; i < N2; i++)
            d += row[(channels == 3 ? c : 0) * N2 + i] * coeffs[3 * i + c];
        out[c] = rho * d;
    }
}

static void against_reference(const prt_scene *s, const prt_transfer *t, const prt_image *env, const double *coeffs)
{
    prt_reference *ref = NULL;
    prt_error err;
    prt_reference_params rp = {.policy = t->policy, .bounces = t->bounces, .env_order = ORDER};
    const int ch = t->channels;
    bool ok = prt_reference_create(&ref, s, env, &rp, &err);
    CHECK(ok, "reference: %s", err.message);
    double d2[2] = {0, 0}, se2[2] = {0, 0}, r2[2] = {0, 0}, var4[2] = {0, 0}, sides2 = 0, front2 = 0;
    for (uint32_t b = 0; ok && b < t->back_count; b += 3) {
        uint32_t v = t->back_vertex[b];
        double got[2][3];
        exit_of(t->diffuse + (size_t)v * ch * N2, ch, coeffs, 0.8, got[0]);
        exit_of(t->back_diffuse + (size_t)b * ch * N2, ch, coeffs, 0.8, got[1]);
        for (int side = 0; side < 2; side++) {
            prt_reference_point pt = {.rho_d = {0.8, 0.8, 0.8}};
            for (int i = 0; i < 3; i++) {
                pt.p[i] = s->positions[3 * (size_t)v + i];
                pt.n[i] = pt.ng[i] = (side ? -1 : 1) * s->normals[3 * (size_t)v + i];
            }
            double want[3], se[3], vse2 = 0;
            prt_reference_exit_radiance(ref, &pt, pt.n, 4000, 2 * v + side, want, se);
            for (int c = 0; c < 3; c++) {
                d2[side] += (got[side][c] - want[c]) * (got[side][c] - want[c]);
                se2[side] += se[c] * se[c];
                vse2 += se[c] * se[c];
                r2[side] += want[c] * want[c];
            }
            var4[side] += 2 * vse2 * vse2;
        }
        for (int c = 0; c < 3; c++) {
            sides2 += (got[0][c] - got[1][c]) * (got[0][c] - got[1][c]);
            front2 += got[0][c] * got[0][c];
        }
    }
    for (int side = 0; ok && side < 2; side++) {
        double e2 = (d2[side] - se2[side]) / r2[side], sigma = sqrt(var4[side]) / r2[side];
        printf("%s: %s sides vs reference: relative RMSE %.4f (noise-corrected; 3 sigma bound %.4f)\n",
               prt_policy_name(t->policy), side ? "back" : "front", sqrt(fmax(0.0, e2)), sqrt(fmax(0.0, e2 + 3 * sigma)));
        CHECK(e2 + 3 * sigma <= LIMIT * LIMIT, "%s: %s sides: relative RMSE bound %.4f > %.3f",
              prt_policy_name(t->policy), side ? "back" : "front",
              sqrt(fmax(0.0, e2 + 3 * sigma)), LIMIT);
    }
    CHECK(sqrt(sides2 / front2) >= 3 * LIMIT, "the two sides differ by only %.4f", sqrt(sides2 / front2));
    prt_reference_destroy(&ref);
}

static void file_round_trip(prt_file *f)
{
    const char *path = prt_test_tmp("back_sides.prt");
    prt_error err;
    prt_file back = {0};
    bool ok = prt_file_write(path, f, NULL, &err) && prt_file_read(path, &back, &err);
    CHECK(ok, "round trip: %s", err.message);
    if (ok) {
        const prt_transfer *a = &f->transfers[0], *b = &back.transfers[0];
        CHECK(b->back_count == a->back_count && b->back_glossy_count == 0, "back sides %u of %u", b->back_count,
              a->back_count);
        if (b->back_count == a->back_count)
            CHECK(memcmp(a->back_vertex, b->back_vertex, 4ull * a->back_count) == 0 &&
                      memcmp(a->back_glossy_slot, b->back_glossy_slot, 4ull * a->back_count) == 0 &&
                      memcmp(a->back_diffuse, b->back_diffuse, 4ull * a->back_count * a->channels * N2) == 0,
                  "back sides changed in the file");
    }
    prt_file_free(&back);
    remove(path);
}

/* Renders f's first transfer at 48 x 48 from (0.1, 0.2, z) toward the
 * origin; *back_count and *back_glossy_offset are the renderer's. */
static bool render_from(prt_gpu *gpu, const prt_file *f, const prt_image *env, const double *coeffs, double z,
                        prt_image *img, uint32_t *back_count, uint32_t *back_glossy_offset)
{
    prt_renderer r = {0};
    prt_offscreen off = {0};
    prt_render_params rp = {.policy = f->transfers[0].policy};
    prt_error err;
    bool ok = prt_renderer_create(&r, gpu, f, &rp, &err) && prt_renderer_set_env_map(&r, env, &err) &&
              prt_offscreen_create(&r, 48, 48, &off, &err);
    if (ok) {
        *back_count = r.back_count;
        *back_glossy_offset = r.back_glossy_offset;
        prt_render_view view;
        prt_render_view_default(&r, 48, 48, &view);
        view.env_coeffs = coeffs;
        view.camera.pos[0] = 0.1;
        view.camera.pos[1] = 0.2;
        view.camera.pos[2] = z;
        for (int i = 0; i < 3; i++)
            view.camera.target[i] = 0;
        prt_camera_update(&view.camera);
        ok = prt_offscreen_render(&r, &off, &view, img, &err);
    }
    CHECK(ok, "render: %s", err.message);
    prt_offscreen_destroy(&r, &off);
    prt_renderer_destroy(&r);
    return ok;
}

/* Renders from (0, 0, z) and checks every covered pixel against the range
 * of the side's values over the vertices. */
static void render_side(prt_gpu *gpu, const prt_file *f, const prt_image *env, const double *coeffs, double z,
                        const double lo[3], const double hi[3])
{
    prt_image img = {0};
    uint32_t backs = 0, glossy_offset = 0;
    bool ok = render_from(gpu, f, env, coeffs, z, &img, &backs, &glossy_offset);
    if (ok)
        CHECK(backs == f->transfers[0].back_count, "renderer: %u back sides", backs);
    long covered = 0, outside = 0;
    for (int i = 0; ok && i < img.width * img.height; i++) {
        const float *px = img.pixels + 4 * (size_t)i;
        if (px[3] < 0.999f)
            continue;
        covered++;
        bool in = true;
        for (int c = 0; c < 3; c++)
            in = in && px[c] >= lo[c] * (1 - 1e-4) && px[c] <= hi[c] * (1 + 1e-4);
        if (!in && outside++ < 3)
            fprintf(stderr, "z = %g: pixel %d (%.4f %.4f %.4f) outside [%.4f %.4f %.4f] .. [%.4f %.4f %.4f]\n", z, i,
                    px[0], px[1], px[2], lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
    }
    CHECK(covered > 500 && outside == 0, "seen from z = %g: %ld of %ld covered pixels outside the side's range", z,
          outside, covered);
    prt_image_free(&img);
}

/* Every covered pixel of a render from (0.1, 0.2, z) equals want. */
static void render_glossy_side(prt_gpu *gpu, const prt_file *f, const prt_image *env, double z, double want)
{
    prt_image img = {0};
    double coeffs[3 * N2] = {0};
    for (int c = 0; c < 3; c++)
        coeffs[c] = 1.0 * sqrt(4 * M_PI); /* L_00 of a constant sky of 1 */
    uint32_t backs = 0, glossy_offset = 0;
    bool ok = render_from(gpu, f, env, coeffs, z, &img, &backs, &glossy_offset);
    if (ok)
        CHECK(glossy_offset == f->transfers[0].glossy_count, "back glossy offset %u", glossy_offset);
    long covered = 0, off_by = 0;
    for (int i = 0; ok && i < img.width * img.height; i++) {
        const float *px = img.pixels + 4 * (size_t)i;
        if (px[3] < 0.999f)
            continue;
        covered++;
        for (int c = 0; c < 3; c++)
            if (fabs(px[c] - want) > 1e-4 * 0.5 && off_by++ < 3)
                fprintf(stderr, "glossy, z = %g: pixel %d channel %d: %.6f, want %.6f\n", z, i, c, px[c], want);
    }
    CHECK(covered > 500 && off_by == 0, "glossy, seen from z = %g: %ld values of %ld pixels off", z, off_by,
          covered);
    prt_image_free(&img);
}

static void glossy_back_faces(prt_gpu *gpu)
{
    prt_file f = {0};
    sheet(&f.scene);
    f.scene.materials[0].k_s[0] = f.scene.materials[0].k_s[1] = f.scene.materials[0].k_s[2] = 0.5f;
    f.scene.materials[0].phong_s = 10;
    for (int c = 0; c < 3; c++)
        f.scene.materials[0].rho_d[c] = 0;
    prt_scene_update_bounds(&f.scene);
    const uint32_t V = f.scene.vertex_count;
    prt_transfer t = {.policy = PRT_POLICY_GLOSSY_INTERREFLECTED, .bounces = 1, .order = ORDER, .samples = 1,
                      .channels = 3, .vertex_count = V, .glossy_count = V, .back_count = V, .back_glossy_count = V};
    t.diffuse = calloc((size_t)V * 3 * N2, sizeof(float));
    t.glossy_slot = malloc(sizeof(int32_t) * V);
    t.glossy = calloc((size_t)V * 3 * N2 * N2, sizeof(float));
    t.back_vertex = malloc(sizeof(uint32_t) * V);
    t.back_glossy_slot = malloc(sizeof(int32_t) * V);
    t.back_diffuse = calloc((size_t)V * 3 * N2, sizeof(float));
    t.back_glossy = calloc((size_t)V * 3 * N2 * N2, sizeof(float));
    CHECK(t.diffuse && t.glossy_slot && t.glossy && t.back_vertex && t.back_glossy_slot && t.back_diffuse &&
              t.back_glossy, "out of memory");
    for (uint32_t v = 0; t.back_glossy && v < V; v++) {
        t.glossy_slot[v] = (int32_t)(V - 1 - v); /* slots in another order than vertices */
        t.back_vertex[v] = v;
        t.back_glossy_slot[v] = (int32_t)v;
        for (int c = 0; c < 3; c++)
            for (int j = 0; j < N2; j++)
                t.back_glossy[(((size_t)v * 3 + c) * N2 + j) * N2 + j] = 1.0f;
    }
    f.transfers = &t;
    f.transfer_count = 1;
    prt_image env = ref_constant_env(16, 8, 1.0);
    if (t.back_glossy) {
        render_glossy_side(gpu, &f, &env, 3.0, 0.0);
        render_glossy_side(gpu, &f, &env, -3.0, 0.5);
    }
    f.transfers = NULL;
    f.transfer_count = 0;
    prt_transfer_free(&t);
    prt_file_free(&f);
    prt_image_free(&env);
}

static void baked_back_matrices(void)
{
    prt_scene s = {0};
    sheet(&s);
    s.materials[0].k_s[0] = s.materials[0].k_s[1] = s.materials[0].k_s[2] = 0.2f;
    s.materials[0].phong_s = 20;
    prt_transfer t = {0};
    prt_bake_params bp = {.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_GLOSSY_INTERREFLECTED), .bounces = 1,
                          .order = ORDER, .samples = 1024, .seed = 3};
    prt_error err;
    bool ok = prt_bake(&s, &bp, &t, NULL, &err);
    CHECK(ok, "bake: %s", err.message);
    CHECK(!ok || (t.back_count == s.vertex_count && t.back_glossy_count == s.vertex_count &&
                  t.glossy_count == s.vertex_count),
          "%u back sides, %u with a matrix, %u glossy fronts", t.back_count, t.back_glossy_count, t.glossy_count);
    const double tol = 5 * t.glossy_stderr, want10 = sqrt(3.0) / 4;
    for (uint32_t b = 0; ok && b < t.back_count && t.back_glossy_count == t.back_count; b += 7) {
        const float *mf = t.glossy + (size_t)t.glossy_slot[t.back_vertex[b]] * 3 * N2 * N2;
        const float *mb = t.back_glossy + (size_t)t.back_glossy_slot[b] * 3 * N2 * N2;
        for (int c = 0; c < 3; c++) {
            CHECK_NEAR(mf[c * N2 * N2 + 0], 0.5, tol, "front M_00,00");
            CHECK_NEAR(mb[c * N2 * N2 + 0], 0.5, tol, "back M_00,00");
            CHECK_NEAR(mf[c * N2 * N2 + 2 * N2], want10, tol, "front M_10,00");
            CHECK_NEAR(mb[c * N2 * N2 + 2 * N2], -want10, tol, "back M_10,00");
        }
    }
    prt_transfer_free(&t);
    ref_scene_free(&s);
}

/* Parts 1-3 for one policy. */
static void sides_case(prt_gpu *gpu, prt_file *f, const prt_image *env, const double *coeffs, prt_policy policy)
{
    prt_transfer t = {0};
    prt_bake_params bp = {.policies = PRT_BAKE_POLICY_BIT(policy), .bounces = 1, .order = ORDER, .samples = 1024,
                          .seed = 5};
    prt_error err;
    bool ok = prt_bake(&f->scene, &bp, &t, NULL, &err);
    CHECK(ok, "%s bake: %s", prt_policy_name(policy), err.message);
    CHECK(!ok || t.back_count == f->scene.vertex_count, "%s: %u back sides for %u double-sided vertices",
          prt_policy_name(policy), t.back_count, f->scene.vertex_count);
    if (ok && t.back_count == f->scene.vertex_count) {
        const int ch = t.channels;
        f->transfers = &t;
        f->transfer_count = 1;
        against_reference(&f->scene, &t, env, coeffs);
        file_round_trip(f);
        double lo[2][3], hi[2][3];
        for (int side = 0; side < 2; side++)
            for (int c = 0; c < 3; c++) {
                lo[side][c] = INFINITY;
                hi[side][c] = -INFINITY;
            }
        for (uint32_t b = 0; b < t.back_count; b++) {
            double e[2][3];
            exit_of(t.diffuse + (size_t)t.back_vertex[b] * ch * N2, ch, coeffs, 0.8, e[0]);
            exit_of(t.back_diffuse + (size_t)b * ch * N2, ch, coeffs, 0.8, e[1]);
            for (int side = 0; side < 2; side++)
                for (int c = 0; c < 3; c++) {
                    lo[side][c] = fmin(lo[side][c], e[side][c]);
                    hi[side][c] = fmax(hi[side][c], e[side][c]);
                }
        }
        CHECK(hi[1][0] < lo[0][0], "%s: the sides' ranges overlap: the check could not tell them apart",
              prt_policy_name(policy));
        render_side(gpu, f, env, coeffs, 3.0, lo[0], hi[0]);
        render_side(gpu, f, env, coeffs, -3.0, lo[1], hi[1]);
        f->transfers = NULL;
        f->transfer_count = 0;
    }
    prt_transfer_free(&t);
}

int main(void)
{
    prt_gpu gpu = {0};
    prt_test_gpu_open(&gpu);
    prt_file f = {0};
    sheet(&f.scene);
    prt_scene_update_bounds(&f.scene);
    prt_image env = two_sided_sky();
    double coeffs[3 * N2];
    prt_sh_project_latlong(&env, ORDER, coeffs);
    const prt_policy policies[] = {PRT_POLICY_UNSHADOWED, PRT_POLICY_SHADOWED, PRT_POLICY_INTERREFLECTED};
    for (size_t k = 0; k < sizeof policies / sizeof policies[0]; k++)
        sides_case(&gpu, &f, &env, coeffs, policies[k]);
    prt_file_free(&f);
    prt_image_free(&env);
    glossy_back_faces(&gpu);
    baked_back_matrices();
    prt_test_gpu_close(&gpu);
    return prt_test_end("test_render_back_sides");
}
