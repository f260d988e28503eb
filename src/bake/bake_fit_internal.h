/* What bake_fitted.c (the driver), bake_fit.c (the least-squares fit) and
 * bake_refine.c (adaptive refinement) share. Not a public header. */
#ifndef PRT_BAKE_BAKE_FIT_INTERNAL_H
#define PRT_BAKE_BAKE_FIT_INTERNAL_H

#include <stdbool.h>
#include <stdint.h>

#include "bake/bake_fit.h"
#include "core/error.h"
#include "prtfile/transfer.h"
#include "scene/scene.h"

/* A scene whose mesh arrays (positions, normals, uvs, colours, indices,
 * vertex materials) are its own and whose materials and textures are
 * another's: the meshes the fit bakes and refines. */
bool prt_fit_mesh_clone(prt_scene *dst, const prt_scene *src, prt_error *err);
/* Frees the mesh arrays only and zeroes the struct. */
void prt_fit_mesh_free(prt_scene *s);

/* The samples of a mesh M: M subdivided `levels` times (prt_scene_subdivide,
 * which keeps M's vertices first and puts triangle t's 4^levels children at
 * t 4^levels .. (t + 1) 4^levels - 1, child k of a triangle (c0 c1 c2) being
 * (c0 m01 m20), (m01 c1 m12), (m20 m12 c2), (m01 m12 m20) for k = 0 .. 3),
 * baked: transfers, and the buried state of every sample vertex. */
typedef struct prt_fit_samples {
    int levels;
    prt_scene mesh;
    prt_transfer t[PRT_POLICY_COUNT]; /* one per policy baked (up to all four) */
    int count;
    uint8_t *buried;
    /* Dense samples (prt_fit_dense_assemble): t holds the baked dense
     * points' transfers, and sample vertex v's values are t's row row[v],
     * or, where row[v] < 0, the mean 0.5 (a + b) of t's rows mean_of[2 v]
     * and mean_of[2 v + 1], computed when read (prt_fit_sample_value).
     * NULL: t's rows are the sample vertices' own. */
    int32_t *row;
    uint32_t *mean_of;
} prt_fit_samples;
/* Frees s's mesh, transfers, buried flags and rows and zeroes it. */
void prt_fit_samples_free(prt_fit_samples *s);
/* Sample vertex v's diffuse entry i of transfer k (through s->row). */
float prt_fit_sample_value(const prt_fit_samples *s, int k, uint32_t v, size_t i);
/* Whether sample vertex v has a glossy matrix in transfer k: its own, or,
 * for a mean, both ends. */
bool prt_fit_sample_glossy(const prt_fit_samples *s, int k, uint32_t v);

/* Barycentric coordinates (with respect to its coarse triangle) of the
 * corners of local child `local` (0 .. 4^levels - 1) of a coarse triangle. */
void prt_fit_child_bary(int levels, uint32_t local, double bary[3][3]);
/* Local child whose corner `corner` is the midpoint of the coarse edge
 * (c_corner, c_corner+1). */
uint32_t prt_fit_midpoint_child(int levels, int corner);

/* t's back sides (transfer.h) from sample transfer ft's: the rows of the
 * back sides of mesh vertices 0 .. V - 1 (the samples keep the mesh's
 * vertices first), deep-copied, glossy slots renumbered. The back sides
 * keep their vertices' own baked values (they are not fitted). False when
 * out of memory. */
bool prt_fit_copy_back_sides(const prt_transfer *ft, uint32_t V, prt_transfer *t);

/* Least squares (bake_fit.h): out[0 .. s->count - 1] for mesh from its
 * samples s (metadata copied, glossy slots renumbered in vertex order);
 * fs gets the solver's iterations and residual. False when out of memory
 * (out partly filled: the caller frees it). */
bool prt_fit_least_squares(const prt_scene *mesh, const prt_fit_samples *s, const prt_bake_fit_params *fp,
                           int threads, prt_transfer *out, prt_bake_fit_stats *fs);

/* Adaptive refinement of mesh from its samples (bake_refine.c): splits the
 * edges whose midpoints' samples differ from the mean of their ends by more
 * than threshold (relative, in exit-radiance units), the largest first and
 * no more than add max_new vertices, closes the split (bake_fit.h), and
 * replaces mesh's arrays. *split is the number of edges split (0: mesh
 * unchanged). */
bool prt_fit_refine(prt_scene *mesh, const prt_fit_samples *s, float threshold, uint64_t max_new, bool smooth, uint32_t *split,
                    prt_error *err);

/* from[v] = the vertex of prev with mesh vertex v's position, normal and
 * material bits, or -1 (bake_fitted.c; the reuse match). NULL when out of
 * memory. */
int32_t *prt_fit_match_points(const prt_scene *prev, const prt_scene *mesh);

/* The dense samples' choice (bake_refine.c): selected[t] = 1 for the
 * triangles of mesh one of whose edges scores over threshold by the
 * refinement's criterion on the samples s (prt_fit_refine), the bake's
 * noise not taken out (bake_fit.h); *count the triangles selected. */
bool prt_fit_select_dense(const prt_scene *mesh, const prt_fit_samples *s, float threshold, uint8_t *selected,
                          uint32_t *count, prt_error *err);
/* Splits every edge of the selected triangles (selected[t], t of mesh) and
 * closes the split as refinement does (crack-free: welded edges split on
 * both sides, a neighbour with one split edge halved), keeping mesh's
 * vertices first and each new vertex the midpoint 0.5 (a + b) of its edge
 * (the bits prt_scene_subdivide gives it). *split: welded edges split. */
bool prt_fit_split_triangles(prt_scene *mesh, const uint8_t *selected, uint32_t *split, prt_error *err);

/* Dense samples (bake_dense.c, bake_fit.h "sample_threshold"): dense gets
 * s1's sample mesh (mesh subdivided once) with the sample triangles of the
 * mesh triangles s1 selects at threshold split once more
 * (prt_fit_select_dense, prt_fit_split_triangles); *selected: those mesh
 * triangles. */
bool prt_fit_dense_mesh(const prt_scene *mesh, const prt_fit_samples *s1, float threshold, prt_scene *dense,
                        uint32_t *selected, prt_error *err);
/* out: the samples of mesh at level 2 for the fit, from the baked dense
 * samples d (d->mesh from prt_fit_dense_mesh): a level-2 point that d
 * baked carries its values; one d did not bake (the midpoint of a level-1
 * sample edge outside the selection) the mean of its edge's ends, so that
 * the piecewise-linear signal the fit integrates there is the level-1
 * samples' own; buried where either end is, filled where one is filled,
 * else moved (as a level-1 sample triangle
 * with a buried corner is out of the integral, so are all four of its
 * halves' triangles). The values are not copied: out takes d's transfers
 * (d is left without them) and reads them through out->row and
 * out->mean_of (prt_fit_samples). */
bool prt_fit_dense_assemble(const prt_scene *mesh, prt_fit_samples *d, prt_fit_samples *out, prt_error *err);

#endif
