/* The reference path tracer: Monte Carlo ground truth for the shading model
 * of CONVENTIONS.md ("Shading model"), with no spherical harmonics unless
 * asked for (env_order).
 *
 * Exit radiance at p with shading normal n toward the eye along v:
 *   L = rho_d / pi * int L_in max(n.w, 0) dw + k_s * int L_in P_s(R.w) dw,
 *   R = 2 (n.v) n - v,  P_s(t) = (s + 1) / (2 pi) max(t, 0)^s.
 * Incident radiance by policy: unshadowed (the environment where n.w > 0),
 * shadowed (the environment where n.w > 0 and the ray escapes), interreflected
 * with B bounces (shadowed, plus where the ray hits q the DIFFUSE radiance
 * leaving q computed with B - 1 bounces), glossy-interreflected (the same
 * with q's whole exit radiance toward the ray's origin, glossy lobe included:
 * at q the lobe is sampled as at a camera hit, and with env_order its
 * zonal truncation K_N applies at every bounce, as in the bake). Directions below the shading
 * normal's horizon (n.w <= 0) receive nothing under every policy: the surface
 * occludes itself, which is also what the glossy lobe's tail below the
 * horizon sees.
 *
 * Estimators: the environment (the full-resolution map, nearest-texel
 * lookup, so exactly the piecewise-constant function the SH projection sums)
 * is importance-sampled by luminance times pixel solid angle; it is combined
 * by multiple importance sampling (power heuristic, beta = 2) with
 * cosine-weighted hemisphere sampling for the diffuse term and Phong-lobe
 * sampling about R for the glossy term; indirect light is gathered by the
 * lobe samples only. Optionally a control variate takes the smooth part of
 * the sky out of the sampling: the exact SH convolution of a clamped
 * low-order projection of the map, plus MIS estimates of the difference.
 * Every sample is seeded from (seed, pixel, sample index)
 * alone, so images do not depend on the thread count or the pass split.
 *
 * Geometry is rebased to the bounding-box centre (in double) before Embree
 * sees it, and rays leave surfaces offset by PRT_REFERENCE_OFFSET times the
 * bounding radius along the geometric normal: robust from millimetre to
 * kilometre scenes and far from the origin. */
#ifndef PRT_REFERENCE_REFERENCE_H
#define PRT_REFERENCE_REFERENCE_H

#include <stdbool.h>
#include <stdint.h>

#include "prtfile/transfer.h"
#include "core/camera.h"
#include "core/error.h"
#include "image/image.h"
#include "scene/scene.h"

/* The full-map estimator's optional control variate: the SH projection of
 * the map with texel luminance clamped to this many times the mean. */
#define PRT_REFERENCE_CV_CLAMP 4.0
/* Ray offset, relative to the scene's bounding radius. */
#define PRT_REFERENCE_OFFSET 1e-5
/* Phong exponents above this are treated as a perfect mirror (P_s a delta at R). */
#define PRT_REFERENCE_MIRROR_S 1e7

/* Which strategies estimate the environment's direct light. MIS is the
 * default; the single strategies exist so tests can check they agree. Lobe
 * only is unbiased for every environment; env only is unbiased for direct
 * light (indirect light always comes from lobe samples). */
typedef enum prt_reference_sampling {
    PRT_REFERENCE_SAMPLE_MIS = 0,
    PRT_REFERENCE_SAMPLE_ENV,
    PRT_REFERENCE_SAMPLE_LOBE,
} prt_reference_sampling;

/* Zero means default for every field. */
typedef struct prt_reference_params {
    prt_policy policy;        /* default unshadowed (0) */
    int bounces;              /* interreflected policies: B >= 0 (0 = shadowed); default 0 */
    /* > 0: light with the order-N SH reconstruction of the (rotated) map and
     * truncate the glossy lobe to its order-N zonal expansion K_N (see
     * prt_reference_create). */
    int env_order;
    /* Rotations (row-major 3x3, NULL = identity). Environment: L'(w) =
     * L(R^-1 w). Object: the geometry turns by R about its bounding-box centre
     * in world space; the camera and the environment stay. */
    const double *rotate_env;
    const double *rotate_object;
    prt_reference_sampling sampling;
    /* Interreflected light leaving a textured point q uses the texture's
     * average colour instead of the texel at q's UV: what the bake does
     * (exact per-pixel texturing stays on camera hits). Default false. */
    bool indirect_texture_average;
    /* Full map with MIS: order of the control variate, 0 = none (default).
     * It takes 20-30% off the noise of open scenes under skies and adds noise
     * in enclosed ones (where the unoccluded integral it subtracts is mostly
     * blocked), so it is opt-in. */
    int control_variate_order;
    int build_threads;        /* Embree BVH build threads, 0 = all */
} prt_reference_params;

