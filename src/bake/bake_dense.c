/* Dense samples only where they are needed (bake_fit.h, sample_threshold):
 * the least-squares fit's level-2 samples inside the triangles whose level-1
 * samples disagree with their edges' ends, the level-1 signal elsewhere.
 * The driver (bake_fitted.c) bakes the dense sample mesh, reusing the level-1
 * samples' points, between the two steps here. */
#include <stdlib.h>
#include <string.h>

#include "bake/bake_fit_internal.h"

bool prt_fit_dense_mesh(const prt_scene *mesh, const prt_fit_samples *s1, float threshold, prt_scene *dense,
                        uint32_t *selected, prt_error *err)
{
    memset(dense, 0, sizeof *dense);
    *selected = 0;
    if (s1->levels != 1)
        return prt_fail(err, "bake: dense samples start from level-1 samples, not level %d", s1->levels);
    const uint32_t T = mesh->triangle_count, ST = s1->mesh.triangle_count;
    uint8_t *sel = malloc(T ? T : 1), *fine = malloc(ST ? ST : 1);
    if (!sel || !fine) {
        free(sel);
        free(fine);
        return prt_fail(err, "bake: out of memory choosing the dense samples of %u triangles", T);
    }
    bool ok = prt_fit_select_dense(mesh, s1, threshold, sel, selected, err);
    /* Triangle t's level-1 sample triangles are 4 t .. 4 t + 3. */
    for (uint32_t st = 0; ok && st < ST; st++)
        fine[st] = sel[st / 4];
    uint32_t split = 0;
    ok = ok && prt_fit_mesh_clone(dense, &s1->mesh, err);
    if (ok && !prt_fit_split_triangles(dense, fine, &split, err)) {
        prt_fit_mesh_free(dense);
        ok = false;
    }
    free(sel);
    free(fine);
    return ok;
}

/* A mean's buried state (bake.h): filled (1) where either end is, else
 * moved (2) where either end is. */
static uint8_t mean_state(uint8_t a, uint8_t b)
{
    return a == 1 || b == 1 ? 1 : a || b ? 2 : 0;
}

bool prt_fit_dense_assemble(const prt_scene *mesh, prt_fit_samples *d, prt_fit_samples *out, prt_error *err)
{
    memset(out, 0, sizeof *out);
    out->levels = 2;
    if (!prt_fit_mesh_clone(&out->mesh, mesh, err) || !prt_scene_subdivide(&out->mesh, 2, err))
        return false;
    const uint32_t T = mesh->triangle_count, V2 = out->mesh.vertex_count;
    const uint32_t *idx = out->mesh.indices;
    int32_t *from = prt_fit_match_points(&d->mesh, &out->mesh);
    uint32_t *end = malloc(sizeof *end * 2 * (V2 ? V2 : 1));
    out->buried = malloc(V2 + 1);
    if (!from || !end || !out->buried) {
        free(from);
        free(end);
        return prt_fail(err, "bake: out of memory assembling %u dense samples", V2);
    }
    /* The level-2 midpoints d did not bake and their level-1 edges' ends:
     * triangle t's level-2 children 16 t + 4 k + j (prt_fit_samples), child
     * 3 of level-1 child k holding the midpoints of k's edges. */
    for (uint32_t v = 0; v < V2; v++)
        end[2 * v] = end[2 * v + 1] = UINT32_MAX;
    for (uint32_t t = 0; t < T; t++)
        for (uint32_t k = 0; k < 4; k++) {
            const size_t base = 16 * (size_t)t + 4 * k;
            const uint32_t c[3] = {idx[3 * base], idx[3 * (base + 1) + 1], idx[3 * (base + 2) + 2]};
            for (int e = 0; e < 3; e++) {
                const uint32_t m = idx[3 * (base + 3) + e];
                if (from[m] < 0) {
                    end[2 * m] = c[e];
                    end[2 * m + 1] = c[(e + 1) % 3];
                }
            }
        }
    bool ok = true;
    for (uint32_t v = 0; ok && v < V2; v++)
        if (from[v] < 0)
            ok = end[2 * v] != UINT32_MAX && from[end[2 * v]] >= 0 && from[end[2 * v + 1]] >= 0;
    if (!ok) {
        free(from);
        free(end);
        return prt_fail(err, "bake: the dense samples do not match the level-2 samples (internal error)");
    }
    /* A mean's ends as d's rows (end[] reused in place). */
    for (uint32_t v = 0; v < V2; v++) {
        if (from[v] >= 0)
            continue;
        end[2 * v] = (uint32_t)from[end[2 * v]];
        end[2 * v + 1] = (uint32_t)from[end[2 * v + 1]];
    }
    for (uint32_t v = 0; v < V2; v++)
        out->buried[v] = from[v] >= 0 ? d->buried[from[v]] : mean_state(d->buried[end[2 * v]], d->buried[end[2 * v + 1]]);
    out->row = from;
    out->mean_of = end;
    out->count = d->count;
    for (int k = 0; k < d->count; k++) {
        out->t[k] = d->t[k];
        memset(&d->t[k], 0, sizeof d->t[k]);
    }
    d->count = 0;
    return true;
}
