/* Ground truth: `prt render` (the GPU PRT runtime) against the reference path
 * tracer lit by the same order-N SH reconstruction of the map with the glossy
 * lobe truncated to order N (prt_reference_params.env_order). Under that
 * lighting PRT is exact up to the bake's Monte Carlo noise and vertex
 * interpolation, so the two must agree closely.
 *
 * usage: test_prt_truth MODEL[@L][:FIT...] ORDER SPP LIMIT_UNSHADOWED LIMIT_SHADOWED
 *        LIMIT_VERTEX ENV... (MODEL relative to the shared assets, or "default"
 * for the bundled scene with its glossy knot; @L bakes it subdivided L times,
 * prt bake --subdivide L; :least-squares, :adaptive=T, :depth=D, :smoothness=W
 * bake it as prt bake --fit least-squares, --adaptive T, --max-depth D,
 * --smoothness W do, bake/bake_fit.h; limits are relative RMSE, their
 * measured reasons in meson.build; PRT_TRUTH_SAMPLES=S overrides the bake's
 * 4096 samples, PRT_TRUTH_DUMP=DIR keeps the images, PRT_TRUTH_SIZE=W renders
 * W x W instead of 96 x 96, PRT_TRUTH_COMPRESS=K,P renders the bake's glossy
 * matrices compressed by clustered PCA, K clusters of P basis vectors: the
 * same limits then bound the whole error of the compressed runtime,
 * PRT_TRUTH_POLICY=P bakes and checks policy P alone, with the interreflected
 * policies' one bounce)
 *
 * For each map, each policy (unshadowed, shadowed, interreflected with one
 * bounce; one bake at S = 4096 holds all three) it renders the default view of
 * `prt render` at 96 x 96 on the GPU and two independent references (seeds 1
 * and 2, SPP samples per pixel each, pixel centres as the rasteriser sees).
 *
 * Metric, over pixels covered (alpha > 0.999) in all three images, the object
 * only: the relative RMSE of PRT against the truth, with the reference's own
 * noise taken out. With a = PRT, r1, r2 = truth + independent noise of
 * variance s^2 per pixel channel:
 *   E |a - r1|^2 = |a - truth|^2 + s^2,  E |r1 - r2|^2 = 2 s^2,
 * so |a - truth|^2 ~ (|a - r1|^2 + |a - r2|^2) / 2 - |r1 - r2|^2 / 2, divided
 * by sum |(r1 + r2) / 2|^2 (the reference's variance cancels exactly; what
 * is left, e1.e2, is printed as +-). Without the correction the reference
 * would need ~40k spp per pixel to push its noise (about 12% at 256 spp on
 * the teapot under a studio map, measured) below 1%.
 *
 * A second check needs no image: the diffuse integral at the vertices
 * (vertex_error), which separates vertex interpolation from the bake's noise
 * and from any disagreement of the two implementations. Vertices the bake
 * found inside closed geometry (bake.h, "Buried points") carry the light
 * just outside instead, by design: the shadowed and interreflected checks
 * leave them out (the unshadowed one keeps them: it is baked at the vertex). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "compress/compress.h"
#include "bake/bake.h"
#include "bake/bake_fit.h"
#include "gpu/gpu.h"
#include "image/envmap.h"
#include "image/image.h"
#include "prtfile/prtfile.h"
#include "reference/reference.h"
#include "render/renderer.h"
#include "scene/scene.h"
#include "sh/sh.h"
#include "gpu/gpu_test.h"
#include "image/compare.h"
#include "test.h"

/* Image side: 96 in the tests; PRT_TRUTH_SIZE=W renders W x W (the
 * full-size run of scripts/bench.sh --truth). */
static int image_size(void)
{
    const char *e = getenv("PRT_TRUTH_SIZE");
    int w = e ? atoi(e) : 0;
    return w >= 16 && w <= 4096 ? w : 96;
}
/* Samples per vertex of the vertex-level check: its noise (printed) must be
 * well below the limit, since subtracting the variance is only as good as the
 * variance estimate (2048 left +-2% at order 5 under the studio map). */
