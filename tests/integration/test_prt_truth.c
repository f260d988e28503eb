/* Ground truth: `prt render` (the GPU PRT runtime) against the reference path
 * tracer lit by the same order-N SH reconstruction of the map with the glossy
 * lobe truncated to order N (prt_reference_params.env_order). Under that
 * lighting PRT is exact up to the bake's Monte Carlo noise and vertex
 * interpolation, so the two must agree closely.
 *
 * usage: test_prt_truth MODEL[@L][:FIT...] ORDER SPP LIMIT_UNSHADOWED LIMIT_SHADOWED
 *        LIMIT_VERTEX ENV... (MODEL relative to the shared assets, or "default"
 * for the bundled scene with its glossy knot; @L bakes it subdivided L times,
 * prt bake --subdivide L; :least-squares, :adaptive=T, :depth=D, :budget=R,
 * :smoothness=W, :levels=L (the least-squares samples' subdivision levels,
 * bake_fit.h), :sample-threshold=T (level 2 only where the level-1 samples
 * disagree), :smooth-refine (refinement's new vertices on the Phong
 * tessellation), :moved-samples (moved buried samples enter the fit) bake
 * it as prt bake --fit least-squares, --adaptive T, --max-depth D,
 * --vertex-budget R, --smoothness W, --sample-levels L, --sample-threshold
 * T, --smooth-refine, --moved-samples do, bake/bake_fit.h;
 * :smooth subdivides onto the smooth surface, prt bake --smooth-subdivide; SPP: the reference's samples per pixel
 * to start with; limits are relative RMSE, their reasons in meson.build;
 * PRT_TRUTH_SAMPLES=S overrides the bake's 4096 samples, PRT_TRUTH_DUMP=DIR
 * keeps the images, PRT_TRUTH_SIZE=W renders W x W instead of 96 x 96,
 * PRT_TRUTH_COMPRESS=K,P renders the bake's glossy matrices compressed by
 * clustered PCA, K clusters of P basis vectors: the same limits then bound
 * the whole error of the compressed runtime (with PRT_TRUTH_COMPRESS_JOINT=1
 * as prt compress --joint: the diffuse vectors with the glossy matrices, one
 * item per vertex), PRT_TRUTH_POLICY=P bakes and
 * checks policy P alone, with the interreflected policies' one bounce;
 * with it, PRT_TRUTH_CONTRAST=Q also bakes policy Q and requires Q's image
 * to miss P's reference by more than the limit (the case tells P from Q),
 * PRT_TRUTH_GLOSSY=KS,S makes every material glossy (truth_scenes.h); MODEL
 * "sphere-plate" is the glossy sphere over a diffuse plate of truth_scenes.h)
 *
 * For each map, each policy (unshadowed, shadowed, interreflected with one
 * bounce; one bake at S = 4096 holds all three) it renders the default view of
 * `prt render` at 96 x 96 on the GPU and the reference (pixel centres, as the
 * rasteriser sees) with the variance of each pixel's mean from its samples.
 *
 * Metric, over pixels covered (alpha > 0.999) in both images, the object
 * only: the relative RMSE of PRT against the truth, with the reference's own
 * noise taken out, and its uncertainty (image/compare_noisy.h, derived
 * there): B = sum (|a - r|^2 - v) estimates sum |a - truth|^2 without bias
 * and is kept signed; the check is B + 2 sd(B) <= L^2 T, and a measurement
 * whose resolution sqrt(2 sd / T) exceeds L fails as unresolved. The
 * reference's noise is held under a stated bound, resolution <= L / 2
 * (reference_within_bound: more samples until it is). Without the correction
 * the reference would need ~40k spp per pixel to push its noise (about 12% at
 * 256 spp on the teapot under a studio map, measured) below 1%.
 *
 * A second check needs no image: the diffuse integral at the vertices
 * (vertex_error), which separates vertex interpolation from the bake's noise
 * and from any disagreement of the two implementations. Vertices the bake
 * found inside closed geometry (bake.h, "Buried points") carry the light
 * just outside instead, by design: the shadowed and interreflected checks
 * leave them out (the unshadowed one keeps them: it is baked at the vertex).
 * A third, for the interreflected policies (with the shadowed transfer
 * baked beside a policy checked alone), goes to the points their bounce
 * gathers from, seen by the camera or not
 * (hit_point_check): the shadowed transfer interpolated there against the
 * reference (and under glossy-interreflected, at glossy hits, the glossy
 * exit radiance from the interpolated glossy matrices toward the ray's
 * origin), the premise of the interreflected vertex limit. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "compress/compress.h"
#include "core/hash.h"
#include "core/parallel.h"
#include "core/timer.h"
#include "bake/bake.h"
#include "bake/bake_fit.h"
#include "gpu/gpu.h"
#include "image/envmap.h"
#include "image/image.h"
#include "prtfile/prtfile.h"
#include "reference/reference.h"
#include "reference/reference_internal.h"
#include "render/renderer.h"
#include "scene/scene.h"
#include "sh/sh.h"
#include "gpu/gpu_test.h"
#include "image/compare.h"
#include "image/compare_noisy.h"
#include "test.h"
#include "truth_scenes.h"

/* Image side: 96 in the tests; PRT_TRUTH_SIZE=W renders W x W (the
 * full-size run of scripts/bench.sh --truth). */
static int image_size(void)
{
    const char *e = getenv("PRT_TRUTH_SIZE");
    int w = e ? atoi(e) : 0;
    return w >= 16 && w <= 4096 ? w : 96;
}
/* Samples per vertex of the vertex-level checks: their noise must be well
 * below the limit (2048 left +-2% at order 5 under the studio map). */
#define VERTEX_SAMPLES 16384
/* PRT_TRUTH_VERTEX_SAMPLES=N overrides it (the noise diagnosis of a vertex
 * check: its resolution falls as 1 / sqrt(N)). */
static int vertex_samples(void)
{
    const char *e = getenv("PRT_TRUTH_VERTEX_SAMPLES");
    int n = e ? atoi(e) : 0;
    return n >= 256 ? n : VERTEX_SAMPLES;
}
#define BAKE_SAMPLES 4096
/* The reference's noise bound: its resolution (compare_noisy.h: the error it
 * can tell from zero at 2 sd) at most half the limit, so that a PRT within
 * sqrt(1 - 1/4) = 0.87 of the limit passes (B + 2 sd <= L^2 T) and one above
 * it fails, each with probability >= 97.7%. Above the limit itself the case
 * is unresolved and fails; between the two it fails as too noisy (raise SPP). */
#define MAX_RESOLUTION_FRACTION 0.5

/* Vertex values (n of them, RGB) as a one-row image with alpha 1, so that the
 * vertex checks use the same noise-corrected metric as the images. */
static bool vertex_row(const double *rgb, long n, prt_image *img, prt_error *err)
{
    if (!prt_image_create(img, (int)(n > 0 ? n : 1), 1, 4, err))
        return false;
    for (long i = 0; i < n; i++) {
        for (int c = 0; c < 3; c++)
            img->pixels[4 * i + c] = (float)rgb[3 * i + c];
        img->pixels[4 * i + 3] = 1;
    }
    return true;
}

/* The noise-corrected comparison of vertex values a against reference means
 * m with standard errors se (vertex_samples() samples each). */
static bool compare_vertices(const double *a, const double *m, const double *se, long n, prt_noisy_compare *out,
                             prt_error *err)
{
    double *var = malloc(sizeof(double) * 3 * (size_t)(n > 0 ? n : 1));
    prt_image ia = {0}, im = {0}, iv = {0};
    bool ok = var != NULL;
    for (long i = 0; ok && i < 3 * n; i++)
        var[i] = se[i] * se[i];
    ok = ok && vertex_row(a, n, &ia, err) && vertex_row(m, n, &im, err) && vertex_row(var, n, &iv, err) &&
         prt_image_compare_noisy(&ia, &im, &iv, vertex_samples(), out, err);
    if (!var)
        prt_fail(err, "out of memory");
    free(var);
    prt_image_free(&ia);
    prt_image_free(&im);
    prt_image_free(&iv);
    return ok;
}

/* One line per measurement, and the checks: resolvable (resolution <= limit),
 * within the noise bound, and B + 2 sd <= limit^2 T. */
static void check_measure(const char *what, const prt_noisy_compare *c, double limit, bool bound_noise)
{
    printf("  %-44s rel RMSE %+.4f (+2sd: %.4f, resolution %.4f; raw %.4f, reference noise %.4f, %ld px)"
           " limit %.4f\n", what, c->rel, c->rel_upper, c->resolution, c->rel_raw, c->rel_noise, c->compared,
           limit);
    fflush(stdout);
    CHECK(c->resolution <= limit, "%s: unresolved: the reference's noise allows only %.4f, limit %.4f", what,
          c->resolution, limit);
    if (bound_noise)
        CHECK(c->resolution <= MAX_RESOLUTION_FRACTION * limit,
              "%s: reference too noisy: resolution %.4f > %.2f x limit %.4f (raise SPP)", what, c->resolution,
              MAX_RESOLUTION_FRACTION, limit);
    CHECK(c->rel_upper <= limit, "%s: relative RMSE %+.4f + 2 sd = %.4f > %.4f", what, c->rel, c->rel_upper,
          limit);
}

