/* Internals shared by the bake's files: the Embree scene, per-vertex ray
 * sets, a table-driven SH evaluator, the buried points' mesh helpers, and
 * the context of one bake with the functions each file gives the others
 * (one section per file). Not a public header.
 *
 * Files: bake.c (prt_bake, set-up, outputs), bake_points.c (bake points),
 * bake_kernels.c (batched SH values and glossy sums),
 * bake_passes.c (passes on prt_parallel_for, progress), bake_buried.c (buried points),
 * bake_trace.c (pass 0 and stored hits), bake_bounce.c (bounce passes),
 * bake_variance.c (error estimate), bake_embree.c, bake_samples.c. */
#ifndef PRT_BAKE_BAKE_INTERNAL_H
#define PRT_BAKE_BAKE_INTERNAL_H

#include <embree3/rtcore.h>
#include <math.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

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
    int packet;             /* rays per Embree query in pass 0: 16, 8, 4 or 1 (bake_trace.c) */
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

/* The shifted first coordinate of sample s. */
static inline float prt_bake_frame_u(const prt_bake_frame *f, const prt_bake_samples *tab, int s)
{
    float u = tab->u[s] + f->shift;
    if (u >= 1.0f)
        u -= 1.0f;
    return u;
}

/* cos(theta) of sample s to the normal: prt_bake_frame_dir's return value
 * without the direction. */
static inline float prt_bake_frame_cos(const prt_bake_frame *f, const prt_bake_samples *tab, int s)
{
    const float u = prt_bake_frame_u(f, tab, s);
    return f->uniform ? 1.0f - u : sqrtf(1.0f - u);
}

