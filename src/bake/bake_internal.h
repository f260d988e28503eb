/* Internals shared by the bake's files: the Embree scene, per-vertex ray
 * sets and a table-driven SH evaluator. Not a public header. */
#ifndef PRT_BAKE_BAKE_INTERNAL_H
#define PRT_BAKE_BAKE_INTERNAL_H

#include <embree3/rtcore.h>
#include <math.h>
#include <stdbool.h>
#include <stdint.h>

#include "bake/bake.h"
#include "core/error.h"
#include "scene/scene.h"

/* ---- Embree scene (bake_embree.c) ----------------------------------------- */

typedef struct prt_bake_device {
    RTCDevice device;
    RTCScene scene;
    float center[3];        /* subtracted from every position */
    float extent;           /* largest side of the bounding box */
    float *positions;       /* re-centred copy, 3 floats per vertex (+1 pad) */
    char error[256];        /* first message from the device error callback */
    int failed;
} prt_bake_device;

/* Creates the device (one error callback), copies the re-centred positions
 * and builds the BVH. threads: the Embree build thread count (0 = all). */
bool prt_bake_device_create(prt_bake_device *d, const prt_scene *scene, int threads, prt_error *err);
void prt_bake_device_destroy(prt_bake_device *d);

/* ---- Ray sets (bake_samples.c) -------------------------------------------- */

/* Per-bake tables: the azimuth of Hammersley point s is 2 pi radinv(s). */
typedef struct prt_bake_samples {
    int count;
    float *u;                 /* s / count */
    float *cos_phi, *sin_phi; /* count entries */
} prt_bake_samples;

bool prt_bake_samples_init(prt_bake_samples *s, int count, prt_error *err);
void prt_bake_samples_free(prt_bake_samples *s);

/* The ray set of one bake point: origin, orthonormal frame (the azimuth
 * rotated by the point's shift), shift of the first coordinate. */
typedef struct prt_bake_frame {
    float origin[3];
    float n[3], t[3], b[3];
    float shift;            /* Cranley-Patterson shift of s / S */
    int uniform;            /* 1: uniform hemisphere, 0: cosine-weighted */
} prt_bake_frame;

/* Splitmix64-based hash of (seed, point) to two uniform [0, 1) numbers. */
void prt_bake_hash2(uint32_t seed, uint32_t point, float out[2]);

/* Builds the frame about unit normal n (origin given). */
void prt_bake_frame_init(prt_bake_frame *f, const float origin[3], const float n[3], uint32_t seed,
                         uint32_t point, int uniform);

/* Direction of sample s; returns cos(theta) to the normal (> 0). */
static inline float prt_bake_frame_dir(const prt_bake_frame *f, const prt_bake_samples *tab, int s,
                                       float dir[3])
{
    float u = tab->u[s] + f->shift;
    if (u >= 1.0f)
        u -= 1.0f;
    float z, r;
    if (f->uniform) {
        z = 1.0f - u;
        r = sqrtf(u * (2.0f - u));
    } else {
        z = sqrtf(1.0f - u);
        r = sqrtf(u);
    }
    float x = r * tab->cos_phi[s], y = r * tab->sin_phi[s];
    /* Unit to float rounding: the frame is orthonormal and x^2 + y^2 + z^2 = 1. */
    dir[0] = x * f->t[0] + y * f->b[0] + z * f->n[0];
    dir[1] = x * f->t[1] + y * f->b[1] + z * f->n[1];
    dir[2] = x * f->t[2] + y * f->b[2] + z * f->n[2];
    return z;
}

/* ---- Buried points (bake_buried.c) ---------------------------------------- */

/* A bake point is buried (inside closed geometry) when more than half of
 * PRT_BAKE_PROBE_RAYS probe rays end on back faces of single-sided materials,
 * the inside of a closed object; only points with a third of
 * PRT_BAKE_PROBE_FEW such rays are probed in full. A buried point moves to
 * the nearest point outside along its edges, found to 2^-PRT_BAKE_MOVE_STEPS
 * of the edge by bisection on the few probes (visibility rises steeply away
 * from a junction: 4% within 1/2000 of a sphere's radius, test_bake_buried). */
#define PRT_BAKE_PROBE_FEW 8
#define PRT_BAKE_PROBE_RAYS 32
#define PRT_BAKE_MOVE_STEPS 8

/* Vertex one-rings: the neighbours of v are next[start[v] .. start[v + 1]). */
typedef struct prt_bake_rings {
    uint32_t vertex_count;
    uint32_t *start;        /* vertex_count + 1 */
    uint32_t *next;         /* two per triangle corner */
} prt_bake_rings;

bool prt_bake_rings_build(prt_bake_rings *r, const prt_scene *scene);
void prt_bake_rings_free(prt_bake_rings *r);

/* Replaces the row of every buried point (buried[p] == 1; 2 is a buried
 * point baked elsewhere, trusted) on one side of the surface by the
 * mean of its trusted neighbours' rows, ring by ring outwards from the
 * visible ones. side: the point of each vertex on that side (-1: none), NULL
 * for the front (point v); row: the data row of each point (-1: none), NULL
 * for row p; rows are `len` floats. Returns false when out of memory (data
 * untouched). */
bool prt_bake_fill_buried(const prt_bake_rings *r, const uint8_t *buried, const int32_t *side,
                          const int32_t *row, float *data, size_t len);

/* ---- Fast SH evaluation (bake_samples.c) ---------------------------------- */

/* The recurrence of sh_eval.c with its constants precomputed (no square roots
 * per call). Same values as prt_sh_eval_f up to float rounding. */
typedef struct prt_bake_sh {
    int order;
    float nmm[PRT_BAKE_MAX_ORDER];                       /* N_mm, sqrt(2) applied for m > 0 */
    float c1[PRT_BAKE_MAX_ORDER];                        /* sqrt(2m + 3) */
    float a[PRT_BAKE_MAX_ORDER][PRT_BAKE_MAX_ORDER];     /* a_lm */
    float b[PRT_BAKE_MAX_ORDER][PRT_BAKE_MAX_ORDER];     /* a_lm b_lm */
} prt_bake_sh;

void prt_bake_sh_init(prt_bake_sh *t, int order);
void prt_bake_sh_eval(const prt_bake_sh *t, const float dir[3], float *out);

#endif