#define VERTEX_SAMPLES 16384
#define BAKE_SAMPLES 4096
/* Relative RMS noise of one reference at most: measured 4-12% at 512 spp;
 * the estimate's own uncertainty (printed as +-) grows with its square. */
#define MAX_REF_NOISE 0.15

typedef struct truth_stats {
    double rel_bias;    /* noise-corrected relative RMSE of PRT */
    double rel_raw;     /* plain relative RMSE against the mean of both references */
    double rel_noise;   /* relative RMS noise of one reference */
    double rel_sd;      /* standard deviation of rel_bias from the references' noise (delta method) */
    long pixels;
} truth_stats;

static void truth_compare(const prt_image *a, const prt_image *r1, const prt_image *r2, truth_stats *s)
{
    double d1 = 0, d2 = 0, d12 = 0, dm = 0, ref = 0, var4 = 0;
    long n = 0;
    for (int i = 0; i < a->width * a->height; i++) {
        const float *pa = a->pixels + 4 * i, *p1 = r1->pixels + 4 * i, *p2 = r2->pixels + 4 * i;
        if (pa[3] <= PRT_COMPARE_COVERED || p1[3] <= PRT_COMPARE_COVERED || p2[3] <= PRT_COMPARE_COVERED)
            continue;
        n++;
        for (int c = 0; c < 3; c++) {
            double m = 0.5 * ((double)p1[c] + p2[c]);
            d1 += ((double)pa[c] - p1[c]) * ((double)pa[c] - p1[c]);
            d2 += ((double)pa[c] - p2[c]) * ((double)pa[c] - p2[c]);
            double q = ((double)p1[c] - p2[c]) * ((double)p1[c] - p2[c]);
            d12 += q;
            var4 += 0.25 * q * q; /* (s^2)^2 per element, s^2 ~ q / 2 */
            dm += (pa[c] - m) * (pa[c] - m);
            ref += m * m;
        }
    }
    double bias2 = 0.5 * (d1 + d2) - 0.5 * d12;
    s->pixels = n;
    s->rel_bias = ref > 0 ? sqrt(fmax(bias2, 0) / ref) : INFINITY;
    s->rel_raw = ref > 0 ? sqrt(dm / ref) : INFINITY;
    s->rel_noise = ref > 0 ? sqrt(0.5 * d12 / ref) : INFINITY;
    /* The estimate is |b|^2 + b.(e1 + e2) + e1.e2: its noise is dominated by
     * e1.e2 (variance sum s^4) when b is small; in relative-RMSE units. */
    double sd2 = sqrt(var4) / ref;
    s->rel_sd = sqrt(fmax(bias2, 0) / ref + sd2) - s->rel_bias;
}

/* PRT_TRUTH_DUMP=DIR keeps the images (prt_O_M_P_{prt,ref1,ref2}.exr) for a look. */
static void dump(const prt_image *a, const prt_image *r1, const prt_image *r2, int order, int map, prt_policy p)
{
    const char *dir = getenv("PRT_TRUTH_DUMP");
    if (!dir || !*dir)
        return;
    const prt_image *im[3] = {a, r1, r2};
    const char *tag[3] = {"prt", "ref1", "ref2"};
    for (int k = 0; k < 3; k++) {
        char path[4096];
        prt_error err;
        snprintf(path, sizeof path, "%s/truth_o%d_m%d_%s_%s.exr", dir, order, map, prt_policy_name(p), tag[k]);
        if (!prt_image_write(path, im[k], &err))
            fprintf(stderr, "%s\n", err.message);
    }
}

static bool render_prt(prt_gpu *gpu, const prt_file *f, prt_policy policy, const prt_image *env,
                       const double *coeffs, prt_image *img, prt_camera *cam, float *vertex_diffuse,
                       prt_error *err)
{
    prt_renderer r = {0};
    prt_offscreen off = {0};
    prt_render_params rp = {.policy = policy};
    bool ok = prt_renderer_create(&r, gpu, f, &rp, err) && prt_renderer_set_env_map(&r, env, err) &&
              prt_offscreen_create(&r, image_size(), image_size(), &off, err);
    if (ok) {
        prt_render_view view;
        prt_render_view_default(&r, image_size(), image_size(), &view);
        view.env_coeffs = coeffs;
        *cam = view.camera;
        ok = prt_offscreen_render(&r, &off, &view, img, err) &&
             prt_renderer_read_relight(&r, vertex_diffuse, NULL, err);
    }
    prt_offscreen_destroy(&r, &off);
    prt_renderer_destroy(&r);
    return ok;
}

