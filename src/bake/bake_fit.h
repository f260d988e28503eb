/* How vertex values are chosen and where vertices go (issue 17): on top of
 * the per-point bake (bake.h).
 *
 * Vertex sampling (PRT_FIT_VERTEX) keeps each vertex's own baked transfer,
 * which the renderer interpolates linearly across triangles: right at the
 * vertices, wrong between them where transfer varies inside a triangle.
 *
 * Least squares (PRT_FIT_LEAST_SQUARES; Kavan, Bargteil and Sloan, "Least
 * Squares Vertex Baking", EGSR 2011) bakes sample points inside the
 * triangles too: the points of the mesh subdivided `sample_levels` times
 * (prt_scene_subdivide: flat midpoints, interpolated normals, so every
 * sample is baked like a vertex, with the same ray offsets and buried-point
 * handling), and picks the vertex values x minimising
 *     int_S (f_x - f)^2 dA + smoothness E_edge(x) + mu sum_v m_v (x_v - y_v)^2
 * f_x the linear interpolation of x over the triangles (the renderer's), f
 * the piecewise-linear interpolation of the samples, y_v the vertex's own
 * sample, m_v its lumped area (a third of its triangles'), mu =
 * PRT_FIT_ANCHOR. The integral is exact (products of linear functions on
 * each sample triangle): the normal equations are A x = b with A the mass
 * matrix of the vertex hat functions (7 non-zeros a row), one right-hand
 * side per transfer entry, all sharing A. E_edge (the paper's regulariser)
 * sums over interior edges the squared difference between a vertex and the
 * linear extrapolation of its neighbour triangle across the shared edge
 * (unfolded into one plane), weighted by a third of the two triangles'
 * area: zero for a linear signal, so the fit still reproduces one exactly.
 * Sample triangles with a buried corner (bake.h, "Buried points": inside
 * other geometry, invisible) are left out of the integral, so they never
 * pull the visible part of a triangle (with moved_samples only those with
 * a filled corner: a moved one carries the light just outside the junction,
 * and leaving its triangles out leaves the visible strip along a crevice
 * without samples); the anchor ties a vertex with no
 * visible samples to its own (moved or filled) bake and keeps A
 * well-conditioned. Solved by Jacobi-preconditioned conjugate gradients per
 * right-hand side (Wathen 1987: the Jacobi-scaled mass matrix of linear
 * triangles has its eigenvalues in [1/2, 2] whatever the mesh, so a few
 * tens of iterations reach 1e-8). Glossy matrices are fitted the same way
 * over the glossy vertices' triangles.
 *
 * Dense samples where needed (sample_threshold > 0, with sample_levels 2;
 * bake_dense.c): the level-1 samples of the final mesh (its edge
 * midpoints, baked anyway for the last refinement round's criterion) are
 * scored by the refinement's criterion below, but without its noise gate
 * (denser samples shrink the fit's noise as well as its interpolation
 * bias, and the bias, below the noise at one midpoint, adds up over many
 * in the integral: with the gate, teapot order 5 chose 20% of its
 * triangles at any threshold and gained little); only inside the triangles
 * with an edge over sample_threshold are the level-1 sample triangles
 * split again (crack-free, the points met before reused but under
 * glossy-interreflected or no_reuse, as for refinement), so level-2
 * points are baked where the transfer bends within a triangle. Elsewhere
 * the level-2 midpoints the fit integrates over carry the mean of their
 * level-1 edge's ends: the level-1 samples' piecewise-linear signal, the
 * same integral as a level-1 fit there. With no triangle chosen it is the
 * level-1 fit, with every one the level-2 fit; it still reproduces a
 * linear signal exactly.
 *
 * Adaptive refinement (adaptive > 0) bakes the mesh's edge midpoints
 * (one subdivision's samples) and compares each with the mean of its edge's
 * ends, in exit-radiance units: the diffuse row's difference (L2 over its
 * entries) times rho_d plus the glossy matrix's (Frobenius) times
 * k_s |y(R)|, bounds on the change of exit radiance per unit of light (so a
 * faint glossy lobe does not spend vertices where it does not show), each
 * counted only above the bake's Monte Carlo noise of that difference (so
 * that refinement never chases noise: the bake's standard error is an
 * upper estimate, bake.h). An edge whose disagreement exceeds `adaptive`
 * times the largest such bound of a vertex (per transfer) is a candidate;
 * the candidates split largest first, as many as vertex_budget leaves room
 * for (each round its share of what is left). An edge with an end inside
 * closed geometry is a candidate too (compared with the value that end
 * carries: the crevice where a part enters another); one whose midpoint is
 * buried is not. The back sides of double-sided materials are compared
 * apart from the fronts (what a back face shows). A triangle with two or three
 * split edges is split into four at its midpoints, one with one split edge
 * is halved (the split-edge rule: an edge is split for both of its
 * triangles, so there are no T-junctions). Edges are matched by position, so
 * seams (vertices duplicated for normals or uvs) split on both sides too.
 * Repeated up to max_depth rounds or until no edge is split; the refined
 * mesh replaces the scene's, so it is what the .prt stores and renders.
 * Each round after the first bakes only the points the previous one had
 * not (bake.h "Reuse": the refined mesh keeps the previous samples'
 * vertices and midpoints bit for bit, matched by position, normal and
 * material), with its own seed for the new ones; not with
 * glossy-interreflected, and off with no_reuse.
 *
 * The result depends on the scene and parameters only, never on the thread
 * count: the bakes are deterministic, assembly runs in triangle order, each
 * right-hand side's solve is independent of the others. */