typedef struct prt_reference prt_reference;

/* Builds the Embree scene and the environment's sampling distribution.
 * scene: the loaded scene (materials' derived fields rho_d, k_s, phong_s are
 * used, and the textures); it is copied, the caller may free it afterwards.
 * env: a validated 3-channel lat-long map (prt_envmap_load); copied too.
 * With env_order > 0 the map's order-N coefficients L_i (computed here, not
 * by the SH library, so the two check each other) replace the map in
 * lighting (L_N(w) = sum L_i Y_i(w), signed). A signed function cannot be
 * importance-sampled by its magnitude, so the unoccluded integrals are taken
 * exactly as SH convolutions (sum f_l L_lm Y_lm at n for diffuse, at R for
 * the glossy k_s int L_in(w) K_N(R.w) dw over the whole sphere) and Monte
 * Carlo only estimates what occlusion, the horizon and indirect light change
 * (a control variate): cosine samples for diffuse, a 50/50 mixture of uniform
 * sphere and Phong-lobe samples for glossy (K_N is non-zero everywhere).
 * The background always shows the map itself. */
bool prt_reference_create(prt_reference **out, const prt_scene *scene, const prt_image *env,
                          const prt_reference_params *params, prt_error *err);
/* Accepts NULL and *ref == NULL; sets *ref to NULL. */
void prt_reference_destroy(prt_reference **ref);

/* Scene extent: the bounding-sphere radius the ray offsets are scaled by. */
double prt_reference_scene_radius(const prt_reference *ref);

/* A surface point for prt_reference_exit_radiance, in world space. */
typedef struct prt_reference_point {
    double p[3];
    double n[3];          /* shading normal, unit */
    double ng[3];         /* geometric normal, unit, on the viewer's side */
    double rho_d[3];      /* diffuse albedo (texture and vertex colour applied) */
    double k_s[3];
    double phong_s;
} prt_reference_point;

/* Estimates the exit radiance at a point toward v (unit, pointing from the
 * point to the eye) with `samples` independent samples seeded by `seed`:
 * mean[c] and its standard error stderr_out[c] (may be NULL). Thread-safe. */
void prt_reference_exit_radiance(const prt_reference *ref, const prt_reference_point *pt,
                                 const double v[3], int samples, uint64_t seed, double mean[3],
                                 double stderr_out[3]);

/* The environment's radiance toward direction w (world space, after the
 * environment rotation; nearest texel; the SH reconstruction with env_order). */
void prt_reference_env_radiance(const prt_reference *ref, const double w[3], double out[3]);

/* Called after each pass with the image so far (RGBA, alpha = coverage) and
 * the samples per pixel it holds; return false to stop early. */
typedef bool (*prt_reference_pass_fn)(void *user, const prt_image *img, int spp_done);
/* Called on the thread that called prt_reference_render, about five times a
 * second, with the fraction done. */
typedef void (*prt_reference_progress_fn)(void *user, double fraction);

typedef struct prt_reference_render_params {
    int spp;                  /* samples per pixel, default 64 */
    int pass_spp;             /* samples per pass, default max(1, spp / 8) */
    int threads;              /* 0 = all cores */
    uint64_t seed;
    /* true: every primary ray through the pixel centre (what a rasteriser
     * without multisampling shows; coverage is then 0 or 1); false: jittered
     * over the pixel (a box-filtered, antialiased image). */
    bool pixel_centers;
    prt_reference_pass_fn on_pass;
    prt_reference_progress_fn on_progress;
    void *user;
    /* Optional (NULL = not wanted): allocated and filled like out, RGB = the
     * variance of each pixel's mean radiance (the unbiased sample variance of
     * its samples over their count, every sample being independent), A = 0.
     * It is the noise of the image itself, for tests that take it out. */
    prt_image *variance_out;
} prt_reference_render_params;

/* Renders through cam (prt_camera_ray, pixel centres at +0.5) into out, which
 * this allocates: RGBA float, RGB = the pixel's mean radiance (the
 * environment where primary rays miss), A = the fraction of its samples that
 * hit geometry. Single-sided back faces are invisible to primary rays (they
 * pass through, as with back-face culling) but block and emit nothing for
 * secondary rays. */
bool prt_reference_render(const prt_reference *ref, const prt_camera *cam,
                          const prt_reference_render_params *params, prt_image *out,
                          prt_error *err);

#endif