static bool render_reference(const prt_reference *ref, const prt_camera *cam, int spp, uint64_t seed,
                             prt_image *img, prt_error *err)
{
    prt_reference_render_params rp = {.spp = spp, .seed = seed, .pixel_centers = true};
    return prt_reference_render(ref, cam, &rp, img, err);
}

/* Diagnostic without vertex interpolation: the diffuse integral
 * 1/pi int L_in max(n.w, 0) dw at the vertices themselves (every step-th),
 * PRT (the relight pass's per-vertex output, before rho_d) against the
 * reference at the vertex (rho_d = 1, k_s = 0), noise-corrected with the
 * reference's own standard errors. What is left is the bake's Monte Carlo
 * noise and any disagreement of the two implementations. */
static double vertex_error(const prt_reference *ref, const prt_scene *sc, const float *prt_diffuse,
                           const uint8_t *skip, const uint8_t *drawn, int samples, double *rel_noise)
{
    uint32_t step = sc->vertex_count / 400 + 1;
    double diff = 0, var = 0, sum = 0;
    for (uint32_t v = 0; v < sc->vertex_count; v += step) {
        if ((skip && skip[v]) || !drawn[v])
            continue;
        prt_reference_point pt = {.rho_d = {1, 1, 1}};
        for (int k = 0; k < 3; k++) {
            pt.p[k] = sc->positions[3 * v + k];
            pt.n[k] = sc->normals[3 * v + k];
            pt.ng[k] = pt.n[k];
        }
        double mean[3], se[3];
        prt_reference_exit_radiance(ref, &pt, pt.n, samples, 1000 + v, mean, se);
        for (int c = 0; c < 3; c++) {
            double d = prt_diffuse[4 * v + c] - mean[c];
            diff += d * d;
            var += se[c] * se[c];
            sum += mean[c] * mean[c];
        }
    }
    *rel_noise = sum > 0 ? sqrt(var / sum) : INFINITY;
    return sum > 0 ? sqrt(fmax(diff - var, 0) / sum) : INFINITY;
}

