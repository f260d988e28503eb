/* Shared between reference.c (scene, Embree, render loop) and integrator.c
 * (shading). Not part of the public API. */
#ifndef PRT_REFERENCE_INTERNAL_H
#define PRT_REFERENCE_INTERNAL_H

#include <embree3/rtcore.h>
#include <stdatomic.h>

#include "reference/env_sample.h"
#include "reference/reference.h"
#include "sh/sh.h"

typedef struct prt_ref_texture {
    int width, height;
    float *rgb; /* linear (sRGB-decoded), 3 channels */
    double average[3]; /* prt_texture.average (linear) */
} prt_ref_texture;

struct prt_reference {
    RTCDevice device;
    RTCScene rtc_scene;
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
    double *kernel;          /* env_order > 0: material_count * order Phong factors */
    uint32_t texture_count;
    prt_ref_texture *textures;
    double centre[3];        /* world position of the local origin */
    double radius, offset;

    prt_env_dist env;
    double env_rot[9], env_rot_inv[9]; /* map frame -> world, world -> map frame */
    prt_policy policy;
    int bounces;
    prt_reference_sampling sampling;
    bool indirect_texture_average;
    int order;               /* 0: the full map */
    double sh[3 * PRT_SH_MAX_COEFFS];
    double cosine_factors[PRT_SH_MAX_ORDER]; /* zonal factors of max(cos, 0) / pi */
};

/* A shading point in the local frame. */
typedef struct prt_ref_surface {
    double p[3], n[3], ng[3];
    double rho[3], ks[3];
    double s;
    const double *kernel;    /* env_order > 0: the material's zonal factors */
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

/* Camera rays skip single-sided back faces (intersection-context filter). */
typedef struct prt_ref_camera_context {
    struct RTCIntersectContext ctx; /* first member: Embree passes &ctx back */
    const struct prt_reference *ref;
} prt_ref_camera_context;

/* Fills s for a hit on triangle prim at barycentrics (u, v), seen from
 * direction wo (unit, from the hit toward the ray origin); primary: a camera
 * hit (secondary hits may use the texture's average, see params). Returns
 * false for a back face of a single-sided material. */
bool prt_ref_surface_at(const prt_reference *ref, unsigned prim, double bu, double bv,
                        const double wo[3], bool primary, prt_ref_surface *s);
/* The environment's radiance toward w (local = world directions). */
void prt_ref_env(const prt_reference *ref, const double w[3], bool lighting, double out[3]);
/* Density per solid angle of the environment-sampling strategy at world w. */
double prt_ref_env_pdf(const prt_reference *ref, const double w[3]);
/* The order-N zonal factors of the Phong lobe with exponent s (a mirror's
 * factors are all 1). */
void prt_ref_phong_factors(int order, double s, double *factors);
/* Exit radiance at s toward v (NULL: the diffuse part only, any direction),
 * with `bounces` indirect bounces left. */
void prt_ref_shade(const prt_reference *ref, const prt_ref_surface *s, const double *v,
                   int bounces, prt_ref_rng *rng, double out[3]);

#endif
