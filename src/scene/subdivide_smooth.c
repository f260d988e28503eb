/* Subdivision onto the smooth surface (scene.h, prt_scene_subdivide_smooth):
 * the flat midpoint subdivision's connectivity and attributes, each level's
 * new midpoint m of edge (a, b) then moved by the Phong tessellation of that
 * edge (Boubekeur and Alexa, "Phong Tessellation", SIGGRAPH Asia 2008) with
 * the ends' current normals:
 *     m' = m + alpha / 4 ((d . n_b) n_b - (d . n_a) n_a),  d = p_b - p_a,
 * alpha = 1/2: on a circle with radial normals this is the arc's sagitta to
 * second order (the displacement is alpha R phi^2 for half-angle phi, the
 * sagitta R phi^2 / 2), so each level's points stay on a surface whose
 * normals are the interpolated ones, and the angle between a facet and its
 * corners' normals halves with every level. The paper's alpha 3/4 overshoots,
 * and evaluating one patch per original triangle keeps an O(1) angle at the
 * original corners (its tangent plane there is not the vertex normal's).
 * Why: a flat-subdivided facet keeps the angle between its plane and its
 * shading normals, and directions inside that wedge are blocked for points
 * inside the facet but open at its corners (the shadow terminator, README
 * "Accuracy").
 *
 * Watertight: the displacement depends on the edge's ends only and is
 * symmetric in them bit for bit (d negates exactly, the two terms commute),
 * so both triangles of a shared edge move its midpoint alike; an edge whose
 * ends are duplicated with different normals (a hard edge: two vertices per
 * position) would crack if each side followed its own normals, so its
 * midpoints stay flat. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/hash.h"
#include "scene/scene.h"
#include "scene/subdivide_internal.h"

#define SMOOTH_ALPHA 0.5f

/* Edges by the float bits of their ends' positions (seam duplicates
 * compare equal); hard: two edges at the same positions with different
 * normals at them. */
typedef struct pos_edge_map {
    uint64_t *keys; /* 0 = empty */
    uint32_t (*ends)[2]; /* the first edge seen with the key */
    uint8_t *hard;
    uint64_t mask;
} pos_edge_map;

static uint64_t pos_hash(const float *p)
{
    uint32_t u[3];
    memcpy(u, p, sizeof u);
    return prt_hash_mix64(((uint64_t)u[0] << 32 | u[1]) ^ prt_hash_mix64(u[2] + 0x9e3779b97f4a7c15ull));
}

static bool same3(const float *a, const float *b)
{
    return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

/* Records edge (a, b) (marking its key hard when an edge at the same
 * positions has other normals there); returns its slot. */
static uint64_t note_edge(pos_edge_map *m, const prt_scene *s, uint32_t a, uint32_t b)
{
    const float *pa = s->positions + 3 * (size_t)a, *pb = s->positions + 3 * (size_t)b;
    uint64_t ha = pos_hash(pa), hb = pos_hash(pb);
    uint64_t key = prt_hash_mix64(ha < hb ? ha * 31 + hb : hb * 31 + ha) | 1;
    for (uint64_t i = key & m->mask;; i = (i + 1) & m->mask) {
        if (m->keys[i] == 0) {
            m->keys[i] = key;
            m->ends[i][0] = a;
            m->ends[i][1] = b;
            return i;
        }
        if (m->keys[i] != key)
            continue;
        uint32_t c = m->ends[i][0], d = m->ends[i][1];
        const float *pc = s->positions + 3 * (size_t)c, *pd = s->positions + 3 * (size_t)d;
        bool direct = same3(pa, pc) && same3(pb, pd);
        if (!direct && !(same3(pa, pd) && same3(pb, pc)))
            continue; /* another edge with the same hash */
        uint32_t ca = direct ? c : d, cb = direct ? d : c;
        if (!same3(s->normals + 3 * (size_t)a, s->normals + 3 * (size_t)ca) ||
            !same3(s->normals + 3 * (size_t)b, s->normals + 3 * (size_t)cb))
            m->hard[i] = 1;
        return i;
    }
}

void prt_scene_phong_midpoint(prt_scene *s, uint32_t mid, uint32_t a, uint32_t b)
{
    const float *pa = s->positions + 3 * (size_t)a, *pb = s->positions + 3 * (size_t)b;
    const float *na = s->normals + 3 * (size_t)a, *nb = s->normals + 3 * (size_t)b;
    float d[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
    float da = d[0] * na[0] + d[1] * na[1] + d[2] * na[2];
    float db = d[0] * nb[0] + d[1] * nb[1] + d[2] * nb[2];
    for (int k = 0; k < 3; k++)
        s->positions[3 * (size_t)mid + k] += SMOOTH_ALPHA / 4 * (db * nb[k] - da * na[k]);
}

static bool smooth_once(prt_scene *s, prt_error *err)
{
    const uint32_t V = s->vertex_count;
    const uint64_t edges = 3 * (uint64_t)s->triangle_count;
    uint64_t size = 16;
    while (size < 2 * edges)
        size *= 2;
    pos_edge_map m = {calloc(size, sizeof *m.keys), malloc(size * sizeof *m.ends), calloc(size, 1), size - 1};
    if (!m.keys || !m.ends || !m.hard) {
        free(m.keys);
        free(m.ends);
        free(m.hard);
        return prt_fail(err, "out of memory subdividing %u triangles", s->triangle_count);
    }
    for (uint64_t i = 0; i < edges; i++)
        note_edge(&m, s, s->indices[i], s->indices[i - i % 3 + (i + 1) % 3]);
    uint32_t *par = NULL;
    bool ok = prt_scene_subdivide_once(s, &par, err);
    for (uint32_t v = V; ok && v < s->vertex_count; v++) {
        uint32_t a = par[2 * (v - V)], b = par[2 * (v - V) + 1];
        if (m.hard[note_edge(&m, s, a, b)])
            continue;
        prt_scene_phong_midpoint(s, v, a, b);
    }
    free(par);
    free(m.keys);
    free(m.ends);
    free(m.hard);
    return ok;
}

bool prt_scene_subdivide_smooth(prt_scene *s, int levels, prt_error *err)
{
    for (int i = 0; i < levels; i++)
        if (!smooth_once(s, err))
            return false;
    if (levels > 0)
        prt_scene_update_bounds(s);
    return true;
}
