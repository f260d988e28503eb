/* The transfer bake (CONVENTIONS.md "Shading model", prtfile/transfer.h).
 *
 * One Embree 3 scene of the whole model, re-centred on its bounding box so
 * that translated models keep their float precision. Every vertex casts S
 * rays over the hemisphere of its normal: Hammersley points with a per-vertex
 * Cranley-Patterson shift from a hash of (seed, vertex), cosine-weighted for
 * vertices of diffuse-only materials, uniform over the hemisphere for
 * vertices of glossy materials (their matrices have no cosine factor). The
 * result depends only on the scene, order, samples and seed: never on the
 * thread count.
 *
 * Directions below a vertex's tangent plane carry no light for either policy
 * (the surface itself is there). Ray origins move off the surface by
 * eps (n + t), t the unit vector towards the centroid of the adjacent
 * triangle best aligned with n (so rays from edges and corners of closed
 * rooms start inside the room), eps = min(1e-5 x scene extent, 1e-2 x the
 * vertex's shortest edge) + 32 FLT_EPSILON x |re-centred position|.
 *
 * Monte Carlo error: diffuse_stderr / glossy_stderr are the iid sample
 * variance estimate of each entry's standard error, RMS over entries, on an
 * evenly spaced subset of at most 512 vertices (128 glossy ones) whose rays
 * are traced again. The stratified samples make the actual error smaller
 * (by 10x to 80x for smooth integrands in the tests), so it is an upper
 * estimate.
 *
 * Interreflection is gathered bounce by bounce: the hits of pass 0 are kept
 * (triangle id + back-face bit, 2 x uint16 barycentrics: 8 bytes) within a
 * memory budget, and each bounce interpolates the previous bounce's exit
 * transfer (rho_d x vertex colour x texture average x T) at each hit. Hits on
 * the back face of a double-sided material see that vertex's back side,
 * baked as an extra point with the flipped normal; back faces of
 * single-sided materials block light and reflect none (a single-sided
 * surface is the boundary of a closed object whose inside is unlit). Beyond
 * the hit budget, a bounce traces the rays again (same rays, same result).
 *
 * Glossy interreflection (policy glossy-interreflected, bake_glossy.c): as
 * interreflected, but the light leaving a hit point q toward the gatherer
 * is q's whole exit radiance, its diffuse part plus the glossy part
 * k_s sum_j f_j Y_j(R_q) M_q[j, :] (M_q q's matrix of the previous bounce
 * interpolated over the hit triangle, R_q the gatherer's ray direction
 * mirrored about q's interpolated normal, f_j the Phong lobe's zonal factors
 * at the bake's order): glossy-to-diffuse and glossy-to-glossy paths. Every
 * glossy point carries its matrix through every bounce (3 x N^4 per hit on a
 * glossy triangle), including the back sides of double-sided glossy
 * materials, which then sample uniformly like the front (so in a bake of
 * both policies the interreflected transfer of those back sides differs by
 * noise from an interreflected-only bake). Without glossy materials it is
 * interreflected, bit for bit, at the same cost (baked with interreflected it
 * is then a copy); with glossy materials, baked with interreflected, it
 * shares pass 0 and runs its own bounces.
 *
 * Buried points (bake_buried.c): interpenetrating parts (a spout pushed into
 * a body) leave vertices inside another closed object, whose dark transfer
 * would bleed over the visible parts of their triangles. Before tracing,
 * every point casts 8 probe rays (uniform, closest hit), and 32 where 3 of
 * those end on back faces of single-sided materials: with more than half of
 * the 32 on such back faces the point is buried. A buried point is then
 * baked at the nearest point outside along its edges to visible neighbours
 * (bisection to 1/256 of the edge on 8 probe rays a step, origin and normal
 * interpolated like the surface), so its vertex carries the light just
 * outside the junction. A buried point with no visible neighbour takes,
 * after each pass, the mean of its one-ring's rows, ring by ring outwards; a
 * closed part wholly inside another keeps its own rows, but what it gathers
 * in a bounce from filled surfaces inside is not zero (invisible either way).
 * Other points gather from the moved and filled rows like any others.
 * Unshadowed transfer ignores geometry and is kept.
 *
 * Memory bound (bytes): Embree BVH (about 100 per triangle) + vertex rings
 * (24 per triangle + 4 per vertex, only when some point is buried) + transfers out
 * + per bake point 4 N^2 (1 + 2 x 3 for interreflection) + S / 8 (hit mask)
 * + stored hits min(8 x hits, hit_memory)
 * + glossy-interreflected: per glossy point (front and back sides) 4 N^2 x
 * (N^2 + 2 x 3 x N^2 rounded up to 8). */
