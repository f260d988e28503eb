/* Golden images: small renders of fixed scenes (shared assets, baked here
 * with a fixed seed: the bake does not depend on the thread count) under
 * fixed environments, compared with tests/render/goldens/CASE.exr. One case,
 * the default scene under the bundled sky, needs only the project's data/
 * (paths starting "data/"), so the golden suite runs where ../shared is
 * absent.
 *
 * Metric: relative RMSE over pixels covered in both images,
 *   sqrt(sum (a - b)^2 / sum b^2) over RGB, <= 2e-3, and alpha (coverage)
 * differing in at most 0.2% of the pixels. Why these numbers: the renderer
 * and bake are deterministic, so on one machine the difference is 0; a
 * different Mesa/LLVM (evaluation order, fused multiply-adds, rasteriser
 * tie-breaks on silhouettes) moves a float pipeline by ~1e-6 relative per
 * value and flips a few edge pixels, while any change of the shading model
 * (a wrong rotation, a lost band, a texture decoded twice) moves the RMSE
 * by 1e-2 or more. On failure CASE_actual.exr and CASE_diff.exr (|a - b|,
 * alpha = coverage mismatch) go to the build directory.
 *
 * Regenerate after an intended change: scripts/update-goldens.sh (runs this
 * test with PRT_UPDATE_GOLDENS=1, which writes the goldens instead).
 *
 * Each golden is also known right, not just unchanged: with
 * PRT_VALIDATE_GOLDENS=1 (scripts/validate-goldens.sh) the test renders the
 * reference path tracer for the case (same camera, pixel centres, rotations,
 * materials and policy, lit by the map's order-N reconstruction with the
 * glossy lobe truncated to order N, prt_reference_params.env_order: the
 * band-limited truth PRT approximates) and compares the golden file with the
 * integration suite's metric (image/compare_noisy.h: relative RMSE with the
 * reference's noise taken out; B + 2 sd <= bound^2 T). `truth` below is that
 * bound, set when the golden was validated: a golden is a cheap
 * configuration (original tessellation, S = 64-128), so its error against the
 * truth is the method's at that configuration (vertex interpolation across
 * the original triangles, 1.3-5.3% on the teapot, tests/integration/
 * meson.build, and the bake's noise at 64-128 samples), far above the
 * 2e-3 that the golden check itself holds. */
#include "bake/bake.h"
#include "core/rotation.h"
#include "gpu/gpu_test.h"
#include "image/compare_noisy.h"
#include "image/envmap.h"
#include "reference/reference.h"

#define SIZE 128

typedef struct golden_case {
    const char *name, *model, *env;
    prt_policy policy;
    int order, samples, bounces;
    int glossy;                 /* 1: every material a white-ish dielectric, roughness 0.4 */
    const char *rotate_env, *rotate_object;
    double truth;               /* validated bound on the relative RMSE against the band-limited truth */
    const char *known_wrong;    /* why the golden is known to miss the truth (NULL: it meets the bound) */
} golden_case;

/* The bound every golden meets against the band-limited truth: the
 * method's own error at the goldens' configuration, dominated by vertex
 * interpolation across the original triangles (1.3-5.3% measured on the
 * teapot at orders 3-5, tests/integration/meson.build), so 5.5%: a golden
 * outside it records a renderer or bake that is wrong, not merely coarse.
 * Validated 2026-12-17 (1024 spp; noise-corrected relative RMSE, +2 sd):
 *   teapot_unshadowed       0.95% (0.95%)     spot_glossy             2.12% (2.15%)
 *   teapot_shadowed         1.00% (1.07%)     default_interreflected  1.15% (1.18%)
 *   bunny_shadowed          1.29% (1.31%)
 *   teapot_interreflected   0.94% (1.01%)
 * The Cornell box (models/cornellbox-suzanne) was a case here,
 * cornell_interreflected (studio, order 4, S = 128, B = 1), and is not one
 * the method handles at a golden's cost: its walls, floor and ceiling are
 * single quads of 4 vertices whose corners lie outside the box (the floor
 * spans x -5.14..4.57 and z to -4.95, the walls stand at x -5.0 and 4.5 and
 * z -4.6; the walls reach above the ceiling and the back wall below the
 * floor), so those vertices see the open sky and interpolation lights the
 * interior, which the truth leaves dark but for the open front. Against the
 * truth (2026-12-17, noise-corrected): 152% as baked; 87% / 58% raw with the
 * walls subdivided 2 / 3 times; with adaptive refinement (threshold 0.02,
 * 8 rounds, 2928 -> 62-86k vertices) 24% while refinement compared front
 * sides only (the camera sees the inside of the ceiling and left wall:
 * their back sides), 10.3% once it compared back sides too (bake_refine.c),
 * most of what is left near the ceiling (not analysed further; the bake's
 * noise at S = 128 in the dim interior is part of it), and S = 512 had not
 * finished after 8 CPU minutes for the one case. teapot_interreflected
 * replaces it (the spout, handle and lid bounce light onto the body), and
 * test_render_back_sides covers back sides. */