#ifndef PRT_BAKE_BAKE_FIT_H
#define PRT_BAKE_BAKE_FIT_H

#include <stdbool.h>
#include <stdint.h>

#include "bake/bake.h"

#define PRT_FIT_DEFAULT_SAMPLE_LEVELS 1
#define PRT_FIT_MAX_SAMPLE_LEVELS 3
#define PRT_FIT_DEFAULT_DEPTH 2
#define PRT_FIT_MAX_DEPTH 8
/* Weight of the anchor to each vertex's own sample, relative to the mass. */
#define PRT_FIT_ANCHOR 1e-3
/* Conjugate gradients: relative residual and iteration cap. */
#define PRT_FIT_CG_TOLERANCE 1e-8
#define PRT_FIT_CG_MAX_ITERATIONS 500

typedef struct prt_bake_fit_params {
    int fit;               /* PRT_FIT_VERTEX or PRT_FIT_LEAST_SQUARES (prtfile/transfer.h) */
    int sample_levels;     /* least squares: subdivisions of the samples; 0 = default */
    float sample_threshold; /* least squares: level-2 samples only in the triangles whose level-1
                               samples score over this (the refinement's criterion); 0 = everywhere */
    float smoothness;      /* least squares: weight of E_edge; 0 = none */
    float adaptive;        /* refinement threshold, relative; 0 = no refinement */
    int max_depth;         /* refinement rounds at most; 0 = default */
    float vertex_budget;   /* refinement: at most this many times the input vertices (>= 1); 0 = no cap */
    bool no_reuse;         /* refinement: trace every round's points afresh (to compare; default reuses) */
    bool smooth_refine;    /* refinement: new vertices on their edge's Phong tessellation (else flat midpoints) */
    bool moved_samples;    /* least squares: buried samples baked just outside (moved) enter the fit */
} prt_bake_fit_params;

typedef struct prt_bake_fit_stats {
    uint32_t input_vertices;
    uint32_t added_vertices;   /* by refinement */
    int depth;                 /* refinement rounds that split something */
    uint32_t sample_points;    /* vertices of the last bake (samples included) */
    uint32_t dense_triangles;  /* sample_threshold: triangles given level-2 samples */
    uint64_t traced_points;    /* bake points traced over all rounds (reused ones not counted) */
    int cg_iterations;         /* most over all right-hand sides */
    double cg_residual;        /* largest relative residual left */
    double fit_seconds;        /* assembly and solves */
    uint8_t *buried;           /* final vertex count entries as prt_bake_params.buried
                                  (caller frees), when asked for (want_buried) */
    bool want_buried;
} prt_bake_fit_stats;

/* Bakes like prt_bake (same params, outputs and ownership; params->buried
 * is ignored, see fstats->buried), fitting the vertex values and refining
 * the mesh as fit asks. On success with refinement the scene's mesh
 * (positions, normals, uvs, colours, indices, vertex materials) is replaced
 * by the refined one (materials and textures untouched); on failure the
 * scene is unchanged. fit and fstats may be NULL (vertex sampling). */
bool prt_bake_fitted(prt_scene *scene, const prt_bake_params *params, const prt_bake_fit_params *fit,
                     prt_transfer *out, prt_bake_stats *stats, prt_bake_fit_stats *fstats, prt_error *err);

/* "vertex" / "least-squares"; -1 for an unknown name. */
int prt_fit_parse(const char *name);

#endif