#ifndef PRT_BAKE_BAKE_H
#define PRT_BAKE_BAKE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "prtfile/transfer.h"
#include "core/error.h"
#include "scene/scene.h"

#define PRT_BAKE_MIN_ORDER 1
#define PRT_BAKE_MAX_ORDER 8
#define PRT_BAKE_DEFAULT_ORDER 3
#define PRT_BAKE_DEFAULT_SAMPLES 256
#define PRT_BAKE_MAX_SAMPLES 1048576
#define PRT_BAKE_DEFAULT_BOUNCES 2
#define PRT_BAKE_MAX_BOUNCES 1000
#define PRT_BAKE_DEFAULT_HIT_MEMORY ((size_t)512 << 20)

/* Bit of a policy in prt_bake_params.policies. */
#define PRT_BAKE_POLICY_BIT(p) (1u << (unsigned)(p))
/* Unshadowed, shadowed and interreflected: the policies of diffuse bounces. */
#define PRT_BAKE_ALL_POLICIES 7u
/* Every policy bit, glossy-interreflected included. */
#define PRT_BAKE_POLICY_MASK 15u

/* Progress of a running bake, reported about five times a second from the
 * thread that called prt_bake. */
typedef struct prt_bake_progress {
    double fraction;        /* 0 .. 1 of the estimated work */
    uint64_t rays;          /* rays traced so far */
    double seconds;         /* since prt_bake started */
    const char *stage;      /* "trace", "bounce 2/3", "error estimate" */
} prt_bake_progress;

/* Reuse (the fitted bake's refinement rounds, bake_fitted.c): a bake may
 * take some of its points from an earlier bake of the same scene surface
 * and parameters instead of tracing them: a point of this bake with the
 * same position, normal and material as an earlier one (the refined mesh
 * keeps the earlier sample mesh's vertices and midpoints, bit for bit)
 * gets the earlier bake's rows for every policy, its buried state and,
 * for the bounces of the other points, its interreflected transfer after
 * each bounce. Those rows were baked in the earlier mesh: ray offsets
 * towards its triangles, rays from the hash of its index, and the bounces
 * gathered over its vertices; an estimate of the same transfer, not the
 * bits a full bake of this mesh gives. Not with glossy-interreflected
 * (its chain's matrices per bounce are not recorded). */
typedef struct prt_bake_record {
    uint32_t policies;      /* the bake's policy bits (0 resolved to shadowed) */
    int order, samples, bounces;
    uint32_t vertex_count, point_count;
    uint8_t *state;         /* point_count: 0, 1 buried and filled, 2 buried and moved */
    int32_t *back_point;    /* vertex_count: the back side's point or -1 */
    float *shadowed;        /* point_count x N^2 shadowed rows (with interreflection, or
                               shadowed with back sides), else NULL */
    float *bounce;          /* (bounces - 1) x point_count x 3 N^2: interreflected transfer
                               after bounce 1 .. bounces - 1, or NULL */
    float *moved;           /* point_count x 6: a moved point's ray origin (re-centred on
                               center) and normal, where the error estimate traces it */
    float center[3];
} prt_bake_record;