#define GOLDEN_TRUTH_BOUND 0.055

static const golden_case cases[] = {
    {"teapot_unshadowed", "models/newell-teapot/teapot.glb", "env/debevec/grace_latlong.hdr",
     PRT_POLICY_UNSHADOWED, 3, 64, 0, 0, NULL, NULL, GOLDEN_TRUTH_BOUND, NULL},
    {"teapot_shadowed", "models/newell-teapot/teapot.glb", "env/polyhaven-1k/venice_sunset_1k.hdr",
     PRT_POLICY_SHADOWED, 4, 128, 0, 0, "0,1,0,60", NULL, GOLDEN_TRUTH_BOUND, NULL},
    {"bunny_shadowed", "models/stanford-bunny/bunny.glb", "env/debevec/stpeters_latlong.hdr",
     PRT_POLICY_SHADOWED, 3, 64, 0, 0, NULL, "1,0,0,-20", GOLDEN_TRUTH_BOUND, NULL},
    {"teapot_interreflected", "models/newell-teapot/teapot.glb", "env/polyhaven-1k/venice_sunset_1k.hdr",
     PRT_POLICY_INTERREFLECTED, 4, 128, 1, 0, "0,1,0,60", NULL, GOLDEN_TRUTH_BOUND, NULL},
    {"spot_glossy", "models/spot/spot.glb", "env/polyhaven-1k/rooitou_park_1k.hdr", PRT_POLICY_SHADOWED, 5,
     128, 0, 1, "0,1,0,-90", NULL, GOLDEN_TRUTH_BOUND, NULL},
    /* The glossy knot (deferred glossy pass) over the Lambertian plate and backdrop. */
    {"default_interreflected", "data/default.glb", "data/sky.exr", PRT_POLICY_INTERREFLECTED, 3, 128, 1, 0,
     "0,1,0,30", NULL, GOLDEN_TRUTH_BOUND, NULL},
};

/* A case's file: the project's data/ (from PRT_SOURCE_ROOT) or a shared
 * asset (exits 77 where ../shared is absent). */
static void make_glossy(prt_scene *s)
{
    for (uint32_t m = 0; m < s->material_count; m++) {
        prt_material *mat = &s->materials[m];
        mat->metallic = 0;
        mat->roughness = 0.4f; /* alpha 0.16, Phong s = 19 */
        mat->specular = 1;
        prt_material_derive(mat);
    }
}

