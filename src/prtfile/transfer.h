/* Baked transfer for one policy (CONVENTIONS.md "Shading model"): the
 * central type of the .prt file, which the bake fills and the renderer reads.
 *
 * Diffuse: per vertex a vector T with N^2 entries per channel such that the
 * diffuse exit radiance is rho_d(p) * sum_i T_i L_i, L_i the environment's
 * coefficients. T is the projection of V(w) max(n.w, 0) / pi (plus
 * interreflected light), so albedo and textures stay per pixel. One channel
 * for unshadowed and shadowed; three when neighbours' colours enter through
 * interreflection.
 *
 * Glossy: for vertices of glossy materials only, a matrix M (N^2 x N^2, row
 * major, row j = output coefficient) mapping the environment's coefficients
 * to those of the incident radiance L_in(p, w); the Phong lobe is applied at
 * shading time as a zonal kernel evaluated at the reflection direction.
 * Channels as for diffuse.
 *
 * Back sides (every policy, double-sided materials only): a
 * double-sided vertex is also baked on its back side (flipped normal), and
 * its transfer there is kept too, so that back faces shade with the light
 * their own side receives: back_count rows for the vertices back_vertex
 * (increasing), diffuse [b][c][i] as above, and glossy matrices for the
 * back sides of glossy materials where the policy bakes them
 * (glossy-interreflected). Absent (0, NULL) otherwise: back faces then use
 * the front's transfer. */
#ifndef PRT_PRTFILE_TRANSFER_H
#define PRT_PRTFILE_TRANSFER_H

#include <stdbool.h>
#include <stdint.h>

#include "prtfile/cpca.h"

typedef enum prt_policy {
    PRT_POLICY_UNSHADOWED = 0,
    PRT_POLICY_SHADOWED = 1,
    PRT_POLICY_INTERREFLECTED = 2,
    /* As interreflected, but the light leaving a hit point is its whole exit
     * radiance: the diffuse part plus the glossy lobe of glossy materials. */
    PRT_POLICY_GLOSSY_INTERREFLECTED = 3,
} prt_policy;

#define PRT_POLICY_COUNT 4

/* The policies with bounces of interreflected light (3 channels). */
static inline int prt_policy_interreflects(prt_policy p)
{
    return p == PRT_POLICY_INTERREFLECTED || p == PRT_POLICY_GLOSSY_INTERREFLECTED;
}

/* How the vertex values were chosen (bake/bake_fit.h). */
typedef enum prt_fit {
    PRT_FIT_VERTEX = 0,        /* each vertex's own sample */
    PRT_FIT_LEAST_SQUARES = 1, /* least-squares fit to samples inside the triangles */
} prt_fit;

/* How a fitted bake was configured beyond the transfer header's fit and
 * refinement fields (bake/bake_fit.h: prt_bake_fit_params), stored in the
 * optional 'FITP' section (prtfile.c). All zero: not recorded (vertex
 * sampling, or a file written before it). */
typedef struct prt_fit_record {
    int32_t sample_levels;    /* least squares: subdivisions of the samples */
    float sample_threshold;   /* level-2 samples only where the level-1 ones score over this; 0: everywhere */
    uint32_t dense_triangles; /* triangles that threshold gave level-2 samples */
    float smoothness;         /* weight of the edge regulariser */
    int32_t max_depth;        /* refinement rounds allowed (0: no refinement) */
    float vertex_budget;      /* refinement's vertex cap, times the input's; 0: none */
    int32_t smooth_refine;    /* 1: refinement's new vertices on the Phong tessellation, 0: flat */
    int32_t moved_samples;    /* 1: moved buried samples entered the least-squares fit */
} prt_fit_record;

typedef struct prt_transfer {
    prt_policy policy;
    int32_t bounces;          /* interreflected policies only, else 0 */
    int32_t order;            /* N: N^2 coefficients */
    int32_t samples;          /* directions per vertex */
    uint32_t seed;
    int32_t channels;         /* 1 or 3 */
    uint32_t vertex_count;
    float *diffuse;           /* vertex_count * channels * N^2, layout [v][c][i] */
    float diffuse_stderr;     /* RMS Monte Carlo standard error of the diffuse entries */
    uint32_t glossy_count;    /* vertices with a glossy matrix */
    int32_t *glossy_slot;     /* vertex_count entries: index into glossy, -1 for none */
    float *glossy;            /* glossy_count * channels * N^2 * N^2, layout [g][c][j][k] */
    float glossy_stderr;
    uint32_t back_count;          /* back sides stored (0: none) */
    uint32_t *back_vertex;        /* back_count vertex indices, increasing */
    float *back_diffuse;          /* back_count * channels * N^2, layout [b][c][i] */
    uint32_t back_glossy_count;   /* back sides with a glossy matrix */
    int32_t *back_glossy_slot;    /* back_count entries: index into back_glossy, -1 for none */
    float *back_glossy;           /* back_glossy_count * channels * N^2 * N^2 */
    int32_t fit;              /* prt_fit (files before it: vertex) */
    uint32_t refined_vertices; /* vertices adaptive refinement added to the input mesh */
    float refine_threshold;   /* its threshold, 0 for none */
    prt_fit_record fit_record; /* the rest of the fit's parameters (zero: not recorded) */
    /* Set by prt_file_read (0 when stored as float32): the float16 rounding
     * error measured when the file was written, |half(x) - x| / max(|x|, 2^-14)
     * over all diffuse and glossy entries. */
    float half_max_rel_error, half_rms_rel_error;
    /* Clustered-PCA forms (prtfile/cpca.h, src/compress), NULL when not
     * compressed. When set, this is what the file stores and the renderer
     * relights; a transfer read from a file has no dense glossy array then
     * (glossy NULL) and a dense diffuse array rebuilt from diffuse_cpca. */
    prt_cpca *glossy_cpca, *diffuse_cpca;
    /* Both set from one fit of items [diffuse | glossy] per vertex: the two
     * share K, P, each vertex's cluster id and weights (a glossy slot's are
     * its vertex's), and the file stores them once ('JCPC'). */
    bool cpca_joint;
    float cpca_joint_weight;  /* the diffuse part's scale in that fit (for prt info) */
} prt_transfer;

void prt_transfer_free(prt_transfer *t);
const char *prt_policy_name(prt_policy p);
/* Returns -1 for an unknown name. */
int prt_policy_parse(const char *name);
/* "vertex", "least-squares" (or "unknown"). */
const char *prt_fit_name(int fit);

#endif