/* PRT_TRUTH_DUMP=DIR keeps the images (truth_oO_mM_P_{prt,ref,ref_var}.exr) for a look. */
static void dump(const prt_image *a, const prt_image *r, const prt_image *rv, int order, int map, prt_policy p)
{
    const char *dir = getenv("PRT_TRUTH_DUMP");
    if (!dir || !*dir)
        return;
    const prt_image *im[3] = {a, r, rv};
    const char *tag[3] = {"prt", "ref", "ref_var"};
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

/* One reference image (pixel centres, as the rasteriser sees) and the
 * variance of each pixel's mean from its own samples. */
static bool render_reference(const prt_reference *ref, const prt_camera *cam, int spp, uint64_t seed,
                             prt_image *img, prt_image *var, prt_error *err)
{
    prt_reference_render_params rp = {.spp = spp, .seed = seed, .pixel_centers = true, .variance_out = var};
    return prt_reference_render(ref, cam, &rp, img, err);
}

/* The reference against `a` with its noise under the bound: two independent
 * renders of SPP / 2 samples per pixel (seeds 1, 2) to start with, then,
 * while the resolution is above MAX_RESOLUTION_FRACTION x limit, another
 * independent render (the next seed) as large as all before (so the
 * resolution falls by about 1/sqrt(2) each round), up to MAX_SPP_FACTOR x
 * SPP. Independent means of n1 and n2 samples combine as
 * (n1 m1 + n2 m2) / n with variance (n1^2 v1 + n2^2 v2) / n^2. Stopping looks
 * at the resolution (the reference's noise, through sd), never at whether
 * the error is within the limit. The first two renders also check the
 * noise estimate on this very scene: E |r1 - r2|^2 = v1 + v2, so
 * *var_ratio = sum |r1 - r2|^2 / sum (v1 + v2) over the object is 1 within
 * its own noise (sqrt(2 / n) for n >= 3000 pixel channels, more for
 * heavy-tailed pixels). Returns the samples per pixel used (0 on error). */
#define MAX_SPP_FACTOR 8
static int reference_within_bound(const prt_reference *ref, const prt_camera *cam, int spp, const prt_image *a,
                                  double limit, prt_image *r, prt_image *rv, prt_noisy_compare *cmp,
                                  double *var_ratio, prt_error *err)
{
    int half = spp / 2 > 1 ? spp / 2 : 2, total = half;
    if (!render_reference(ref, cam, half, 1, r, rv, err))
        return 0;
    *var_ratio = 0;
    for (uint64_t seed = 2;; seed++) {
        prt_image r2 = {0}, v2 = {0};
        if (!render_reference(ref, cam, total, seed, &r2, &v2, err))
            return 0;
        size_t n = (size_t)r->width * r->height;
        double diff = 0, var = 0;
        for (size_t k = 0; k < n; k++) {
            bool covered = a->pixels[4 * k + 3] > PRT_COMPARE_COVERED && r->pixels[4 * k + 3] > PRT_COMPARE_COVERED &&
                           r2.pixels[4 * k + 3] > PRT_COMPARE_COVERED;
            for (int c = 0; c < 4; c++) {
                size_t i = 4 * k + c;
                if (seed == 2 && covered && c < 3) {
                    diff += ((double)r->pixels[i] - r2.pixels[i]) * ((double)r->pixels[i] - r2.pixels[i]);
                    var += (double)rv->pixels[i] + v2.pixels[i];
                }
                r->pixels[i] = 0.5f * (r->pixels[i] + r2.pixels[i]);
                rv->pixels[i] = 0.25f * (rv->pixels[i] + v2.pixels[i]);
            }
        }
        if (seed == 2)
            *var_ratio = var > 0 ? diff / var : INFINITY;
        prt_image_free(&r2);
        prt_image_free(&v2);
        total *= 2;
        if (!prt_image_compare_noisy(a, r, rv, total, cmp, err))
            return 0;
        if (cmp->resolution <= MAX_RESOLUTION_FRACTION * limit || 2 * total > MAX_SPP_FACTOR * spp)
            return total;
    }
}

/* The vertices of the vertex-level checks: every step-th drawn vertex, less
 * the skipped ones. Returns their count. */
static long pick_vertices(const prt_scene *sc, const uint8_t *skip, const uint8_t *drawn, uint32_t *out)
{
    uint32_t step = sc->vertex_count / 400 + 1;
    long n = 0;
    for (uint32_t v = 0; v < sc->vertex_count; v += step)
        if (!(skip && skip[v]) && drawn[v])
            out[n++] = v;
    return n;
}

/* The reference's diffuse integral 1/pi int L_in max(n.w, 0) dw at vertex v
 * (rho_d = 1, k_s = 0): mean and standard error. */
static void reference_at_vertex(const prt_reference *ref, const prt_scene *sc, uint32_t v, uint64_t seed_base,
                                double mean[3], double se[3])
{
    prt_reference_point pt = {.rho_d = {1, 1, 1}};
    for (int k = 0; k < 3; k++) {
        pt.p[k] = sc->positions[3 * v + k];
        pt.n[k] = sc->normals[3 * v + k];
        pt.ng[k] = pt.n[k];
    }
    prt_reference_exit_radiance(ref, &pt, pt.n, vertex_samples(), seed_base + v, mean, se);
}

/* Diagnostic without vertex interpolation: the diffuse integral at the
 * vertices themselves, PRT (the relight pass's per-vertex output, before
 * rho_d) against the reference at the vertex, noise-corrected with the
 * reference's own standard errors. What is left is the bake's Monte Carlo
 * noise and any disagreement of the two implementations. */
static bool vertex_error(const prt_reference *ref, const prt_scene *sc, const float *prt_diffuse,
                         const uint8_t *skip, const uint8_t *drawn, prt_noisy_compare *out, prt_error *err)
{
    uint32_t *vs = malloc(sizeof(uint32_t) * (sc->vertex_count + 1));
    double *a = malloc(sizeof(double) * 9 * (sc->vertex_count / (sc->vertex_count / 400 + 1) + 2));
    bool ok = vs && a;
    long n = ok ? pick_vertices(sc, skip, drawn, vs) : 0;
    double *m = a + 3 * n, *se = m + 3 * n;
    for (long i = 0; ok && i < n; i++) {
        reference_at_vertex(ref, sc, vs[i], 1000, m + 3 * i, se + 3 * i);
        for (int c = 0; c < 3; c++)
            a[3 * i + c] = prt_diffuse[4 * vs[i] + c];
    }
    ok = ok ? compare_vertices(a, m, se, n, out, err) : prt_fail(err, "out of memory");
    /* Diagnostic, printed only: the same error over each material's
     * vertices apart, normalised by their own T (the default scene's knot
     * is glossy and bakes with uniform samples, its plate and backdrop with
     * cosine ones). */
    double *part = ok ? malloc(sizeof(double) * 9 * (size_t)(n > 0 ? n : 1)) : NULL;
    for (uint32_t mat = 0; part && mat < sc->material_count; mat++) {
        long k = 0;
        for (long i = 0; i < n; i++) {
            if (sc->vertex_material[vs[i]] != mat)
                continue;
            for (int c = 0; c < 3; c++) {
                part[3 * k + c] = a[3 * i + c];
                part[3 * (n + k) + c] = m[3 * i + c];
                part[3 * (2 * n + k) + c] = se[3 * i + c];
            }
            k++;
        }
        prt_noisy_compare pc;
        prt_error perr;
        if (k > 0 && k < n && compare_vertices(part, part + 3 * n, part + 6 * n, k, &pc, &perr))
            printf("  at vertices of material %u%s (%ld): rel RMSE %+.4f (+2sd: %.4f)\n", mat,
                   prt_material_is_glossy(&sc->materials[mat]) ? ", glossy" : "", k, pc.rel, pc.rel_upper);
    }
    free(part);
    free(vs);
    free(a);
    return ok;
}

/* The shares of the interreflected vertex values that the direct and the
 * bounced light make up, from the reference alone: s = ||E_S|| / ||E_I||,
 * g = ||G|| / ||E_I||, G = E_I - E_S, norms over the vertices of the vertex
 * check (RGB), E_S from a shadowed reference at the same vertices. Both
 * means are Monte Carlo estimates: sum |G|^2 loses their variances
 * (se_I^2 + se_S^2) to stay unbiased. */
static bool bounce_shares(const prt_scene *sc, const prt_image *env, int order, const uint8_t *skip,
                          const uint8_t *drawn, const prt_reference *ref_i, double *s_share, double *g_share,
                          prt_error *err)
{
    prt_reference *ref_s = NULL;
    prt_reference_params rpar = {.policy = PRT_POLICY_SHADOWED, .env_order = order};
    uint32_t *vs = malloc(sizeof(uint32_t) * (sc->vertex_count + 1));
    bool ok = vs ? prt_reference_create(&ref_s, sc, env, &rpar, err) : prt_fail(err, "out of memory");
    long n = ok ? pick_vertices(sc, skip, drawn, vs) : 0;
    double ss = 0, gg = 0, ii = 0;
    for (long i = 0; ok && i < n; i++) {
        double mi[3], si[3], ms[3], sv[3];
        reference_at_vertex(ref_i, sc, vs[i], 1000, mi, si);
        reference_at_vertex(ref_s, sc, vs[i], 1u << 31, ms, sv); /* independent of ref_i's */
        for (int c = 0; c < 3; c++) {
            ii += mi[c] * mi[c] - si[c] * si[c];
            ss += ms[c] * ms[c] - sv[c] * sv[c];
            gg += (mi[c] - ms[c]) * (mi[c] - ms[c]) - si[c] * si[c] - sv[c] * sv[c];
        }
    }
    if (ok) {
        *s_share = ii > 0 ? sqrt(fmax(ss, 0) / ii) : 1;
        *g_share = ii > 0 ? sqrt(fmax(gg, 0) / ii) : 0;
    }
    prt_reference_destroy(&ref_s);
    free(vs);
    return ok;
}

/* Under the full map (NOT band-limited light): a basis or projection error
 * in PRT's orders below N that the SH library shares with the reference's
 * order-N light would cancel in the checks above; here the reference sees
 * the map itself and no SH at all. Unshadowed diffuse at a vertex with
 * normal n (rho_d = 1):
 *   E(n) = int L(w) K(n.w) dw,  K(t) = max(t, 0) / pi,
 * and PRT at order N holds the truncation K_N(t) = sum_(l<N) k_l (2l + 1) /
 * (4 pi) P_l(t) (addition theorem: sum_m Y_lm(n) Y_lm(w) = (2l + 1) / (4 pi)
 * P_l(n.w)), k_l = A_l / pi = 2 I_l, I_0 = 1/2, I_1 = 1/3,
 * I_l = (3 - l) / (l + 2) I_(l-2) (sh.h's clamped-cosine factors over pi).
 * The light's band-limit error at the vertex,
 *   R_N(n) = E(n) - E_N(n) = sum over texels L dw (K - K_N)(n.w_texel),
 * is a quadrature of the map with Legendre polynomials alone (no Y_lm, no
 * projection; texel centres, as prt_sh_project_latlong sums), so
 * PRT + R_N must meet the full-map reference as PRT meets E_N: within the
 * vertex limit. The size of R_N (the stated band-limit error, printed) is
 * what a test under band-limited light cannot see. */
static double legendre_kernel_tail(int order, double t)
{
    double k = t > 0 ? t / M_PI : 0, p_prev = 1, p = t, i_prev2 = 0.5, i_prev = 1.0 / 3;
    k -= 2 * i_prev2 * 1 / (4 * M_PI) * p_prev; /* l = 0 */
    if (order > 1)
        k -= 2 * i_prev * 3 / (4 * M_PI) * p;   /* l = 1 */
    for (int l = 2; l < order; l++) {
        double pl = ((2 * l - 1) * t * p - (l - 1) * p_prev) / l;
        double il = (3.0 - l) / (l + 2.0) * i_prev2;
        k -= 2 * il * (2 * l + 1) / (4 * M_PI) * pl;
        p_prev = p;
        p = pl;
        i_prev2 = i_prev;
        i_prev = il;
    }
    return k;
}

static bool full_map_check(const prt_scene *sc, const prt_image *env, const char *map_name, int order,
                           const float *prt_diffuse, const uint8_t *drawn, double limit_v, prt_error *err)
{
    /* Texel directions and L dw, once. */
    size_t texels = (size_t)env->width * env->height;
    double *tex = malloc(sizeof(double) * 6 * texels);
    if (!tex)
        return prt_fail(err, "out of memory");
    for (int y = 0; y < env->height; y++) {
        double dw = prt_latlong_pixel_solid_angle(y, env->width, env->height);
        for (int x = 0; x < env->width; x++) {
            double *t = tex + 6 * ((size_t)y * env->width + x);
            prt_latlong_to_dir((x + 0.5) / env->width, (y + 0.5) / env->height, t);
            const float *px = prt_image_pixel(env, x, y);
            for (int c = 0; c < 3; c++)
                t[3 + c] = px[c] * dw;
        }
    }
    prt_reference *ref = NULL;
    prt_reference_params rpar = {.policy = PRT_POLICY_UNSHADOWED}; /* env_order 0: the map itself */
    uint32_t *vs = malloc(sizeof(uint32_t) * (sc->vertex_count + 1));
    double *a = malloc(sizeof(double) * 12 * (sc->vertex_count / (sc->vertex_count / 400 + 1) + 2));
    bool ok = vs && a ? prt_reference_create(&ref, sc, env, &rpar, err) : prt_fail(err, "out of memory");
    long n = ok ? pick_vertices(sc, NULL, drawn, vs) : 0;
    double *m = a + 3 * n, *se = m + 3 * n, *rn = se + 3 * n, r2 = 0;
    for (long i = 0; ok && i < n; i++) {
        uint32_t v = vs[i];
        reference_at_vertex(ref, sc, v, 1000, m + 3 * i, se + 3 * i);
        const float *nv = sc->normals + 3 * v;
        double rsum[3] = {0, 0, 0};
        for (size_t k = 0; k < texels; k++) {
            const double *t = tex + 6 * k;
            double w = legendre_kernel_tail(order, nv[0] * t[0] + nv[1] * t[1] + nv[2] * t[2]);
            for (int c = 0; c < 3; c++)
                rsum[c] += w * t[3 + c];
        }
        for (int c = 0; c < 3; c++) {
            rn[3 * i + c] = rsum[c];
            r2 += rsum[c] * rsum[c];
            a[3 * i + c] = prt_diffuse[4 * v + c] + rsum[c];
        }
    }
    prt_noisy_compare cmp;
    ok = ok && compare_vertices(a, m, se, n, &cmp, err);
    if (ok) {
        char what[256];
        snprintf(what, sizeof what, "full map (not band-limited), at vertices");
        printf("  full map: its band-limit error at order %d, at the vertices: %.4f relative (RMS of R_N)\n",
               order, sqrt(r2 / cmp.sum_t2));
        check_measure(what, &cmp, limit_v, false);
        /* Without R_N the same comparison must see the band-limit error
         * (the check has power), unless the light has none to speak of. */
        for (long i = 0; i < 3 * n; i++)
            a[i] -= rn[i];
        prt_noisy_compare bare;
        ok = compare_vertices(a, m, se, n, &bare, err);
        if (ok) {
            printf("  full map, PRT alone (no R_N): rel RMSE %+.4f\n", bare.rel);
            if (sqrt(r2 / cmp.sum_t2) > 2 * limit_v)
                CHECK(bare.rel > limit_v, "full map: PRT alone should miss the band-limit error (%.4f)", bare.rel);
        }
    }
    prt_reference_destroy(&ref);
    free(tex);
    free(vs);
    free(a);
    return ok;
}

/* ---- The bounce's hit points --------------------------------------------- */

/* Premise (2) of the interreflected vertex limit (see main) checked where the
 * camera need not look: at the points the bounce gathers from. For each
 * vertex of the vertex check (the same set, buried ones left out) HIT_RAYS
 * cosine-distributed directions about its normal (a fixed pattern: seeded by
 * vertex and ray alone) are traced in the reference's scene; at a hit q on
 * the front of a triangle (a single-sided back face blocks and emits nothing,
 * for the bake as for the reference; a double-sided one reflects from its
 * back side) two values of the light q reflects, per unit albedo:
 *   E~(q) = sum_k w_k T_k . L_N  the shadowed transfer interpolated over the
 *                               hit triangle (barycentrics w_k, the back rows
 *                               on a back side): what the bake's bounce takes
 *                               from q (bake_bounce.c), here from the
 *                               renderer's own relight output (or the
 *                               same dot product on the CPU where the
 *                               shadowed transfer was baked beside);
 *   E(q)                         the reference's shadowed diffuse integral at
 *                               q (its shading normal and side), HIT_SAMPLES
 *                               samples.
 * With rho_q the albedo there (the reference's), X_i = rho_q (E~ - E) and
 * Y_i = rho_q E per ray (0 where it escapes). Under glossy-interreflected
 * the bounce also takes, at a hit on a glossy triangle, q's glossy exit
 * radiance toward the ray's origin, and X_i, Y_i add that part:
 *   H~(q) = k_s sum_j f_j Y_j(R) (sum_k w_k M_k L)_j  what the bake takes
 *                               (glossy_exit_bake: the shadowed glossy
 *                               matrices interpolated, R the ray mirrored
 *                               about the blended normal);
 *   H(q)                         the reference's shadowed glossy exit
 *                               radiance at q toward the ray's origin (its
 *                               k_s and lobe, K_N-truncated; HIT_SAMPLES
 *                               samples of their own),
 * X_i += H~ - H, Y_i += H: the whole light the vertex gathers from q, which
 * is the G of the derivation (the reference's bounce_shares measure it from
 * the same policy). Then the vertex's K-ray quadrature of its bounce's
 * interpolation error and of its bounce are
 *   D_p = mean X_i  (E D_p = dG(p), the interpolation part of premise (2))
 *   M_p = mean Y_i  (E M_p = G(p), under L_N: as in bounce_shares)
 * and their noise (the rays' directions and the reference's at each q, all
 * independent) is the sample variance over the K rays / K, v_p and w_p, so
 *   B = sum (D_p^2 - v_p)   estimates ||dG||^2 without bias,
 *   T = sum (M_p^2 - w_p)   estimates ||G||^2,
 * and Var B = sum 4 b^2 v + v^2 (2 + 2 / (K - 1)) as in compare_noisy.h
 * (b^2 by its estimate): the same B + 2 sd <= L^2 T check at the image limit,
 * which is what the derivation assumes e_G's interpolation part to be
 * within; a resolution above the limit fails as unresolved. Printed beside
 * it: the same error point by point (each hit its own term, e_H: the
 * interpolation error at the hit points in the bounce's own measure, not
 * averaged over a hemisphere), split by the hit's material, and under
 * glossy-interreflected the diffuse and the glossy part each alone (its own
 * B and T) with the glossy hits' count; only the whole is checked, the
 * premise itself (the glossy part alone, 7-17% of the sphere-plate's
 * bounce, resolves to only 1.5-1.9% there at K = 256; on the glossy teapot,
 * 43-51% of it, +0.8-1.1%, the bake brighter; 2026-12-18). Why K = 256
 * rays of M = 256 samples: the noise of D_p is (R + N / M) / K, R the
 * spread of rho dE over the rays, N / M the reference's at a hit; on the
 * default scene (order 3, studio) N / 1024 was about 1.6 R, so rays buy more
 * than samples, and 16 x 1024 or 64 x 256 left the check unresolved
 * (resolution 2-3%); 256 x 256 resolves it to about 0.2-0.6% for 10-45 s
 * on the shared 2-core machine (about the vertex check's reference cost). */
#define HIT_RAYS 256
#define HIT_SAMPLES 256
static int hit_env(const char *name, int dflt)
{
    const char *e = getenv(name);
    return e && atoi(e) >= 2 ? atoi(e) : dflt;
}

/* The estimator above from per-vertex sums; out like compare_noisy's. */
static void hit_measure(long n, int hit_rays, const double *d, const double *v, const double *m, const double *w,
                        prt_noisy_compare *out)
{
    double b2 = 0, t2 = 0, var_cross = 0, var_sq = 0, d2 = 0, v_sum = 0;
    for (long i = 0; i < 3 * n; i++) {
        b2 += d[i] * d[i] - v[i];
        t2 += m[i] * m[i] - w[i];
        d2 += d[i] * d[i];
        v_sum += v[i];
        var_cross += 4 * (d[i] * d[i] - v[i]) * v[i];
        var_sq += v[i] * v[i] * (2 + 2.0 / (hit_rays - 1));
    }
    double sd = sqrt(fmax(var_cross, 0) + var_sq);
    *out = (prt_noisy_compare){.compared = n, .sum_b2 = b2, .sd_b2 = sd, .sum_t2 = t2};
    if (t2 > 0) {
        out->rel = copysign(sqrt(fabs(b2) / t2), b2);
        out->rel_upper = sqrt(fmax(b2 + 2 * sd, 0) / t2);
        out->resolution = sqrt(2 * sd / t2);
        out->rel_raw = sqrt(d2 / t2);
        out->rel_noise = sqrt(v_sum / t2);
    }
}

/* The shadowed transfer's diffuse value at vertex v (back side: row b)
 * under coeffs, channel c: what the relight pass computes. */
static double transfer_at(const prt_transfer *t, const float *row, int c, const double *coeffs)
{
    const int n2 = t->order * t->order;
    const float *r = row + (size_t)(t->channels == 3 ? c : 0) * n2;
    double s = 0;
    for (int i = 0; i < n2; i++)
        s += r[i] * coeffs[3 * i + c];
    return s;
}

static const float *back_row(const prt_transfer *t, uint32_t v)
{
    uint32_t lo = 0, hi = t->back_count;
    while (lo < hi) {
        uint32_t mid = (lo + hi) / 2;
        if (t->back_vertex[mid] < v)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < t->back_count && t->back_vertex[lo] == v
               ? t->back_diffuse + (size_t)lo * t->channels * t->order * t->order
               : NULL;
}

/* The glossy exit radiance the glossy-interreflected bake's first bounce
 * takes at a hit on triangle prim (barycentrics bw) along the ray direction
 * d, per channel (bake_glossy.c, prt_bake_glossy_exit, with M_q the
 * shadowed glossy matrix of its corners, which is the bake's g_direct:
 * prt_bake_glossy_start):
 *   k_s sum_j f_j Y_j(R) sum_k w_k (M_k L)_j,
 * the material and its k_s, f (Phong factors at the bake's order) from the
 * triangle's first corner, R = d mirrored about the corners' normals
 * blended by w, corners without a matrix adding nothing. Returns 0 where the
 * triangle is not glossy, 1 where out holds the value, -1 on the back side
 * of a double-sided glossy material whose back matrices ts does not keep
 * (the shadowed policy keeps none; transfer.h): left out of the check. */
static int glossy_exit_bake(const prt_scene *sc, const prt_transfer *ts, uint32_t prim, bool back,
                            const double bw[3], const double d[3], const double *coeffs, double out[3])
{
    const uint32_t *tri = sc->indices + 3 * (size_t)prim;
    const uint32_t mi = sc->vertex_material ? sc->vertex_material[tri[0]] : 0;
    if (mi >= sc->material_count || !prt_material_is_glossy(&sc->materials[mi]))
        return 0;
    if (back && !ts->back_glossy)
        return -1;
    const prt_material *m = &sc->materials[mi];
    const int order = ts->order, n2 = order * order;
    const size_t msize = (size_t)n2 * n2;
    const float *mat[3];
    double n[3] = {0, 0, 0};
    for (int k = 0; k < 3; k++) {
        const float *nk = sc->normals + 3 * (size_t)tri[k];
        const double nl = sqrt((double)nk[0] * nk[0] + (double)nk[1] * nk[1] + (double)nk[2] * nk[2]);
        for (int i = 0; i < 3; i++)
            n[i] += nl > 0 ? bw[k] * nk[i] / nl : 0; /* the side's sign does not change R */
        int32_t slot = -1;
        if (!back) {
            slot = ts->glossy_slot[tri[k]];
            mat[k] = slot >= 0 ? ts->glossy + (size_t)slot * ts->channels * msize : NULL;
        } else {
            const float *row = back_row(ts, tri[k]); /* its index b: back_glossy_slot[b] */
            const long b = row ? (long)((row - ts->back_diffuse) / ((size_t)ts->channels * n2)) : -1;
            slot = b >= 0 ? ts->back_glossy_slot[b] : -1;
            mat[k] = slot >= 0 ? ts->back_glossy + (size_t)slot * ts->channels * msize : NULL;
        }
    }
    const double nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    out[0] = out[1] = out[2] = 0;
    if (!(nn > 0))
        return 1;
    const double nd = (n[0] * d[0] + n[1] * d[1] + n[2] * d[2]) / nn;
    double r[3] = {d[0] - 2 * nd * n[0], d[1] - 2 * nd * n[1], d[2] - 2 * nd * n[2]};
    const double rl = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    for (int i = 0; i < 3; i++)
        r[i] /= rl;
    double fy[PRT_SH_MAX_COEFFS], f[PRT_SH_MAX_ORDER];
    prt_sh_eval_d(order, r, fy);
    prt_sh_kernel_phong(order, m->phong_s, f);
    for (int l = 0; l < order; l++)
        for (int j = l * l; j < (l + 1) * (l + 1); j++)
            fy[j] *= f[l];
    for (int k = 0; k < 3; k++) {
        if (!mat[k])
            continue;
        for (int c = 0; c < 3; c++) {
            const float *mc = mat[k] + (size_t)(ts->channels == 3 ? c : 0) * msize;
            double s = 0;
            for (int j = 0; j < n2; j++) {
                double cj = 0;
                for (int i = 0; i < n2; i++)
                    cj += mc[(size_t)j * n2 + i] * coeffs[3 * i + c];
                s += fy[j] * cj;
            }
            out[c] += bw[k] * m->k_s[c] * s;
        }
    }
    return 1;
}

static double hit_rand(uint64_t *s)
{
    *s += 0x9e3779b97f4a7c15ull;
    return (double)(prt_hash_mix64(*s) >> 11) * (1.0 / 9007199254740992.0);
}

/* One vertex's rays (a parallel-for item: its result depends on the vertex
 * alone). Per vertex (dvmw, HIT_PARTS x 12): d, v, m, w (3 each, see above)
 * of the whole bounce (part 0: diffuse + glossy, what the vertex gathers),
 * its diffuse part (1) and its glossy part (2; zero unless the policy
 * gathers glossy exit radiance); per vertex and hit material (stats, 4
 * each): sum of (X)^2 - var, of (Y)^2 - var, of var, and the hits, for the
 * whole bounce; then the hits on back sides, on glossy triangles (the
 * glossy part taken), and on back sides of glossy ones whose matrix the
 * transfer lacks (left out of the glossy part: glossy_exit_bake). */
enum { HIT_PARTS = 3, HIT_EXTRA = 3 };
typedef struct hit_job {
    const prt_scene *sc;
    const prt_reference *ref;
    const prt_transfer *ts;
    const float *relight;
    const double *coeffs;
    const uint32_t *vs;
    int rays, samples;
    bool glossy; /* the bounce gathers glossy exit radiance (glossy-interreflected) */
    double *dvmw, *stats;
} hit_job;

static void hit_vertex(void *user, int thread, size_t i)
{
    (void)thread;
    const hit_job *j = user;
    const prt_scene *sc = j->sc;
    const prt_ref_scene *rs = &j->ref->scene;
    const prt_transfer *ts = j->ts;
    const uint32_t vi = j->vs[i], nmat = sc->material_count;
    double *out = j->dvmw + 12 * HIT_PARTS * i, *st = j->stats + (4 * (size_t)nmat + HIT_EXTRA) * i;
    const float *nf = sc->normals + 3 * (size_t)vi;
    double nn[3] = {nf[0], nf[1], nf[2]}, t1[3], t2[3], o[3];
    prt_ref_normalize3(nn);
    /* A frame about n (Duff et al. 2017). */
    double sg = copysign(1.0, nn[2]), a = -1 / (sg + nn[2]), b = nn[0] * nn[1] * a;
    t1[0] = 1 + sg * nn[0] * nn[0] * a, t1[1] = sg * b, t1[2] = -sg * nn[0];
    t2[0] = b, t2[1] = sg + nn[1] * nn[1] * a, t2[2] = -nn[1];
    for (int k = 0; k < 3; k++)
        o[k] = sc->positions[3 * (size_t)vi + k] - rs->centre[k] + rs->offset * nn[k];
    /* [part][c]: sums over the rays of X, X^2, Y, Y^2 */
    double sx[HIT_PARTS][3] = {{0}}, sxx[HIT_PARTS][3] = {{0}}, sy[HIT_PARTS][3] = {{0}}, syy[HIT_PARTS][3] = {{0}};
    uint64_t seed = prt_hash_mix64(0x68697473ull ^ ((uint64_t)vi << 20));
    for (int r = 0; r < j->rays; r++) {
        /* Independent rays (not stratified): the sample variance over them
         * is then the variance of their mean without bias (over strata it
         * would overstate it, and B would lose more than the noise). */
        double u1 = hit_rand(&seed), u2 = hit_rand(&seed), rad = sqrt(u1), ph = 2 * M_PI * u2,
               z = sqrt(fmax(1 - u1, 0)), dir[3];
        for (int k = 0; k < 3; k++)
            dir[k] = rad * cos(ph) * t1[k] + rad * sin(ph) * t2[k] + z * nn[k];
        struct RTCRayHit rh = {0};
        rh.ray.org_x = (float)o[0], rh.ray.org_y = (float)o[1], rh.ray.org_z = (float)o[2];
        rh.ray.dir_x = (float)dir[0], rh.ray.dir_y = (float)dir[1], rh.ray.dir_z = (float)dir[2];
        rh.ray.tfar = INFINITY;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        struct RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        rtcIntersect1(rs->rtc, &ctx, &rh);
        prt_ref_surface q;
        const double wo[3] = {-dir[0], -dir[1], -dir[2]};
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ||
            !prt_ref_surface_at(j->ref, rh.hit.primID, rh.hit.u, rh.hit.v, wo, false, &q))
            continue; /* escapes, or a single-sided back face: nothing for either */
        const uint32_t prim = rh.hit.primID, *tri = sc->indices + 3 * (size_t)prim;
        const double *ng = rs->tri_ng + 3 * (size_t)prim;
        const bool back = ng[0] * wo[0] + ng[1] * wo[1] + ng[2] * wo[2] < 0;
        const double bw[3] = {1.0 - rh.hit.u - rh.hit.v, rh.hit.u, rh.hit.v};
        double et[3] = {0, 0, 0}, e[3], se[3];
        const size_t rlen = (size_t)ts->channels * ts->order * ts->order;
        for (int k = 0; k < 3; k++) {
            const float *row = back ? back_row(ts, tri[k]) : NULL;
            for (int c = 0; c < 3; c++)
                et[c] += bw[k] * (row || !j->relight ? transfer_at(ts, row ? row : ts->diffuse + tri[k] * rlen, c, j->coeffs)
                                                     : j->relight[4 * tri[k] + c]);
        }
        prt_reference_point pt = {.rho_d = {1, 1, 1}};
        for (int k = 0; k < 3; k++) {
            pt.p[k] = q.p[k] + rs->centre[k];
            pt.n[k] = q.n[k];
            pt.ng[k] = q.ng[k];
        }
        prt_reference_exit_radiance(j->ref, &pt, pt.n, j->samples, prt_hash_mix64(seed), e, se);
        /* The glossy part: the bake's glossy exit toward the ray's origin
         * against the reference's (its k_s and lobe at q, no diffuse term,
         * toward wo; independent samples). */
        double gt[3] = {0, 0, 0}, ge[3] = {0, 0, 0}, gse[3] = {0, 0, 0};
        const int gl = j->glossy ? glossy_exit_bake(sc, ts, prim, back, bw, dir, j->coeffs, gt) : 0;
        if (gl > 0) {
            prt_reference_point gp = pt;
            for (int c = 0; c < 3; c++) {
                gp.rho_d[c] = 0;
                gp.k_s[c] = q.ks[c];
            }
            gp.phong_s = q.s;
            prt_reference_exit_radiance(j->ref, &gp, wo, j->samples, prt_hash_mix64(seed ^ 0x676c6f7373ull), ge,
                                        gse);
        } else {
            gt[0] = gt[1] = gt[2] = 0;
        }
        double *sm = st + 4 * (size_t)rs->tri_mat[prim];
        for (int c = 0; c < 3; c++) {
            const double xd = q.rho[c] * (et[c] - e[c]), yd = q.rho[c] * e[c], xg = gt[c] - ge[c], yg = ge[c];
            const double x[HIT_PARTS] = {xd + xg, xd, xg}, y[HIT_PARTS] = {yd + yg, yd, yg};
            const double vq = q.rho[c] * q.rho[c] * se[c] * se[c] + gse[c] * gse[c];
            for (int k = 0; k < HIT_PARTS; k++)
                sx[k][c] += x[k], sxx[k][c] += x[k] * x[k], sy[k][c] += y[k], syy[k][c] += y[k] * y[k];
            sm[0] += x[0] * x[0] - vq, sm[1] += y[0] * y[0] - vq, sm[2] += vq;
        }
        sm[3] += 1;
        st[4 * nmat] += back;
        st[4 * nmat + 1] += gl > 0;
        st[4 * nmat + 2] += gl < 0;
    }
    const double K = j->rays;
    for (int k = 0; k < HIT_PARTS; k++)
        for (int c = 0; c < 3; c++) {
            double *ok = out + 12 * k;
            ok[c] = sx[k][c] / K;
            ok[3 + c] = fmax(sxx[k][c] - sx[k][c] * sx[k][c] / K, 0) / (K - 1) / K;
            ok[6 + c] = sy[k][c] / K;
            ok[9 + c] = fmax(syy[k][c] - sy[k][c] * sy[k][c] / K, 0) / (K - 1) / K;
        }
}

/* checked: apply the limit (vertex sampling, where the derived vertex limit
 * rests on it); else print only. glossy: the policy's bounce gathers glossy
 * exit radiance too (glossy-interreflected): the checked quantity is then
 * the whole light the bounce takes from each hit, diffuse plus glossy, and
 * the two parts are printed apart. */
static bool hit_point_check(const prt_scene *sc, const prt_image *env, int order, const prt_transfer *ts,
                            const float *ts_relight, const double *coeffs, const uint8_t *skip,
                            const uint8_t *drawn, double limit, bool checked, bool glossy, prt_error *err)
{
    const double t0 = prt_now_seconds();
    const int rays = hit_env("PRT_TRUTH_HIT_RAYS", HIT_RAYS), samples = hit_env("PRT_TRUTH_HIT_SAMPLES", HIT_SAMPLES);
    const uint32_t nmat = sc->material_count;
    const size_t nst = 4 * (size_t)nmat + HIT_EXTRA;
    prt_reference *ref = NULL;
    prt_reference_params rpar = {.policy = PRT_POLICY_SHADOWED, .env_order = order};
    uint32_t *vs = malloc(sizeof(uint32_t) * (sc->vertex_count + 1));
    const size_t nv = sc->vertex_count / (sc->vertex_count / 400 + 1) + 2;
    double *dvmw = malloc(sizeof(double) * 12 * HIT_PARTS * nv), *stats = calloc(nst * nv, sizeof(double));
    double *part = malloc(sizeof(double) * 12 * nv);
    bool ok = vs && dvmw && stats && part ? prt_reference_create(&ref, sc, env, &rpar, err)
                                          : prt_fail(err, "out of memory");
    const prt_ref_scene *rs = ok ? &ref->scene : NULL;
    if (ok && (rs->triangle_count != sc->triangle_count ||
               memcmp(rs->idx, sc->indices, sizeof(uint32_t) * 3 * (size_t)sc->triangle_count) != 0))
        ok = prt_fail(err, "the reference's triangles are not the scene's");
    /* The glossy part reads the shadowed transfer's glossy matrices (the
     * bake's g_direct): dense, uncompressed. */
    if (ok && glossy && ts->glossy_count > 0 && (!ts->glossy || ts->glossy_cpca))
        ok = prt_fail(err, "hit points: the glossy part needs the shadowed transfer's dense glossy matrices");
    long n = ok ? pick_vertices(sc, skip, drawn, vs) : 0;
    /* The relight output is the transfer's dot product with the light
     * (what transfer_at computes for the back rows). */
    double max_dev = 0, max_val = 0;
    const size_t row = (size_t)ts->channels * ts->order * ts->order;
    /* (Not when PRT_TRUTH_COMPRESS compressed the diffuse rows: the relight
     * output is then the compressed form's, the rows the dense ones.) */
    for (long i = 0; ok && ts_relight && !ts->diffuse_cpca && i < n; i++)
        for (int c = 0; c < 3; c++) {
            double x = transfer_at(ts, ts->diffuse + vs[i] * row, c, coeffs);
            max_dev = fmax(max_dev, fabs(x - ts_relight[4 * (size_t)vs[i] + c]));
            max_val = fmax(max_val, fabs(x));
        }
    if (ok) {
        hit_job job = {sc, ref, ts, ts_relight, coeffs, vs, rays, samples, glossy, dvmw, stats};
        prt_parallel_for(prt_parallel_default_threads(), (size_t)n, hit_vertex, &job, NULL, NULL);
    }
    if (ok) {
        double pm[4 * 64 + 4] = {0}, bh = 0, th = 0, vh = 0, hits = 0, backs = 0, ghits = 0, gmissing = 0;
        for (long i = 0; i < n; i++) {
            const double *st = stats + nst * i;
            for (uint32_t k = 0; k < nmat; k++) {
                bh += st[4 * k], th += st[4 * k + 1], vh += st[4 * k + 2], hits += st[4 * k + 3];
                if (k < 64)
                    for (int q = 0; q < 4; q++)
                        pm[4 * k + q] += st[4 * k + q];
            }
            backs += st[4 * nmat];
            ghits += st[4 * nmat + 1];
            gmissing += st[4 * nmat + 2];
        }
        printf("  bounce hit points: %ld vertices x %d rays, %.0f hits (%.0f on back sides), %d reference samples "
               "each, %.1f s; ", n, rays, hits, backs, samples, prt_now_seconds() - t0);
        if (ts_relight)
            printf("relight = transfer . L within %.2g (of %.3g)\n", max_dev, max_val);
        else
            printf("the shadowed transfer baked beside the policy, dotted with L here\n");
        CHECK(max_dev <= 1e-4 * max_val + 1e-6, "hit points: the relight output is not the transfer's dot "
              "product with the light (%.3g off)", max_dev);
        if (glossy) {
            printf("  glossy part: %.0f hits on glossy triangles (%.1f%% of the hits)", ghits,
                   hits > 0 ? 100 * ghits / hits : 0.0);
            if (gmissing > 0)
                printf(", %.0f on back sides of glossy ones left out (no back matrices in the shadowed transfer)",
                       gmissing);
            printf("\n");
        }
        if (th > 0)
            printf("  at the hit points one by one: rel RMSE %+.4f (reference noise %.4f)\n",
                   copysign(sqrt(fabs(bh) / th), bh), sqrt(vh / th));
        for (uint32_t k = 0; k < nmat && k < 64; k++)
            if (pm[4 * k + 3] > 0 && pm[4 * k + 1] > 0)
                printf("  at hit points on material %u%s (%.0f): rel RMSE %+.4f\n", k,
                       prt_material_is_glossy(&sc->materials[k]) ? ", glossy" : "", pm[4 * k + 3],
                       copysign(sqrt(fabs(pm[4 * k]) / pm[4 * k + 1]), pm[4 * k]));
        prt_noisy_compare c[HIT_PARTS];
        double *d = part, *v = d + 3 * n, *m = v + 3 * n, *w = m + 3 * n;
        for (int k = 0; k < (glossy ? HIT_PARTS : 1); k++) {
            for (long i = 0; i < n; i++)
                for (int ch = 0; ch < 3; ch++) {
                    const double *o = dvmw + 12 * (HIT_PARTS * i + k);
                    d[3 * i + ch] = o[ch];
                    v[3 * i + ch] = o[3 + ch];
                    m[3 * i + ch] = o[6 + ch];
                    w[3 * i + ch] = o[9 + ch];
                }
            hit_measure(n, rays, d, v, m, w, &c[k]);
        }
        /* Diagnostic, printed: each part against its own size; the glossy
         * part's share of the bounce, sqrt(T_glossy / T). */
        if (glossy) {
            const char *name[HIT_PARTS] = {NULL, "diffuse part", "glossy part"};
            for (int k = 1; k < HIT_PARTS; k++)
                if (c[k].sum_t2 > 0)
                    printf("  bounce's %s alone: rel RMSE %+.4f (+2sd: %.4f, resolution %.4f), %.1f%% of the "
                           "bounce\n", name[k], c[k].rel, c[k].rel_upper, c[k].resolution,
                           c[0].sum_t2 > 0 ? 100 * sqrt(c[k].sum_t2 / c[0].sum_t2) : 0.0);
        }
        const char *what = glossy ? "bounce's error (diffuse + glossy), vertices" : "bounce's interpolation error, vertices";
        if (!(c[0].sum_t2 > 0))
            printf("  bounce at the vertices: no bounced light above its noise (nothing to check)\n");
        else if (checked)
            check_measure(what, &c[0], limit, false);
        else
            printf("  %-44s rel RMSE %+.4f (+2sd: %.4f, resolution %.4f; least squares: not checked)\n",
                   what, c[0].rel, c[0].rel_upper, c[0].resolution);
    }
    prt_reference_destroy(&ref);
    free(vs);
    free(dvmw);
    free(stats);
    free(part);
    return ok;
}

/* PRT_TRUTH_CONTRAST: the contrast policy's image (file fc, the same scene)
 * against the checked policy's reference r, rv (spp samples): its error's
 * lower bound, sqrt(max(B - 2 sd, 0) / T) (compare_noisy.h), must exceed the
 * limit, so that a PRT that computed the other policy would fail this case. */
static void check_contrast(prt_gpu *gpu, const prt_file *fc, const prt_image *env, const double *coeffs,
                           const prt_image *r, const prt_image *rv, int spp, double limit)
{
    prt_policy q = fc->transfers[0].policy;
    prt_image a = {0};
    prt_camera cam;
    prt_noisy_compare c;
    prt_error err;
    float *vdiff = malloc(16 * (size_t)fc->scene.vertex_count);
    bool ok = vdiff && render_prt(gpu, fc, q, env, coeffs, &a, &cam, vdiff, &err) &&
              prt_image_compare_noisy(&a, r, rv, spp, &c, &err);
    CHECK(ok, "contrast %s: %s", prt_policy_name(q), vdiff ? err.message : "out of memory");
    if (ok) {
        double lower = sqrt(fmax(c.sum_b2 - 2 * c.sd_b2, 0) / c.sum_t2);
        printf("  contrast: %s's image against this reference: rel RMSE %+.4f (-2sd: %.4f) limit %.4f\n",
               prt_policy_name(q), c.rel, lower, limit);
        CHECK(lower > limit, "contrast: %s is within %.4f of this reference (-2sd), limit %.4f: the case cannot "
              "tell the policies apart", prt_policy_name(q), lower, limit);
    }
    free(vdiff);
    prt_image_free(&a);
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
    bool smooth = false; /* :smooth: @L onto the smooth surface (prt_scene_subdivide_smooth) */
    char *opt = strchr(model, ':');
    if (opt) {
        *opt++ = 0;
        for (char *save = NULL, *tok = strtok_r(opt, ":", &save); tok; tok = strtok_r(NULL, ":", &save)) {
            if (strcmp(tok, "least-squares") == 0)
                fp.fit = PRT_FIT_LEAST_SQUARES;
            else if (strcmp(tok, "smooth") == 0)
                smooth = true;
            else if (strncmp(tok, "adaptive=", 9) == 0)
                fp.adaptive = (float)atof(tok + 9);
            else if (strncmp(tok, "depth=", 6) == 0)
                fp.max_depth = atoi(tok + 6);
            else if (strncmp(tok, "budget=", 7) == 0)
                fp.vertex_budget = (float)atof(tok + 7);
            else if (strncmp(tok, "smoothness=", 11) == 0)
                fp.smoothness = (float)atof(tok + 11);
            else if (strncmp(tok, "levels=", 7) == 0)
                fp.sample_levels = atoi(tok + 7);
            else if (strcmp(tok, "smooth-refine") == 0)
                fp.smooth_refine = true;
            else if (strcmp(tok, "moved-samples") == 0)
                fp.moved_samples = true;
            else if (strncmp(tok, "sample-threshold=", 17) == 0)
                fp.sample_threshold = (float)atof(tok + 17);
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
     * and at the vertices; tests/integration/meson.build derives each. */
    double limit_u = atof(argv[4]), limit_s = atof(argv[5]), limit_v = atof(argv[6]);
    prt_error err;
    /* Every asset resolved before the first check (a missing one skips or fails, test.h). */
    const bool generated = strcmp(model, "default") == 0 || strcmp(model, "sphere-plate") == 0;
    if (!generated)
        prt_test_asset(model);
    for (int e = 7; e < argc; e++)
        prt_test_asset(argv[e]);
    prt_gpu gpu = {0};
    prt_test_gpu_open(&gpu);

    prt_file f = {0};
    bool ok = strcmp(model, "default") == 0        ? prt_scene_build_default(&f.scene, &err)
              : strcmp(model, "sphere-plate") == 0 ? truth_scene_sphere_plate(&f.scene, &err)
                                                   : prt_scene_load_gltf(prt_test_asset(model), &f.scene, &err);
    const char *glossy_env = getenv("PRT_TRUTH_GLOSSY");
    double glossy_ks = 0, glossy_s = 0;
    if (ok && glossy_env && *glossy_env) {
        if (sscanf(glossy_env, "%lf,%lf", &glossy_ks, &glossy_s) == 2 && glossy_ks > 0 && glossy_ks <= 1 &&
            glossy_s >= 0)
            truth_override_glossy(&f.scene, glossy_ks, glossy_s);
        else
            ok = prt_fail(&err, "PRT_TRUTH_GLOSSY: want KS,S with 0 < KS <= 1, S >= 0, got '%s'", glossy_env);
    }
    ok = ok && (smooth ? prt_scene_subdivide_smooth(&f.scene, levels, &err)
                       : prt_scene_subdivide(&f.scene, levels, &err));
    CHECK(ok, "%s", err.message);
    /* PRT_TRUTH_SAMPLES overrides S, for the noise diagnosis (README of the test). */
    const char *s_env = getenv("PRT_TRUTH_SAMPLES");
    int samples = s_env && atoi(s_env) > 0 ? atoi(s_env) : BAKE_SAMPLES;
    prt_transfer transfers[3];
    const char *only_env = getenv("PRT_TRUTH_POLICY"); /* empty: every policy */
    const int only = only_env && *only_env ? prt_policy_parse(only_env) : -1;
    CHECK(!only_env || !*only_env || only >= 0, "PRT_TRUTH_POLICY: unknown policy '%s'", only_env);
    const char *contrast_env = getenv("PRT_TRUTH_CONTRAST");
    const int contrast_parsed = contrast_env && *contrast_env ? prt_policy_parse(contrast_env) : -1;
    CHECK(!contrast_env || !*contrast_env || (contrast_parsed >= 0 && only >= 0 && contrast_parsed != only),
          "PRT_TRUTH_CONTRAST: '%s' must name a policy other than PRT_TRUTH_POLICY's", contrast_env);
    const int contrast = only >= 0 && contrast_parsed != only ? contrast_parsed : -1; /* -1: none */
    /* The bounce hit-point check (hit_point_check) needs the shadowed
     * transfer: a case of an interreflected policy alone, vertex sampled,
     * bakes it too, unchecked (the policies share pass 0's rays, bake.h, so
     * the checked transfers do not change). */
    const bool extra_shadowed = only >= 0 && prt_policy_interreflects((prt_policy)only) &&
                                contrast != PRT_POLICY_SHADOWED && fp.fit == PRT_FIT_VERTEX;
    prt_bake_params bp = {
        .policies = only >= 0 ? PRT_BAKE_POLICY_BIT(only) | (contrast >= 0 ? PRT_BAKE_POLICY_BIT(contrast) : 0) |
                                    (extra_shadowed ? PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED) : 0)
                              : PRT_BAKE_ALL_POLICIES,
        .bounces = 1, .order = order, .samples = samples,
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
    prt_transfer shadowed_extra = {0}; /* extra_shadowed: out of f, for hit_point_check alone */
    if (extra_shadowed) {
        uint32_t k = 0;
        while (transfers[k].policy != PRT_POLICY_SHADOWED)
            k++;
        shadowed_extra = transfers[k];
        for (; k + 1 < f.transfer_count; k++)
            transfers[k] = transfers[k + 1];
        f.transfer_count--;
    }
    /* The contrast policy's transfer renders from a file of its own (same
     * scene); f keeps the checked ones. */
    const uint32_t baked = f.transfer_count;
    prt_file fc = {0};
    if (contrast >= 0) {
        uint32_t k = transfers[0].policy == (prt_policy)contrast ? 0 : 1;
        prt_transfer keep = transfers[1 - k];
        transfers[1] = transfers[k];
        transfers[0] = keep;
        f.transfer_count = 1;
        fc.scene = f.scene;
        fc.transfers = &transfers[1];
        fc.transfer_count = 1;
    }
    const char *c_env = getenv("PRT_TRUTH_COMPRESS");
    int ck = 0, cp = 0;
    if (c_env && sscanf(c_env, "%d,%d", &ck, &cp) == 2 && ck > 0 && cp >= 0) {
        const char *joint = getenv("PRT_TRUTH_COMPRESS_JOINT");
        for (uint32_t k = 0; k < f.transfer_count && ok; k++) {
            prt_compress_params cparams = {.clusters = (uint32_t)ck, .pca = cp};
            if (joint && strcmp(joint, "1") == 0)
                prt_compress_joint_params(&f.scene, &transfers[k], &cparams);
            ok = prt_compress_transfer(&transfers[k], &cparams, NULL, &err);
            CHECK(ok, "compress: %s", err.message);
            if (ok && transfers[k].glossy_cpca)
                printf("%s compressed: K %u, P %u, relative error %.4f\n", prt_policy_name(transfers[k].policy),
                       transfers[k].glossy_cpca->clusters, transfers[k].glossy_cpca->pca,
                       transfers[k].glossy_cpca->rel_error);
        }
    }
    if (glossy_ks > 0)
        printf("materials overridden: k_s %.3f, Phong %.1f, rho_d x %.3f\n", glossy_ks, glossy_s, 1 - glossy_ks);
    printf("%s: %u vertices (%u glossy, %u inside closed geometry, %u of them moved), order %d, S = %d: "
           "bake %.1f s (%llu points traced); fit %s (%.1f s, %d CG iterations), %u vertices in, %u added by "
           "refinement, level-2 samples in %u triangles; reference %d spp at %d x %d\n", model, f.scene.vertex_count, st.glossy_vertices,
           st.buried_points, st.buried_moved, order, samples, st.seconds, (unsigned long long)fst.traced_points,
           prt_fit_name(fp.fit), fst.fit_seconds, fst.cg_iterations, input_vertices, fst.added_vertices,
           fst.dense_triangles, spp, image_size(), image_size());

    for (int e = 7; e < argc; e++) {
        const char *env_path = prt_test_asset(argv[e]);
        prt_image env = {0};
        ok = prt_envmap_load(env_path, &env, &err);
        CHECK(ok, "%s", err.message);
        if (!ok)
            continue;
        double coeffs[3 * PRT_SH_MAX_ORDER * PRT_SH_MAX_ORDER];
        prt_sh_project_latlong(&env, order, coeffs);
        /* The shadowed policy's relight output under this map (it comes
         * before the interreflected ones): what their bounce gathers. */
        float *shadowed_relight = NULL;
        for (int p = 0; p < PRT_POLICY_COUNT; p++) {
            prt_policy policy = (prt_policy)p;
            if (!prt_file_find(&f, policy))
                continue;
            prt_image a = {0}, r = {0}, rv = {0};
            prt_camera cam;
            prt_reference *ref = NULL;
            prt_reference_params rpar = {
                .policy = policy,
                .bounces = prt_policy_interreflects(policy) ? 1 : 0,
                .env_order = order,
            };
            float *vdiff = malloc(16 * (size_t)f.scene.vertex_count);
            double limit = policy == PRT_POLICY_UNSHADOWED ? limit_u : limit_s;
            prt_noisy_compare img, vert;
            int spp_used = 0;
            double var_ratio = 0;
            ok = vdiff && render_prt(&gpu, &f, policy, &env, coeffs, &a, &cam, vdiff, &err) &&
                 prt_reference_create(&ref, &f.scene, &env, &rpar, &err) &&
                 (spp_used = reference_within_bound(ref, &cam, spp, &a, limit, &r, &rv, &img, &var_ratio,
                                                    &err)) > 0;
            CHECK(ok, "%s", err.message);
            const uint8_t *skip = policy == PRT_POLICY_UNSHADOWED ? NULL : buried;
            ok = ok && vertex_error(ref, &f.scene, vdiff, skip, drawn, &vert, &err);
            CHECK(ok, "%s", err.message);
            if (ok) {
                dump(&a, &r, &rv, order, e - 7, policy);
                printf("%s %s order %d %s:\n", model, argv[e], order, prt_policy_name(policy));
                CHECK(img.compared >= 200, "only %ld object pixels compared", img.compared);
                char what[256];
                snprintf(what, sizeof what, "image, reference %d spp", spp_used);
                check_measure(what, &img, limit, true);
                if (contrast >= 0)
                    check_contrast(&gpu, &fc, &env, coeffs, &r, &rv, spp_used, limit);
                /* The noise estimate on this scene: 1 +- 0.03-0.1 (see reference_within_bound);
                 * a factor-of-two error in it would pass or fail cases wrongly. */
                printf("  reference noise estimate: |r1 - r2|^2 / (v1 + v2) = %.3f\n", var_ratio);
                CHECK(var_ratio > 0.75 && var_ratio < 1.33, "the reference's variance is off: ratio %.3f",
                      var_ratio);
                /* Interreflected vertices: a limit derived from the method,
                 * not measured. One bounce at a vertex p is
                 *   E_I(p) = E_S(p) + G(p),  G(p) = 1/pi int_hits rho_q E_S(q) cos dw,
                 * and the bake's G~(p) = 1/S sum over its S rays that hit q of
                 * rho_q E~_S(q), E~_S(q) the shadowed transfer interpolated over
                 * the hit triangle, dotted with L (bake.h). Against the reference:
                 * (1) SH truncation per bounce: none for diffuse bounces. Both
                 *     light every point, hit points included, with the order-N
                 *     L_N, and T_q . L = int L_N V_q cos / pi exactly (L_N lies in
                 *     the span T_q was projected on), so the bake's bounce is the
                 *     reference's bounce under L_N term by term. Glossy-
                 *     interreflected also gathers q's glossy exit radiance toward
                 *     p, H_S(q) = k_s int L_N V_q K_N(R.w) dw, and the bake's
                 *     k_s sum_j f_j Y_j(R) (M_q L)_j is that integral exactly too
                 *     (M_q L is the projection of L_N V_q, and K_N(R.w) =
                 *     sum_j f_j Y_j(R) Y_j(w) lies in the same span): both
                 *     truncate the lobe to K_N at every bounce.
                 * (2) Interpolation at the hit points, E~_S(q) - E_S(q) (and
                 *     H~_S(q) - H_S(q) from the interpolated glossy matrices at
                 *     glossy hits): the same interpolation of the same shadowed
                 *     transfer that the image limit bounds where the camera sees
                 *     it.
                 * (3) Noise: G~ uses the direct term's S stratified rays, and B
                 *     counts the bake's noise as error for either policy.
                 * With e_S = ||dE_S|| / ||E_S|| (the shadowed vertex check, <=
                 * limit_v) and e_G = ||dG|| / ||G|| (interpolation and noise,
                 * <= the image limit by (2)), Minkowski's inequality gives
                 *   e_I = ||dE_S + dG|| / ||E_I|| <= s e_S + g e_G,
                 *   s = ||E_S|| / ||E_I||, g = ||G|| / ||E_I||  (1 <= s + g, and
                 *   <= sqrt 2 where E_S and G are non-negative),
                 * so the limit is s limit_v + g limit, s and g from the
                 * reference (bounce_shares). The image check bounds (2) only
                 * where the camera looks; a vertex whose bounce comes from
                 * hidden surfaces (the default scene's thin plate: its
                 * underside gathers from the floor beneath it, whose triangles
                 * interpolate across the plate's contact shadow: +3.3% over its
                 * 22 vertices at order 3, 2026-12-17) would carry their error
                 * unbounded, so hit_point_check measures e_G's interpolation
                 * part itself at the bounce's own hit points, against the
                 * same image limit: the diffuse part for interreflected, the
                 * diffuse plus the glossy part (at glossy hits, toward the
                 * ray's origin) for glossy-interreflected, i.e. all that G~
                 * gathers in one bounce. Not covered: the bake's noise (3),
                 * which the vertex check itself counts, and the back sides of
                 * double-sided glossy materials (the shadowed transfer keeps
                 * no back matrices; such hits are counted and left out of
                 * the glossy part, none in the CI cases). This replaces a
                 * fixed +0.5% that came from measurement. */
                double lv = limit_v;
                if (prt_policy_interreflects(policy)) {
                    double s_share = 1, g_share = 0;
                    ok = bounce_shares(&f.scene, &env, order, skip, drawn, ref, &s_share, &g_share, &err);
                    CHECK(ok, "%s", err.message);
                    /* s + g >= 1 exactly (||E_I|| <= ||E_S|| + ||G||); the
                     * estimates' noise must not make the limit stricter. */
                    lv = fmax(limit_v, s_share * limit_v + g_share * limit);
                    printf("  interreflected vertex limit: s %.3f x %.4f + g %.3f x %.4f = %.4f\n", s_share,
                           limit_v, g_share, limit, lv);
                    /* Premise (2) at the bounce's own hit points, seen or
                     * not (hit_point_check): checked where the vertex limit
                     * uses it (vertex sampling; a least-squares bake gathers
                     * from its sample mesh, not from the fitted values
                     * measured here). Needs the shadowed transfer, baked by
                     * every-policy cases (not by PRT_TRUTH_POLICY alone). */
                    const prt_transfer *ts = extra_shadowed ? &shadowed_extra : prt_file_find(&f, PRT_POLICY_SHADOWED);
                    if (ts && (shadowed_relight || extra_shadowed)) {
                        ok = hit_point_check(&f.scene, &env, order, ts, shadowed_relight, coeffs, skip, drawn,
                                             limit, fp.fit == PRT_FIT_VERTEX,
                                             policy == PRT_POLICY_GLOSSY_INTERREFLECTED, &err);
                        CHECK(ok, "%s", err.message);
                    } else {
                        printf("  bounce hit points: not checked (no shadowed transfer in this bake)\n");
                    }
                }
                /* A least-squares fit moves the vertex values off the
                 * vertices' own transfer on purpose (to fit the triangles'
                 * insides): the vertex check is printed, not checked. */
                snprintf(what, sizeof what, "at vertices, diffuse only");
                if (fp.fit == PRT_FIT_VERTEX)
                    check_measure(what, &vert, lv, false);
                else
                    printf("  %-44s rel RMSE %+.4f (+2sd: %.4f; least squares: not checked)\n", what, vert.rel,
                           vert.rel_upper);
                if (policy == PRT_POLICY_UNSHADOWED && fp.fit == PRT_FIT_VERTEX) {
                    ok = full_map_check(&f.scene, &env, argv[e], order, vdiff, drawn, limit_v, &err);
                    CHECK(ok, "%s", err.message);
                }
            }
            if (policy == PRT_POLICY_SHADOWED && ok) {
                free(shadowed_relight);
                shadowed_relight = vdiff;
                vdiff = NULL;
            }
            free(vdiff);
            prt_reference_destroy(&ref);
            prt_image_free(&a);
            prt_image_free(&r);
            prt_image_free(&rv);
        }
        free(shadowed_relight);
        prt_image_free(&env);
    }
    for (uint32_t i = 0; i < baked; i++)
        prt_transfer_free(&transfers[i]);
    prt_transfer_free(&shadowed_extra);
    free(buried);
    free(drawn);
    f.transfers = NULL;
    f.transfer_count = 0;
    prt_file_free(&f);
    prt_test_gpu_close(&gpu);
    return prt_test_end("prt_truth");
}