/* Direction of sample s; returns cos(theta) to the normal (> 0). */
static inline float prt_bake_frame_dir(const prt_bake_frame *f, const prt_bake_samples *tab, int s,
                                       float dir[3])
{
    const float u = prt_bake_frame_u(f, tab, s);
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

/* ---- Vector kernels (bake_kernels.c) -------------------------------------- */

/* Rays per batch: the passes gather this many rays' SH values (and exit
 * transfer) before the kernels sum them. Any size gives the same bits. */
#define PRT_BAKE_BATCH 32

/* SH values of n directions (x, y, z arrays), row r at out + r * stride:
 * the bits of prt_bake_sh_eval for each direction. Columns n2 up to the
 * next multiple of 8 (the padding, stride at least that) are zero. */
void prt_bake_sh_eval_batch(const prt_bake_sh *t, int n, const float *x, const float *y, const float *z,
                            float *out, int stride);
/* prt_bake_frame_dir for samples s0 .. s0 + n - 1 of f (the same bits):
 * directions to x, y, z, weights (uniform: 2 cos theta, else 1) to w; the
 * arrays hold n rounded up to 8. */
void prt_bake_frame_dirs(const prt_bake_frame *f, const prt_bake_samples *tab, int s0, int n, float *x, float *y,
                         float *z, float *w);
/* acc (n2p floats) += w_r y_r for the n rows y_r = y + r * n2p (32-byte
 * aligned), in row order. */
void prt_bake_accumulate(float *acc, int n2p, const float *y, const float *w, int n);
/* m (n2 rows of n2p, 32-byte aligned) += y_r y_r^T for the n rows y_r of y
 * (n2p floats each, 32-byte aligned, zero padded), on and above the diagonal
 * in blocks of 8 columns. Each entry adds the rays' products one after
 * another in r order: the bits of n rank-1 updates. Entries below the
 * diagonal and in the padding columns (k >= n2) are undefined. */
void prt_bake_rank_upper(float *m, int n2, int n2p, const float *y, int n);
/* m (n2 rows of n2p) += a_r e_r^T for the rows a_r = a + r * as and
 * e_r = e + r * es (32-byte aligned), full matrix, rays in r order; the
 * padding columns (k >= n2) are undefined. */
void prt_bake_rank_full(float *m, int n2, int n2p, const float *a, int as, const float *e, int es, int n);

/* ---- The context of one bake (bake.c) ------------------------------------- */

#define PRT_BAKE_CHUNK 64             /* bake points per work item */
#define PRT_BAKE_BACK_BIT 0x80000000u /* prt_bake_hit.prim: back face of a double-sided material */

/* may_alias: the kernels read and write float arrays through this type. */
typedef float v8f __attribute__((vector_size(32), may_alias));

/* Kernels compiled for AVX-512 and AVX2 + FMA too, picked at load time where the CPU has
 * them (GCC function multi-versioning). They are element-wise, and the
 * build's -ffp-contract=off keeps every clone rounding as the default one.
 * Not under clang (the fuzz build): clang 14 wants the attribute on every
 * declaration of an extern multiversioned function, and the baseline code
 * gives the same results anyway. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__) && \
    !defined(PRT_NO_SIMD_CLONES)
#define PRT_SIMD_CLONES __attribute__((target_clones("avx512f", "avx2,fma", "default")))
#else
#define PRT_SIMD_CLONES
#endif

/* A stored hit: triangle (PRT_BAKE_BACK_BIT: the back face of a double-sided
 * material) and barycentrics (u, v) of Embree, quantised to 16 bits. */
typedef struct prt_bake_hit {
    uint32_t prim;
    uint16_t b1, b2;
} prt_bake_hit;

/* The stored hits of one chunk of bake points (bake_trace.c). */
typedef struct prt_bake_chunk_hits {
    uint64_t *mask;   /* PRT_BAKE_CHUNK * mask_words bits: sample s of point i hit; NULL = re-trace */
    prt_bake_hit *recs; /* in point, then sample order */
    uint32_t start[PRT_BAKE_CHUNK + 1];
} prt_bake_chunk_hits;

/* The kinds of pass (bake_passes.c runs them). */
enum {
    PRT_BAKE_PASS_PROBE,
    PRT_BAKE_PASS_MOVE,
    PRT_BAKE_PASS_TRACE,
    PRT_BAKE_PASS_BOUNCE,
    PRT_BAKE_PASS_VARIANCE,
    PRT_BAKE_PASS_BARE
};

/* The buffers of one worker thread, kept over all passes. */
typedef struct prt_bake_thread {
    float *y;                 /* PRT_BAKE_BATCH rows of n2p SH values (zero padded) */
    float *y2;                /* the same, the unblocked rays' (2 x PRT_BAKE_BATCH rows with unshadowed sums) */
    float *acc_u, *acc_s;     /* n2p diffuse sums */
    float *acc_i;             /* 3 * n2p */
    float *eq;                /* PRT_BAKE_BATCH rows of 3 * n2p interpolated exit transfer */
    float *gm_u, *gm_s;       /* n2 x n2p glossy sums (upper triangle) */
    float *gm_i;              /* 3 x n2 x n2p */
    prt_bake_hit *tmp_recs;   /* the chunk being traced */
    size_t tmp_cap, tmp_n;
    int tmp_failed;
    uint64_t *tmp_mask;       /* PRT_BAKE_CHUNK * mask_words */
    uint32_t tmp_start[PRT_BAKE_CHUNK + 1];
    prt_bake_hit *ph;         /* one point's hits (S) */
    uint32_t *ps;             /* their sample indices */
    double *vd;               /* variance sums: 2 x (1 + 1 + 3) x n2 */
    double *vg;               /* 2 x (1 + 1 + 3) x n2 x n2 */
    double cpu_seconds;       /* thread CPU time of the last pass */
} prt_bake_thread;

typedef struct prt_bake_ctx {
    const prt_scene *scene;
    const prt_bake_params *params;
    prt_bake_device dev;
    prt_bake_samples tab;
    prt_bake_sh sh;
    int order, n2, n2p, S, bounces, threads;
    uint32_t seed;
    bool want_u, want_s, want_i, want_g, trace;
    /* bake points (bake_points.c): vertices, then back sides of double-sided ones */
    uint32_t V, P, G;
    float *origin, *normal;     /* 3 per point */
    uint8_t *active;            /* point has a valid normal and a triangle */
    uint32_t loose;             /* vertices of no triangle (not baked) */
    uint32_t *point_vertex;     /* P */
    int32_t *back_point;        /* V: -1 or the back-side point */
    int32_t *glossy_slot;       /* V */
    uint8_t *tri_double;        /* per triangle: material double-sided */
    /* glossy-interreflected only (bake_glossy.c): glossy slots of every bake
     * point, front = glossy_slot, back sides of glossy double-sided vertices
     * G .. GP - 1 (NULL otherwise); per triangle its material if glossy, else -1;
     * per material the Phong lobe's zonal factors f_l (order floats) */
    int32_t *point_glossy;      /* P */
    uint32_t GP;
    int32_t *tri_glossy;
    float *phong_f;
    float *albedo;              /* 3 per vertex */
    /* buried points (bake_buried.c) */
    struct {
        uint8_t *state;         /* P: 0, 1 inside closed geometry, 2 moved outside */
        uint32_t count, moved_count; /* points known from an earlier bake included */
        uint32_t listed;        /* buried points this bake moves: list's length */
        uint32_t *list;         /* the buried points not known from an earlier bake, in order */
        float *moved;           /* per buried point: origin, normal, moved flag (7 floats) */
        prt_bake_samples probe_few; /* PRT_BAKE_PROBE_FEW directions */
        prt_bake_samples probe;     /* PRT_BAKE_PROBE_RAYS directions */
        prt_bake_rings rings;   /* vertex one-rings, once some point is buried */
    } buried;
    /* outputs; interreflection's transfer between bounces (bake_bounce.c) */
    prt_transfer *out_u, *out_s, *out_i, *out_g;
    float *tsh;                 /* P * n2, interreflected policies only */
    float *e_prev;              /* P rows of e_row = 3 * n2 rounded up to 8 (+ 8 floats read past the last) */
    int e_row;
    /* e_prev of the direct transfer (one row for r, g, b): each row is the
     * point's n2 transfer values, then its albedo (3), e_row = n2 + 3
     * rounded up to 8 (2 cache lines a row at order 5 instead of 5) */
    bool e_one;
    /* the bounce being gathered, P * 3 * n2: the output's own diffuse rows
     * where there are no back sides (P == V; no copy, no second array),
     * else t_buf */
    float *t_cur, *t_buf;
    /* glossy-interreflected: per glossy point (point_glossy) the direct
     * (shadowed) matrix, n2 x n2, and the previous and current bounce's,
     * 3 channels of n2 rows of n2p (zero padded) */
    float *g_direct, *g_prev, *g_cur;
    /* stored hits of pass 0 (bake_trace.c), read by the bounces */
    struct {
        int mask_words;
        prt_bake_chunk_hits *chunks;
        uint32_t count;
        size_t budget;
        atomic_size_t bytes;
        atomic_int retraced;
    } hits;
    /* pass control (bake_passes.c) */
    struct {
        int kind;               /* PRT_BAKE_PASS_* */
        bool final_bounce;
        int bounce;             /* 1 .. bounces, in a bounce pass */
        bool glossy;            /* bounces and error estimate of glossy-interreflected */
        prt_transfer *out;      /* the interreflected transfer the bounces fill */
        uint32_t per_chunk;
    } pass;
    prt_bake_thread *ts;        /* threads, indexed by prt_parallel_for's thread */
    atomic_ullong rays;         /* all passes */
    /* variance subset (bake_variance.c) */
    struct {
        uint32_t count;
        uint32_t *point;
        uint8_t *glossy;
        double *out;            /* count x 6: diffuse u, s, i; glossy u, s, i */
    } var;
    /* bare-loop baseline (bake.c, prt_bake_bare_occlusion) */
    struct {
        struct RTCRay *rays;
        uint64_t count;
    } bare;
    /* reuse of an earlier bake's points (bake_reuse.c): per point -1 or the
     * earlier bake's point (NULL without reuse); the record being filled */
    const prt_bake_reuse *reuse;
    int32_t *known;
    prt_bake_record *record;
    /* progress */
    struct {
        double t0, units_total;
        const char *stage;
    } progress;
} prt_bake_ctx;

/* ---- bake_pages.c -------------------------------------------------------- */

/* Maps the pages holding [p, p + bytes), which the caller is about to write
 * in full, in one call instead of a page fault per page (a hint: the same
 * pages become resident either way). */
void prt_bake_populate(void *p, size_t bytes);
/* Which row of an array belongs to bake point p: p, p if a vertex (p < V),
 * glossy_slot[p] (p < V), prt_bake_point_glossy(p); -1: none. */
typedef enum prt_bake_slots {
    PRT_BAKE_SLOT_POINT,
    PRT_BAKE_SLOT_VERTEX,
    PRT_BAKE_SLOT_GLOSSY,
    PRT_BAKE_SLOT_POINT_GLOSSY
} prt_bake_slots;
/* prt_bake_populate of the rows (row_floats each) in base of the points of
 * [first, end) that pass 0 traces (active, not reused) and have a row. */
void prt_bake_populate_rows(const prt_bake_ctx *c, uint32_t first, uint32_t end, float *base, size_t row_floats,
                            prt_bake_slots slots);

static inline void *prt_bake_aligned_zalloc(size_t bytes)
{
    bytes = (bytes + 63) & ~(size_t)63;
    void *p = aligned_alloc(64, bytes ? bytes : 64);
    if (p) {
        prt_bake_populate(p, bytes);
        memset(p, 0, bytes);
    }
    return p;
}

static inline float prt_bake_len3(const float v[3]) { return sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/* ---- bake.c --------------------------------------------------------------- */

/* The *_chunk functions: work item `chunk` of one pass, on worker thread ts. */
void prt_bake_bare_chunk(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t chunk);

/* ---- bake_points.c -------------------------------------------------------- */

/* Per-vertex material data: glossy slots, albedo, back-side points (sets P),
 * double-sided triangles. */
bool prt_bake_materials_init(prt_bake_ctx *c, prt_error *err);
/* Every bake point's normal and ray origin (needs c->dev). */
bool prt_bake_points_init(prt_bake_ctx *c, prt_error *err);
/* The ray set of bake point p. */
void prt_bake_point_frame(const prt_bake_ctx *c, uint32_t p, prt_bake_frame *f);

/* ---- bake_passes.c -------------------------------------------------------- */

bool prt_bake_thread_init(prt_bake_ctx *c, prt_bake_thread *t);
void prt_bake_thread_free(prt_bake_thread *t);
/* Runs `items` work items of pass kind `pass` on c->threads threads
 * (prt_parallel_for); the calling thread reports progress.
 * unit_weight: progress units per item. */
void prt_bake_run_pass(prt_bake_ctx *c, int pass, uint32_t items, double *base_units, double unit_weight);

/* ---- bake_buried.c -------------------------------------------------------- */

void prt_bake_probe_chunk(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t chunk);
void prt_bake_move_chunk(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t chunk);
/* Before pass 0: finds the buried points and moves each to the nearest
 * visible point of its edges; what stays buried is filled after each pass. */
bool prt_bake_find_buried(prt_bake_ctx *c, double *units);
/* Fills the rows of buried points in one array: rows of len floats per point
 * (row NULL) or per glossy slot; both_sides for arrays that hold back-side
 * points too. */
bool prt_bake_fill_buried_rows(prt_bake_ctx *c, float *data, size_t len, const int32_t *row, bool both_sides);
/* The vertex's own origin and normal of moved point p. */
const float *prt_bake_buried_home(const prt_bake_ctx *c, uint32_t p);

/* ---- bake_trace.c --------------------------------------------------------- */

void prt_bake_ray_init(struct RTCRay *r, const float o[3], const float d[3]);
/* Traces with closest hit; returns 0 for an escaped ray, 1 for a hit that
 * reflects (rec filled), 2 for a blocked ray that reflects nothing (back
 * face of a single-sided material). */
int prt_bake_trace_hit(prt_bake_ctx *c, const float o[3], const float d[3], prt_bake_hit *rec);
bool prt_bake_trace_occluded(prt_bake_ctx *c, const float o[3], const float d[3]);
/* The same for the n directions (x, y, z) from origin o, in packets of
 * c->dev.packet rays: blocked[r] = occluded, or h[r] = prt_bake_trace_hit's
 * answer with rec[r] filled where it is 1. Each ray's answer is its own,
 * whatever its packet holds, but may differ from the one-ray query's where
 * Embree's packet kernel rounds differently (a grazing ray: the flips of
 * tests/bake/test_bake_isa.c). */
void prt_bake_occluded_batch(prt_bake_ctx *c, const float o[3], int n, const float *x, const float *y,
                             const float *z, uint8_t *blocked);
void prt_bake_hit_batch(prt_bake_ctx *c, const float o[3], int n, const float *x, const float *y, const float *z,
                        uint8_t *h, prt_bake_hit *rec);
void prt_bake_trace_chunk(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t chunk);

/* ---- bake_bounce.c -------------------------------------------------------- */

/* eq (3 rows of n2p, the padding zero) = exit transfer of the previous bounce at a hit. */
void prt_bake_interpolate_exit(const prt_bake_ctx *c, const prt_bake_hit *rec, float *eq);
/* e_prev = albedo x t, t the transfer of every point: `channels` rows of n2
 * (1: the same row for r, g, b, stored once beside the albedo: e_one). */
void prt_bake_exit_transfer(prt_bake_ctx *c, const float *t, int channels);
void prt_bake_bounce_chunk(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t chunk);

/* ---- bake_glossy.c (glossy-interreflected) -------------------------------- */

/* point_glossy, tri_glossy, phong_f (after prt_bake_materials_init, before
 * prt_bake_points_init: the points' frames read point_glossy). */
bool prt_bake_glossy_init(prt_bake_ctx *c, prt_error *err);
/* Slot of point p in g_direct / g_prev / g_cur, -1 for none. */
static inline int32_t prt_bake_point_glossy(const prt_bake_ctx *c, uint32_t p)
{
    return c->point_glossy ? c->point_glossy[p] : -1;
}
/* eq (3 rows of n2p) += the glossy light leaving a hit toward the ray's
 * origin: k_s sum_j f_j Y_j(R) M[j, :] with M the previous bounce's matrix
 * (g_prev) interpolated over the hit triangle and R the reflection of the
 * ray direction d about the interpolated normal. Nothing on a triangle of a
 * material without glossy lobe. */
void prt_bake_glossy_exit(const prt_bake_ctx *c, const prt_bake_hit *rec, const float d[3], float *eq);
/* g_prev = g_direct in every channel (before bounce 1). */
void prt_bake_glossy_start(prt_bake_ctx *c);

/* ---- bake_reuse.c --------------------------------------------------------- */

/* The earlier bake's point that point p reuses, or -1 (bake.h "Reuse"). */
static inline int32_t prt_bake_known(const prt_bake_ctx *c, uint32_t p)
{
    return c->known ? c->known[p] : -1;
}
/* Checks params->reuse against this bake and builds c->known (after
 * prt_bake_points_init); c->record from params->record. */
bool prt_bake_reuse_init(prt_bake_ctx *c, prt_error *err);
/* Pass 0 of known point p: its earlier rows into the outputs, tsh. */
void prt_bake_reuse_direct(prt_bake_ctx *c, uint32_t p);
/* Bounce b (1 .. bounces) of known point p: its earlier transfer after
 * that bounce into tc (3 rows of n2) and, at the last bounce, its glossy
 * matrix into the interreflected output. */
void prt_bake_reuse_bounce(prt_bake_ctx *c, uint32_t p, int b, float *tc);
/* The record: t_cur after bounce b < bounces; the rest at the bake's end.
 * False when out of memory. */
bool prt_bake_record_bounce(prt_bake_ctx *c, int b);
bool prt_bake_record_finish(prt_bake_ctx *c);

/* ---- bake_variance.c ------------------------------------------------------ */

/* Picks the vertex subset of the error estimate; false when out of memory. */
bool prt_bake_variance_init(prt_bake_ctx *c);
void prt_bake_variance_chunk(prt_bake_ctx *c, prt_bake_thread *ts, uint32_t chunk);
/* Sets every output's diffuse_stderr and glossy_stderr from the pass's sums. */
void prt_bake_variance_finish(prt_bake_ctx *c);

#endif