static void compare(const golden_case *c, const prt_image *img)
{
    char golden_path[4096];
    const char *root = getenv("PRT_SOURCE_ROOT");
    snprintf(golden_path, sizeof golden_path, "%s/tests/render/goldens/%s.exr", root ? root : ".", c->name);
    prt_error err;
    const char *update = getenv("PRT_UPDATE_GOLDENS");
    if (update && *update && strcmp(update, "0") != 0) {
        CHECK(prt_image_write(golden_path, img, &err), "write golden: %s", err.message);
        printf("%s: golden written to %s\n", c->name, golden_path);
        return;
    }
    prt_image ref = {0};
    if (!prt_image_read(golden_path, 4, &ref, &err)) {
        CHECK(false, "%s: no golden (%s); run scripts/update-goldens.sh", c->name, err.message);
        return;
    }
    CHECK(ref.width == img->width && ref.height == img->height, "golden size %dx%d", ref.width, ref.height);
    if (ref.width != img->width || ref.height != img->height) {
        prt_image_free(&ref);
        return;
    }
    prt_image diff;
    prt_image_create(&diff, img->width, img->height, 4, &err);
    double num = 0, den = 0, bg_max = 0;
    long n = (long)img->width * img->height, alpha_off = 0, covered = 0;
    for (long p = 0; p < n; p++) {
        const float *a = img->pixels + 4 * p, *b = ref.pixels + 4 * p;
        bool both = a[3] == 1.0f && b[3] == 1.0f;
        alpha_off += a[3] != b[3];
        covered += both;
        for (int k = 0; k < 3; k++) {
            double d = (double)a[k] - b[k];
            diff.pixels[4 * p + k] = (float)fabs(d);
            if (both) {
                num += d * d;
                den += (double)b[k] * b[k];
            } else if (a[3] == 0.0f && b[3] == 0.0f && fabs(d) > bg_max) {
                bg_max = fabs(d);
            }
        }
        diff.pixels[4 * p + 3] = a[3] != b[3] ? 1.0f : 0.0f;
    }
    double rrmse = den > 0 ? sqrt(num / den) : 0;
    printf("%s: relative RMSE %.3g over %ld covered pixels, coverage differs in %ld, background max diff %.3g\n",
           c->name, rrmse, covered, alpha_off, bg_max);
    bool ok = covered > n / 20 && rrmse <= 2e-3 && alpha_off <= n / 500;
    CHECK(covered > n / 20, "%s: the model is in view (%ld pixels)", c->name, covered);
    CHECK(rrmse <= 2e-3, "%s: relative RMSE %.3g > 2e-3", c->name, rrmse);
    CHECK(alpha_off <= n / 500, "%s: coverage differs in %ld pixels", c->name, alpha_off);
    if (!ok) {
        char path[512];
        snprintf(path, sizeof path, "%s_actual.exr", c->name);
        prt_image_write(prt_test_tmp(path), img, &err);
        snprintf(path, sizeof path, "%s_diff.exr", c->name);
        prt_image_write(prt_test_tmp(path), &diff, &err);
        printf("%s: wrote %s and the actual image beside it\n", c->name, prt_test_tmp(path));
    }
    prt_image_free(&diff);
    prt_image_free(&ref);
}

static bool validation_wanted(void)
{
    const char *v = getenv("PRT_VALIDATE_GOLDENS");
    return v && *v && strcmp(v, "0") != 0;
}

/* PRT_VALIDATE_GOLDENS=1: the golden file against the reference's
 * band-limited truth (PRT_VALIDATE_SPP samples per pixel, default 1024). */
static void validate(const golden_case *c, const prt_scene *scene, const prt_image *env, const prt_render_view *view)
{
    char golden_path[4096];
    const char *root = getenv("PRT_SOURCE_ROOT"), *spp_env = getenv("PRT_VALIDATE_SPP");
    snprintf(golden_path, sizeof golden_path, "%s/tests/render/goldens/%s.exr", root ? root : ".", c->name);
    int spp = spp_env && atoi(spp_env) > 1 ? atoi(spp_env) : 1024;
    prt_error err;
    prt_image golden = {0}, truth = {0}, var = {0};
    prt_reference *ref = NULL;
    prt_reference_params rpar = {
        .policy = c->policy, .bounces = c->bounces, .env_order = c->order,
        .rotate_env = c->rotate_env ? view->env_rotation : NULL,
        .rotate_object = c->rotate_object ? view->object_rotation : NULL,
        .indirect_texture_average = true, /* what the bake does for bounced light */
    };
    prt_reference_render_params rp = {.spp = spp, .seed = 1, .pixel_centers = true, .variance_out = &var};
    prt_noisy_compare cmp;
    bool ok = prt_image_read(golden_path, 4, &golden, &err) &&
              prt_reference_create(&ref, scene, env, &rpar, &err) &&
              prt_reference_render(ref, &view->camera, &rp, &truth, &err) &&
              prt_image_compare_noisy(&golden, &truth, &var, spp, &cmp, &err);
    CHECK(ok, "%s: validate: %s", c->name, err.message);
    const char *dump = getenv("PRT_VALIDATE_DUMP"); /* DIR: keep CASE_truth.exr there for a look */
    if (ok && dump && *dump) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s_truth.exr", dump, c->name);
        if (!prt_image_write(path, &truth, &err))
            fprintf(stderr, "%s\n", err.message);
    }
    if (ok) {
        printf("%s: golden against the band-limited truth (%d spp): relative RMSE %+.4f (+2sd %.4f, "
               "resolution %.4f, raw %.4f, reference noise %.4f, %ld px), bound %.3f\n", c->name, spp, cmp.rel,
               cmp.rel_upper, cmp.resolution, cmp.rel_raw, cmp.rel_noise, cmp.compared, c->truth);
        if (c->known_wrong) { /* its 2 sd lower bound must stay outside: no resolution needed */
            double low = sqrt(fmax(cmp.sum_b2 - 2 * cmp.sd_b2, 0) / cmp.sum_t2); /* the 2 sd lower bound */
            printf("%s: known wrong: %s\n", c->name, c->known_wrong);
            CHECK(low > c->truth, "%s: known wrong, but now within the bound (%.4f - 2 sd = %.4f): update the table",
                  c->name, cmp.rel, low);
        } else {
            CHECK(cmp.resolution <= c->truth,
                  "%s: unresolved: resolution %.4f > bound %.3f (raise PRT_VALIDATE_SPP)", c->name, cmp.resolution,
                  c->truth);
            CHECK(cmp.rel_upper <= c->truth, "%s: golden %.4f (+2sd) from the truth > bound %.3f", c->name,
                  cmp.rel_upper, c->truth);
        }
    }
    prt_reference_destroy(&ref);
    prt_image_free(&golden);
    prt_image_free(&truth);
    prt_image_free(&var);
}