int main(int argc, char **argv)
{
    if (argc < 8) {
        fprintf(stderr, "usage: test_prt_truth MODEL|default[@L] ORDER SPP LIMIT_UNSHADOWED LIMIT_SHADOWED "
                        "LIMIT_VERTEX ENV...\n");
        return 2;
    }
    char model[512];
    snprintf(model, sizeof model, "%s", argv[1]);
    /* :options after the model: how the bake fits and refines (bake_fit.h). */
    prt_bake_fit_params fp = {0};
    char *opt = strchr(model, ':');
    if (opt) {
        *opt++ = 0;
        for (char *save = NULL, *tok = strtok_r(opt, ":", &save); tok; tok = strtok_r(NULL, ":", &save)) {
            if (strcmp(tok, "least-squares") == 0)
                fp.fit = PRT_FIT_LEAST_SQUARES;
            else if (strncmp(tok, "adaptive=", 9) == 0)
                fp.adaptive = (float)atof(tok + 9);
            else if (strncmp(tok, "depth=", 6) == 0)
                fp.max_depth = atoi(tok + 6);
            else if (strncmp(tok, "smoothness=", 11) == 0)
                fp.smoothness = (float)atof(tok + 11);
            else {
                fprintf(stderr, "test_prt_truth: unknown model option '%s'\n", tok);
                return 2;
            }
        }
    }
    char *at = strchr(model, '@');
    int levels = at ? atoi(at + 1) : 0;
    if (at)
        *at = 0;
    int order = atoi(argv[2]), spp = atoi(argv[3]);
    /* Relative RMSE limits, image (unshadowed; shadowed and interreflected)
     * and at the vertices; tests/integration/meson.build gives each its
     * measured reason. */
    double limit_u = atof(argv[4]), limit_s = atof(argv[5]), limit_v = atof(argv[6]);
    prt_error err;
    /* Every asset resolved before the first check (a missing one skips or fails, test.h). */
    if (strcmp(model, "default") != 0)
        prt_test_asset(model);
    for (int e = 7; e < argc; e++)
        prt_test_asset(argv[e]);
    prt_gpu gpu = {0};
    prt_test_gpu_open(&gpu);

    prt_file f = {0};
    bool ok = strcmp(model, "default") == 0 ? prt_scene_build_default(&f.scene, &err)
                                            : prt_scene_load_gltf(prt_test_asset(model), &f.scene, &err);
    ok = ok && prt_scene_subdivide(&f.scene, levels, &err);
    CHECK(ok, "%s", err.message);
    /* PRT_TRUTH_SAMPLES overrides S, for the noise diagnosis (README of the test). */
    const char *s_env = getenv("PRT_TRUTH_SAMPLES");
    int samples = s_env && atoi(s_env) > 0 ? atoi(s_env) : BAKE_SAMPLES;
    prt_transfer transfers[3];
    const int only = getenv("PRT_TRUTH_POLICY") ? prt_policy_parse(getenv("PRT_TRUTH_POLICY")) : -1;
    CHECK(!getenv("PRT_TRUTH_POLICY") || only >= 0, "PRT_TRUTH_POLICY: unknown policy");
    prt_bake_params bp = {
        .policies = only >= 0 ? PRT_BAKE_POLICY_BIT(only) : PRT_BAKE_ALL_POLICIES, .bounces = 1, .order = order,
        .samples = samples,
    };
    prt_bake_stats st;
    prt_bake_fit_stats fst = {.want_buried = true};
    uint32_t input_vertices = f.scene.vertex_count;
    ok = ok && prt_bake_fitted(&f.scene, &bp, &fp, transfers, &st, &fst, &err);
    CHECK(ok, "%s", err.message);
    uint8_t *buried = fst.buried;
    /* Vertices of no triangle are not baked (zero transfer) and never drawn. */
    uint8_t *drawn = calloc(f.scene.vertex_count + 1, 1);
    for (size_t i = 0; ok && drawn && i < 3 * (size_t)f.scene.triangle_count; i++)
        drawn[f.scene.indices[i]] = 1;
    ok = ok && drawn && buried;
    if (!ok) {
        free(drawn);
        free(buried);
        prt_scene_free(&f.scene);
        prt_test_gpu_close(&gpu);
        return prt_test_end("prt_truth");
    }
    f.transfers = transfers;
    f.transfer_count = (uint32_t)prt_bake_policy_count(&bp);
    const char *c_env = getenv("PRT_TRUTH_COMPRESS");
    int ck = 0, cp = 0;
    if (c_env && sscanf(c_env, "%d,%d", &ck, &cp) == 2 && ck > 0 && cp >= 0) {
        prt_compress_params cparams = {.clusters = (uint32_t)ck, .pca = cp};
        for (uint32_t k = 0; k < f.transfer_count && ok; k++) {
            ok = prt_compress_transfer(&transfers[k], &cparams, NULL, &err);
            CHECK(ok, "compress: %s", err.message);
            if (ok && transfers[k].glossy_cpca)
                printf("%s compressed: K %u, P %u, relative error %.4f\n", prt_policy_name(transfers[k].policy),
                       transfers[k].glossy_cpca->clusters, transfers[k].glossy_cpca->pca,
                       transfers[k].glossy_cpca->rel_error);
        }
    }
    printf("%s: %u vertices (%u glossy, %u inside closed geometry, %u of them moved), order %d, S = %d: "
           "bake %.1f s; fit %s (%.1f s, %d CG iterations), %u vertices in, %u added by refinement\n", model,
           f.scene.vertex_count, st.glossy_vertices, st.buried_points, st.buried_moved, order, samples, st.seconds,
           prt_fit_name(fp.fit), fst.fit_seconds, fst.cg_iterations, input_vertices, fst.added_vertices);

    for (int e = 7; e < argc; e++) {
        const char *env_path = prt_test_asset(argv[e]);
        prt_image env = {0};
        ok = prt_envmap_load(env_path, &env, &err);
        CHECK(ok, "%s", err.message);
        if (!ok)
            continue;
        double coeffs[3 * PRT_SH_MAX_ORDER * PRT_SH_MAX_ORDER];
        prt_sh_project_latlong(&env, order, coeffs);
        for (int p = 0; p < PRT_POLICY_COUNT; p++) {
            prt_policy policy = (prt_policy)p;
            if (!prt_file_find(&f, policy))
                continue;
            prt_image a = {0}, r1 = {0}, r2 = {0};
            prt_camera cam;
            prt_reference *ref = NULL;
            prt_reference_params rpar = {
                .policy = policy,
                .bounces = prt_policy_interreflects(policy) ? 1 : 0,
                .env_order = order,
            };
            float *vdiff = malloc(16 * (size_t)f.scene.vertex_count);
            ok = vdiff && render_prt(&gpu, &f, policy, &env, coeffs, &a, &cam, vdiff, &err) &&
                 prt_reference_create(&ref, &f.scene, &env, &rpar, &err) &&
                 render_reference(ref, &cam, spp, 1, &r1, &err) && render_reference(ref, &cam, spp, 2, &r2, &err);
            CHECK(ok, "%s", err.message);
            if (ok) {
                double vnoise;
                const uint8_t *skip = policy == PRT_POLICY_UNSHADOWED ? NULL : buried;
                double verr = vertex_error(ref, &f.scene, vdiff, skip, drawn, VERTEX_SAMPLES, &vnoise);
                truth_stats s;
                truth_compare(&a, &r1, &r2, &s);
                dump(&a, &r1, &r2, order, e - 7, policy);
                printf("%s %s order %d %-14s rel RMSE %.4f +- %.4f (raw %.4f, reference noise %.4f, %ld px); "
                       "at vertices, diffuse only: %.4f (reference noise %.4f)\n",
                       model, argv[e], order, prt_policy_name(policy), s.rel_bias, s.rel_sd, s.rel_raw,
                       s.rel_noise, s.pixels, verr, vnoise);
                fflush(stdout);
                CHECK(s.pixels >= 200, "only %ld object pixels compared", s.pixels);
                CHECK(s.rel_noise <= MAX_REF_NOISE, "%s %s: reference noise %.4f > %.2f: raise SPP",
                      argv[e], prt_policy_name(policy), s.rel_noise, MAX_REF_NOISE);
                double limit = policy == PRT_POLICY_UNSHADOWED ? limit_u : limit_s;
                CHECK(s.rel_bias <= limit, "%s %s order %d: PRT relative RMSE %.4f > %.3f", argv[e],
                      prt_policy_name(policy), order, s.rel_bias, limit);
                /* Interreflection: the bake gathers each bounce from the
                 * previous bounce's exit transfer interpolated at the hit
                 * points (bake.h), which the reference does not: measured
                 * 0.3-0.7% above shadowed at the vertices (max 1.13%). */
                double lv = prt_policy_interreflects(policy) ? limit_v + 0.005 : limit_v;
                /* A least-squares fit moves the vertex values off the
                 * vertices' own transfer on purpose (to fit the triangles'
                 * insides): the vertex check is printed, not checked. */
                CHECK(fp.fit != PRT_FIT_VERTEX || verr <= lv, "%s %s order %d: relative RMSE at the vertices %.4f > %.3f", argv[e],
                      prt_policy_name(policy), order, verr, lv);
            }
            free(vdiff);
            prt_reference_destroy(&ref);
            prt_image_free(&a);
            prt_image_free(&r1);
            prt_image_free(&r2);
        }
        prt_image_free(&env);
    }
    for (uint32_t i = 0; i < f.transfer_count; i++)
        prt_transfer_free(&transfers[i]);
    free(buried);
    free(drawn);
    f.transfers = NULL;
    f.transfer_count = 0;
    prt_file_free(&f);
    prt_test_gpu_close(&gpu);
    return prt_test_end("prt_truth");
}