typedef struct prt_bake_reuse {
    const prt_bake_record *record;  /* the earlier bake's */
    const prt_transfer *t;          /* its outputs (prt_bake's out) */
    const int32_t *from;            /* per vertex of this bake: the earlier vertex it is, or -1 */
} prt_bake_reuse;

void prt_bake_record_free(prt_bake_record *r);

/* Zero means "default" everywhere. */
typedef struct prt_bake_params {
    uint32_t policies;      /* PRT_BAKE_POLICY_BIT per transfer; 0 = shadowed */
    int bounces;            /* interreflected policies: 1 .. PRT_BAKE_MAX_BOUNCES */
    int order;              /* PRT_BAKE_MIN_ORDER .. PRT_BAKE_MAX_ORDER */
    int samples;            /* directions per vertex, 1 .. PRT_BAKE_MAX_SAMPLES */
    int threads;            /* 0 = every online CPU */
    uint32_t seed;
    size_t hit_memory;      /* bytes of stored hits; 0 = PRT_BAKE_DEFAULT_HIT_MEMORY */
    void (*progress)(void *user, const prt_bake_progress *p); /* may be NULL */
    void *progress_user;
    uint8_t *buried;        /* optional output, vertex_count entries: 0, or the front
                               side was buried: 1 filled from neighbours, 2 moved */
    const prt_bake_reuse *reuse; /* optional: points taken from an earlier bake (above) */
    prt_bake_record *record; /* optional output: what a later bake needs to reuse this one's
                                points (prt_bake_record_free) */
} prt_bake_params;

typedef struct prt_bake_stats {
    uint64_t rays;          /* rays traced, all passes */
    double seconds;         /* wall clock of the whole bake, BVH build included */
    double build_seconds;   /* Embree BVH build */
    double rays_per_second; /* rays / seconds */
    uint32_t bake_points;   /* vertices + back sides of double-sided vertices */
    uint32_t glossy_vertices;
    size_t hit_bytes;       /* stored hits and masks */
    bool retraced;          /* the hit budget was too small: some bounces re-traced */
    int threads;
    uint32_t buried_points; /* bake points found inside closed geometry */
    uint32_t buried_moved;  /* of those, baked at the nearest visible point of an edge instead */
    uint32_t loose_vertices; /* vertices of no triangle: not baked, zero transfer */
    uint32_t reused_points; /* bake points taken from an earlier bake (params.reuse), not traced */
} prt_bake_stats;

/* Number of transfers prt_bake fills for these params (bits set, >= 1). */
int prt_bake_policy_count(const prt_bake_params *params);

/* Bakes every policy in params->policies, in enum order (unshadowed,
 * shadowed, interreflected, glossy-interreflected), into
 * out[0 .. prt_bake_policy_count - 1]; the caller owns them
 * (prt_transfer_free). The traced policies share pass 0's rays and hits;
 * each interreflected policy runs its own bounces. On failure out is zeroed and err says why ("bake: ..."); the
 * scene is never modified. stats may be NULL. */
bool prt_bake(const prt_scene *scene, const prt_bake_params *params, prt_transfer *out,
              prt_bake_stats *stats, prt_error *err);

/* Benchmark baseline: the rays a shadowed bake casts from every vertex (same
 * origins and directions), traced with bare rtcOccluded1 calls on
 * params->threads threads in the same Embree scene set-up, in `rounds`
 * rounds (round k: vertices k, k + rounds, ...; each round's rays generated
 * before its timing, so that the stored rays stay 1/rounds of them).
 * Reports the rays traced, the wall-clock seconds of the tracing alone and
 * the CPU seconds of the tracing threads (robust against other processes
 * sharing the cores), summed over the rounds. */
bool prt_bake_bare_occlusion(const prt_scene *scene, const prt_bake_params *params, uint32_t rounds,
                             uint64_t *rays, double *seconds, double *cpu_seconds, prt_error *err);

#endif
