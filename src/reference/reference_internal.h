/* Shared by the files of the reference path tracer; not part of the public
 * API. Who owns what:
 *   ref_scene.c       the object's lifecycle, the Embree scene, the geometry,
 *                     materials and textures, shading data at a hit
 *   ref_light.c       the environment light: its sampling tables, the SH
 *                     lighting of env_order and of the control variate, lookups
 *   env_sample.c      the alias-table distribution over a lat-long map
 *   ref_integrator.c  paths: camera and secondary rays, the MIS estimators
 *   ref_render.c      the image: threads, progressive passes
 * Everything is in the local frame: world positions minus the scene centre
 * (object rotation applied), world directions. */
#ifndef PRT_REFERENCE_INTERNAL_H
#define PRT_REFERENCE_INTERNAL_H

#include <embree3/rtcore.h>
#include <math.h>
#include <stdatomic.h>

#include "reference/env_sample.h"
#include "reference/reference.h"
#include "sh/sh.h"

typedef struct prt_ref_texture {
    int width, height;
    float *rgb; /* linear (sRGB-decoded), 3 channels */
    double average[3]; /* prt_texture.average (linear) */
} prt_ref_texture;

/* The scene (ref_scene.c): Embree's, and the copy shading reads. */
typedef struct prt_ref_scene {
    RTCDevice device;
    RTCScene rtc;
    _Atomic int embree_failed;
    char embree_error[256];

    /* Geometry in the local frame: world minus centre, object rotation applied. */
    uint32_t vertex_count, triangle_count;
    const float *pos;        /* Embree's vertex buffer */
    const uint32_t *idx;     /* Embree's index buffer */
    float *nrm;              /* 3 per vertex, unit (NULL: geometric normals) */
    float *uv;               /* 2 per vertex or NULL */
    float *col;              /* 4 per vertex or NULL */
    double *tri_ng;          /* 3 per triangle, unit (zero for degenerate ones) */
    uint32_t *tri_mat;
    uint32_t material_count;
    prt_material *materials;
    uint32_t texture_count;
    prt_ref_texture *textures;
    double centre[3];        /* world position of the local origin */
    double radius, offset;
} prt_ref_scene;

/* What the paths estimate, and how (from prt_reference_params). */
typedef struct prt_ref_options {
    prt_policy policy;
    int bounces;
    prt_reference_sampling sampling;
    bool indirect_texture_average;
} prt_ref_options;

struct prt_reference {
    prt_ref_scene scene;
    prt_ref_options opt;

    /* The environment light (ref_light.c). An anonymous member, its fields
     * read as ref->env, ref->sh, ...: the tests read ref->sh. */
    struct {
        prt_env_dist env;    /* the full map and its sampling table (map frame) */
        double env_rot[9], env_rot_inv[9]; /* map frame -> world, world -> map frame */
        /* env_order > 0: L_N, order-N coefficients of the map, replaces it in
         * lighting (order 0: the full map itself). */
        int order;
        double sh[3 * PRT_SH_MAX_COEFFS]; /* [3 i + channel], map frame */
        double cosine_factors[PRT_SH_MAX_ORDER]; /* zonal factors of max(cos, 0) / pi */
        double *kernel;      /* material_count * order Phong factors */
        prt_env_dist sh_dist; /* sampling table of |L_N| (map frame) */
        /* Control variate of the full-map estimator (order 0: none): the same
         * for the clamped map, at its own order. */
        struct {
            int order;
            double sh[3 * PRT_SH_MAX_COEFFS];
            double cosine[PRT_SH_MAX_ORDER];
            double *kernel;
        } cv;
    };
};

/* A shading point in the local frame. */
typedef struct prt_ref_surface {
    double p[3], n[3], ng[3];
    double rho[3], ks[3];
    double s;
    const double *kernel;    /* env_order > 0: the material's zonal factors */
    const double *cv_kernel; /* cv.order > 0: the same at the control variate's order */
} prt_ref_surface;

/* Counter-based RNG: splitmix64 stepping, seeded from (seed, pixel, sample). */
typedef struct prt_ref_rng {
    uint64_t state;
} prt_ref_rng;

static inline uint64_t prt_ref_mix64(uint64_t z)
{
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static inline prt_ref_rng prt_ref_rng_seed(uint64_t seed, uint64_t stream, uint64_t index)
{
    uint64_t h = prt_ref_mix64(seed + 0x9E3779B97F4A7C15ull);
    h = prt_ref_mix64(h ^ (stream + 0x632BE59BD9B4E019ull));
    h = prt_ref_mix64(h ^ (index + 0x8CB92BA72F3D8DD7ull));
    return (prt_ref_rng){h};
}

/* Uniform double in [0, 1) with 53 random bits. */
static inline double prt_ref_rand(prt_ref_rng *r)
{
    r->state += 0x9E3779B97F4A7C15ull;
    return (double)(prt_ref_mix64(r->state) >> 11) * 0x1.0p-53;
}

static inline double prt_ref_dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline double prt_ref_max3(const double a[3])
{
    return fmax(a[0], fmax(a[1], a[2]));
}

static inline bool prt_ref_normalize3(double v[3])
{
    double l = sqrt(prt_ref_dot3(v, v));
    if (!(l > 0) || !isfinite(l))
        return false;
    for (int i = 0; i < 3; i++)
        v[i] /= l;
    return true;
}

/* ---- ref_scene.c ---- */

/* Fills s for a hit on triangle prim at barycentrics (u, v), seen from
 * direction wo (unit, from the hit toward the ray origin); primary: a camera
 * hit (secondary hits may use the texture's average, see params). Returns
 * false for a back face of a single-sided material. */
bool prt_ref_surface_at(const prt_reference *ref, unsigned prim, double bu, double bv,
                        const double wo[3], bool primary, prt_ref_surface *s);

/* ---- ref_light.c ---- */

/* Sets up the light from the map and the params (after the scene: the
 * zonal kernels are per material). On failure the caller destroys ref. */
bool prt_ref_light_build(prt_reference *ref, const prt_image *env,
                         const prt_reference_params *params, prt_error *err);
void prt_ref_light_free(prt_reference *ref);
/* The environment's radiance toward w (local = world directions). */
void prt_ref_env(const prt_reference *ref, const double w[3], bool lighting, double out[3]);
/* Density per solid angle of the environment-sampling strategy at world w. */
double prt_ref_env_pdf(const prt_reference *ref, const double w[3]);
/* The control variate's radiance toward world w (cv.order > 0). */
void prt_ref_cv_env(const prt_reference *ref, const double w[3], double out[3]);
/* sum_l f_l sum_m c_lm Y_lm(E^-1 d) at world direction d (see ref_light.c). */
void prt_ref_sh_expand(const prt_reference *ref, int order, const double *coeffs,
                       const double *f, const double d[3], double out[3]);
/* The order-N zonal factors of the Phong lobe with exponent s (a mirror's
 * factors are all 1). */
void prt_ref_phong_factors(int order, double s, double *factors);

/* ---- ref_integrator.c ---- */

/* Exit radiance at s toward v (NULL: the diffuse part only, any direction),
 * with `bounces` indirect bounces left. */
void prt_ref_shade(const prt_reference *ref, const prt_ref_surface *s, const double *v,
                   int bounces, prt_ref_rng *rng, double out[3]);
/* Radiance along the camera ray from org (local frame) along unit dir: the
 * surface it sees (single-sided back faces are passed through), else the map
 * itself. Returns whether it hit geometry. */
bool prt_ref_camera_radiance(const prt_reference *ref, const double org[3], const double dir[3],
                             prt_ref_rng *rng, double out[3]);

#endif