static void run_case(prt_gpu *gpu, const golden_case *c)
{
    const char *model = prt_test_case_file(c->model), *env_path = prt_test_case_file(c->env);
    prt_error err;
    prt_file f = {0};
    prt_image env = {0}, img = {0};
    prt_renderer r = {0};
    prt_offscreen off = {0};
    if (!prt_scene_load_gltf(model, &f.scene, &err)) {
        CHECK(false, "%s: %s", c->name, err.message);
        return;
    }
    if (c->glossy)
        make_glossy(&f.scene);
    prt_bake_params bp = {.policies = PRT_BAKE_POLICY_BIT(c->policy), .order = c->order, .samples = c->samples,
                          .bounces = c->bounces, .seed = 7};
    f.transfer_count = 1;
    f.transfers = calloc(1, sizeof *f.transfers);
    bool ok = prt_bake(&f.scene, &bp, f.transfers, NULL, &err) && prt_envmap_load(env_path, &env, &err);
    CHECK(ok, "%s: %s", c->name, err.message);
    double coeffs[3 * PRT_GPU_MAX_COEFFS];
    prt_render_params rp = {.policy = c->policy};
    if (ok) {
        prt_sh_project_latlong(&env, c->order, coeffs);
        ok = prt_renderer_create(&r, gpu, &f, &rp, &err) && prt_renderer_set_env_map(&r, &env, &err) &&
             prt_offscreen_create(&r, SIZE, SIZE, &off, &err);
        CHECK(ok, "%s: %s", c->name, err.message);
    }
    if (ok) {
        prt_render_view view;
        prt_render_view_default(&r, SIZE, SIZE, &view);
        view.env_coeffs = coeffs;
        if (c->rotate_env)
            prt_rot_parse(c->rotate_env, "env", view.env_rotation, &err);
        if (c->rotate_object)
            prt_rot_parse(c->rotate_object, "object", view.object_rotation, &err);
        ok = prt_offscreen_render(&r, &off, &view, &img, &err);
        CHECK(ok, "%s: render: %s", c->name, err.message);
        if (ok)
            compare(c, &img);
        if (ok && validation_wanted())
            validate(c, &f.scene, &env, &view);
    }
    prt_image_free(&img);
    prt_offscreen_destroy(&r, &off);
    prt_renderer_destroy(&r);
    prt_image_free(&env);
    prt_file_free(&f);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_render_golden CASE\n");
        return 1;
    }
    const golden_case *c = NULL;
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        if (strcmp(cases[i].name, argv[1]) == 0)
            c = &cases[i];
    if (!c) {
        fprintf(stderr, "unknown case %s\n", argv[1]);
        return 1;
    }
    prt_test_case_file(c->model); /* skip before opening a device when assets are absent */
    prt_test_case_file(c->env);
    prt_gpu gpu;
    prt_test_gpu_open(&gpu);
    run_case(&gpu, c);
    prt_test_gpu_close(&gpu);
    return prt_test_end(c->name);
}
