/* Adaptive refinement (bake_fit.h): which edges to split, from the baked
 * samples at their midpoints, and the crack-free split. Also the mesh
 * copies the fitted bake works on. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bake/bake_fit_internal.h"
#include "core/hash.h"

/* ---- Mesh copies ---------------------------------------------------------- */

static void *dup_array(const void *p, size_t bytes, bool *ok)
{
    if (!p)
        return NULL;
    void *q = malloc(bytes ? bytes : 1);
    if (!q)
        *ok = false;
    else
        memcpy(q, p, bytes);
    return q;
}

bool prt_fit_mesh_clone(prt_scene *dst, const prt_scene *src, prt_error *err)
{
    *dst = *src;
    bool ok = true;
    size_t nv = src->vertex_count;
    dst->positions = dup_array(src->positions, sizeof(float) * 3 * nv, &ok);
    dst->normals = dup_array(src->normals, sizeof(float) * 3 * nv, &ok);
    dst->uvs = dup_array(src->uvs, sizeof(float) * 2 * nv, &ok);
    dst->colors = dup_array(src->colors, sizeof(float) * 4 * nv, &ok);
    dst->indices = dup_array(src->indices, sizeof(uint32_t) * 3 * (size_t)src->triangle_count, &ok);
    dst->vertex_material = dup_array(src->vertex_material, sizeof(uint32_t) * nv, &ok);
    if (!ok) {
        prt_fit_mesh_free(dst);
        return prt_fail(err, "bake: out of memory copying a mesh of %u vertices", src->vertex_count);
    }
    return true;
}

void prt_fit_mesh_free(prt_scene *s)
{
    free(s->positions);
    free(s->normals);
    free(s->uvs);
    free(s->colors);
    free(s->indices);
    free(s->vertex_material);
    memset(s, 0, sizeof *s);
}

/* ---- Hash tables ---------------------------------------------------------- */

/* Open addressing, keys + 1 (0 = empty), power-of-two size >= 2 x count. */
typedef struct u64_map {
    uint64_t *keys;
    uint32_t *values;
    uint64_t mask;
} u64_map;

static bool map_init(u64_map *m, size_t count)
{
    uint64_t size = 16;
    while (size < 2 * (uint64_t)count)
        size *= 2;
    m->keys = calloc(size, sizeof *m->keys);
    m->values = calloc(size, sizeof *m->values);
    m->mask = size - 1;
    return m->keys && m->values;
}

static void map_free(u64_map *m)
{
    free(m->keys);
    free(m->values);
}

/* Slot of key: *found says whether it was there (else it is now, value 0). */
static uint64_t map_slot(u64_map *m, uint64_t key, bool *found)
{
    key += 1;
    for (uint64_t i = prt_hash_mix64(key) & m->mask;; i = (i + 1) & m->mask) {
        if (m->keys[i] == key || m->keys[i] == 0) {
            *found = m->keys[i] == key;
            m->keys[i] = key;
            return i;
        }
    }
}

static uint64_t pair_key(uint32_t a, uint32_t b)
{
    return (uint64_t)(a < b ? a : b) << 32 | (a < b ? b : a);
}

/* Weld ids: vertices at bit-identical positions share one (seams). */
static bool weld(const prt_scene *m, uint32_t *id)
{
    u64_map map;
    if (!map_init(&map, m->vertex_count)) {
        map_free(&map);
        return false;
    }
    uint32_t next = 0;
    for (uint32_t v = 0; v < m->vertex_count; v++) {
        uint32_t b[3];
        memcpy(b, &m->positions[3 * (size_t)v], sizeof b);
        for (int k = 0; k < 3; k++)
            if (b[k] == 0x80000000u)
                b[k] = 0; /* -0 = +0 */
        uint64_t h = prt_hash_mix64((uint64_t)b[0] << 32 | b[1]) ^ prt_hash_mix64(b[2] + 0x9e3779b97f4a7c15ull);
        /* Probe on the hash, compare positions through the stored vertex. */
        for (uint64_t i = h & map.mask;; i = (i + 1) & map.mask) {
            if (map.keys[i] == 0) {
                map.keys[i] = (uint64_t)v + 1;
                map.values[i] = next;
                id[v] = next++;
                break;
            }
            uint32_t w = (uint32_t)(map.keys[i] - 1);
            const float *p = &m->positions[3 * (size_t)v], *q = &m->positions[3 * (size_t)w];
            if (p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) {
                id[v] = map.values[i];
                break;
            }
        }
    }
    map_free(&map);
    return true;
}

/* ---- Marking -------------------------------------------------------------- */

typedef struct fit_field_view {
    const float *data;
    const int32_t *slot; /* NULL: row = vertex */
    size_t len;
    int glossy;          /* weighs by k_s |y(R)| (else rho_d) */
    double noise;        /* the smallest disagreement the bake's noise cannot explain */
} fit_field_view;

static const float *view_row(const fit_field_view *f, uint32_t v)
{
    if (!f->slot)
        return f->data + (size_t)v * f->len;
    return f->slot[v] >= 0 ? f->data + (size_t)f->slot[v] * f->len : NULL;
}

/* Per vertex, what a unit of transfer error does to exit radiance
 * (CONVENTIONS.md, shading model; transfer.h): diffuse rho_d sum T_i L_i,
 * so |d exit| <= rho_d |dT| |L|; glossy k_s y(R)^T K M L with the Phong
 * kernel's factors |k_l| <= 1, so |d exit| <= k_s |y(R)| |dM|_F |L|,
 * |y(R)|^2 = N^2 / (4 pi) (addition theorem). rho_d with its vertex colour
 * and texture average as the bake's albedo; the largest channel. */
typedef struct fit_weights {
    float *diffuse, *glossy;
} fit_weights;

static bool weights_init(fit_weights *w, const prt_scene *mesh, int order)
{
    const uint32_t V = mesh->vertex_count;
    w->diffuse = malloc(sizeof(float) * (V ? V : 1));
    w->glossy = malloc(sizeof(float) * (V ? V : 1));
    if (!w->diffuse || !w->glossy)
        return false;
    const double y_norm = sqrt((double)order * order / (4 * M_PI));
    for (uint32_t v = 0; v < V; v++) {
        uint32_t mi = mesh->vertex_material ? mesh->vertex_material[v] : 0;
        const prt_material *m = mi < mesh->material_count ? &mesh->materials[mi] : NULL;
        const float *tex = m && m->texture >= 0 && (uint32_t)m->texture < mesh->texture_count
                               ? mesh->textures[m->texture].average
                               : NULL;
        float d = 0, g = 0;
        for (int k = 0; m && k < 3; k++) {
            d = fmaxf(d, m->rho_d[k] * (mesh->colors ? mesh->colors[4 * (size_t)v + k] : 1.0f) *
                             (tex ? tex[k] : 1.0f));
            g = fmaxf(g, m->k_s[k]);
        }
        w->diffuse[v] = d;
        w->glossy[v] = (float)(g * y_norm);
    }
    return true;
}

static void weights_free(fit_weights *w)
{
    free(w->diffuse);
    free(w->glossy);
}

static double row_norm(const float *r, size_t len)
{
    double e = 0;
    for (size_t i = 0; i < len; i++)
        e += (double)r[i] * r[i];
    return sqrt(e);
}

/* How far midpoint m's exit radiance (per unit light, the bound above) is
 * from the mean of a's and b's: the fields' disagreements that exceed their
 * noise, each weighed by the larger of the two ends' weights, added. */
static double midpoint_error(const fit_field_view *fv, int nf, const fit_weights *w, uint32_t a, uint32_t b,
                             uint32_t m)
{
    double sum = 0;
    for (int k = 0; k < nf; k++) {
        const float *ra = view_row(&fv[k], a), *rb = view_row(&fv[k], b), *rm = view_row(&fv[k], m);
        if (!ra || !rb || !rm)
            continue;
        double e = 0;
        for (size_t i = 0; i < fv[k].len; i++) {
            double d = rm[i] - 0.5 * ((double)ra[i] + rb[i]);
            e += d * d;
        }
        e = sqrt(e);
        if (e <= fv[k].noise)
            continue;
        const float *wt = fv[k].glossy ? w->glossy : w->diffuse;
        sum += e * fmax(wt[a], wt[b]);
    }
    return sum;
}

/* A candidate edge (welded ends) and its disagreement in units of the
 * smallest that splits. */
typedef struct fit_candidate {
    uint64_t key;
    double score;
} fit_candidate;

static int cmp_candidate(const void *x, const void *y)
{
    const fit_candidate *a = x, *b = y;
    if (a->score != b->score)
        return a->score > b->score ? -1 : 1; /* largest first */
    return a->key < b->key ? -1 : a->key > b->key;
}

static bool map_has(const u64_map *m, uint64_t key)
{
    key += 1;
    for (uint64_t i = prt_hash_mix64(key) & m->mask; m->keys[i]; i = (i + 1) & m->mask)
        if (m->keys[i] == key)
            return true;
    return false;
}

/* Closure: a triangle with two split edges splits its third, until stable. */
static void close_marks(const prt_scene *mesh, const uint32_t *wid, u64_map *marked)
{
    for (bool changed = true; changed;) {
        changed = false;
        for (uint32_t t = 0; t < mesh->triangle_count; t++) {
            const uint32_t *c = &mesh->indices[3 * t];
            int n = 0, missing = -1;
            for (int e = 0; e < 3; e++) {
                if (map_has(marked, pair_key(wid[c[e]], wid[c[(e + 1) % 3]])))
                    n++;
                else
                    missing = e;
            }
            if (n == 2 && wid[c[missing]] != wid[c[(missing + 1) % 3]]) {
                bool found;
                map_slot(marked, pair_key(wid[c[missing]], wid[c[(missing + 1) % 3]]), &found);
                changed = true;
            }
        }
    }
}

/* The first k candidates, closed; returns the vertices the split adds (one
 * per split index edge: seams add one on each side). */
static uint64_t mark_first(const prt_scene *mesh, const uint32_t *wid, const fit_candidate *cand, size_t k,
                           u64_map *marked, u64_map *scratch)
{
    memset(marked->keys, 0, sizeof *marked->keys * (marked->mask + 1));
    memset(scratch->keys, 0, sizeof *scratch->keys * (scratch->mask + 1));
    for (size_t i = 0; i < k; i++) {
        bool found;
        map_slot(marked, cand[i].key, &found);
    }
    close_marks(mesh, wid, marked);
    uint64_t added = 0;
    for (uint32_t t = 0; t < mesh->triangle_count; t++) {
        const uint32_t *c = &mesh->indices[3 * t];
        for (int e = 0; e < 3; e++) {
            uint32_t a = c[e], b = c[(e + 1) % 3];
            bool found;
            if (map_has(marked, pair_key(wid[a], wid[b]))) {
                map_slot(scratch, pair_key(a, b), &found);
                added += !found;
            }
        }
    }
    return added;
}

/* ---- The split ------------------------------------------------------------ */

static void mix_attr(float *arr, int n, uint32_t out, uint32_t a, uint32_t b)
{
    for (int k = 0; k < n; k++)
        arr[(size_t)n * out + k] = 0.5f * (arr[(size_t)n * a + k] + arr[(size_t)n * b + k]);
}

static bool grow(void **p, size_t bytes)
{
    void *q = realloc(*p, bytes ? bytes : 1);
    if (!q)
        return false;
    *p = q;
    return true;
}

/* ---- The criterion -------------------------------------------------------- */

/* Fields: every transfer's diffuse rows and glossy matrices. An edge's
 * score is how far its midpoint's exit radiance (bound per unit light,
 * fit_weights) is from its ends' mean, in units of threshold x the largest
 * such bound of a visible vertex of the same transfer: in exit-radiance
 * units, so a field the shading scales down (a glossy lobe of k_s 0.04)
 * spends vertices only where it shows. A field's disagreement counts only
 * above the Monte Carlo noise of that difference (variance (1 + 1/4 + 1/4)
 * sigma^2 per entry; sigma the bake's iid estimate, an upper one):
 * refinement must not chase noise. The back sides of double-sided
 * materials (transfer.h; what a back face shows, e.g. a room's inside
 * where the normals point out) are fields of their own, rows found through
 * a slot per sample vertex. */
typedef struct fit_criterion {
    fit_field_view fv[4 * PRT_POLICY_COUNT];
    int32_t *back_slot[2 * PRT_POLICY_COUNT];
    int first[PRT_POLICY_COUNT + 1];
    double scale[PRT_POLICY_COUNT];
    int nb;
    fit_weights w;
    uint32_t *wid; /* weld ids of the mesh's vertices */
} fit_criterion;

static void criterion_free(fit_criterion *cr)
{
    for (int i = 0; i < cr->nb; i++)
        free(cr->back_slot[i]);
    free(cr->wid);
    weights_free(&cr->w);
}

/* noise_gate: count each field's disagreement only above its noise
 * (refinement); off, all of it (the dense samples' choice: denser samples
 * shrink the fit's noise as well as its bias). */
static bool criterion_init(fit_criterion *cr, const prt_scene *mesh, const prt_fit_samples *s, float threshold,
                           bool noise_gate)
{
    memset(cr, 0, sizeof *cr);
    const uint32_t V = mesh->vertex_count, SV = s->mesh.vertex_count;
    int nf = 0;
    cr->wid = malloc(sizeof *cr->wid * (V ? V : 1));
    bool ok = cr->wid && weights_init(&cr->w, mesh, s->count ? s->t[0].order : 1);
    for (int k = 0; ok && k < s->count; k++) {
        const prt_transfer *t = &s->t[k];
        size_t n2 = (size_t)t->order * t->order, dl = (size_t)t->channels * n2;
        cr->first[k] = nf;
        cr->fv[nf++] = (fit_field_view){t->diffuse, NULL, dl, 0, sqrt(1.5 * (double)dl) * t->diffuse_stderr};
        if (t->glossy_count)
            cr->fv[nf++] = (fit_field_view){t->glossy, t->glossy_slot, dl * n2, 1,
                                            sqrt(1.5 * (double)dl * n2) * t->glossy_stderr};
        int32_t *bd = NULL, *bg = NULL;
        const int back_first = nf;
        if (t->back_count) {
            bd = cr->back_slot[cr->nb++] = malloc(sizeof(int32_t) * (SV ? SV : 1));
            bg = cr->back_slot[cr->nb++] = malloc(sizeof(int32_t) * (SV ? SV : 1));
            ok = bd && bg;
            for (uint32_t v = 0; ok && v < SV; v++)
                bd[v] = bg[v] = -1;
            for (uint32_t b = 0; ok && b < t->back_count; b++)
                if (t->back_vertex[b] < SV) {
                    bd[t->back_vertex[b]] = (int32_t)b;
                    bg[t->back_vertex[b]] = t->back_glossy_slot ? t->back_glossy_slot[b] : -1;
                }
            if (!ok)
                break;
            cr->fv[nf++] = (fit_field_view){t->back_diffuse, bd, dl, 0, sqrt(1.5 * (double)dl) * t->diffuse_stderr};
            if (t->back_glossy_count)
                cr->fv[nf++] = (fit_field_view){t->back_glossy, bg, dl * n2, 1,
                                                sqrt(1.5 * (double)dl * n2) * t->glossy_stderr};
        }
        /* The largest exit-radiance bound of a visible vertex, front
         * (diffuse + glossy) or back. */
        double big = 0;
        for (uint32_t v = 0; v < V; v++) {
            if (s->buried[v])
                continue;
            double side[2] = {0, 0};
            for (int f = cr->first[k]; f < nf; f++) {
                const float *r = view_row(&cr->fv[f], v);
                if (r)
                    side[f >= back_first] +=
                        (cr->fv[f].glossy ? cr->w.glossy[v] : cr->w.diffuse[v]) * row_norm(r, cr->fv[f].len);
            }
            big = fmax(big, fmax(side[0], side[1]));
        }
        cr->scale[k] = big > 0 ? 1 / (threshold * big) : 0;
    }
    cr->first[s->count] = nf;
    for (int f = 0; !noise_gate && f < nf; f++)
        cr->fv[f].noise = 0;
    return ok && weld(mesh, cr->wid);
}

/* Score of edge e (corners e, e + 1) of triangle t; 0 for an edge whose
 * midpoint is buried or whose ends are welded. An end inside closed
 * geometry counts with the value it carries (baked just outside or
 * filled, bake.h), which is what the renderer interpolates toward it: the
 * edges that cross into other geometry (a spout into a body) end in a
 * crevice where transfer falls fastest. Only a buried midpoint, whose
 * sample tells nothing of the visible surface, rules an edge out. */
static double criterion_score(const fit_criterion *cr, const prt_scene *mesh, const prt_fit_samples *s, uint32_t t,
                              int e)
{
    const uint32_t per = 1u << (2 * s->levels);
    const uint32_t *c = &mesh->indices[3 * t];
    uint32_t a = c[e], b = c[(e + 1) % 3];
    uint32_t m = s->mesh.indices[3 * ((size_t)t * per + prt_fit_midpoint_child(s->levels, e)) + e];
    if (s->buried[m] || cr->wid[a] == cr->wid[b])
        return 0;
    double score = 0;
    for (int k = 0; k < s->count; k++)
        score = fmax(score, cr->scale[k] * midpoint_error(cr->fv + cr->first[k], cr->first[k + 1] - cr->first[k],
                                                          &cr->w, a, b, m));
    return score;
}

/* Splits mesh's index edges whose welded ends are in marked (closed), one
 * new vertex per index edge, and replaces mesh's arrays; *nsplit: the
 * welded edges split (0: mesh unchanged). */
static bool split_marked(prt_scene *mesh, const uint32_t *wid, const u64_map *marked, bool smooth,
                         uint32_t *nsplit_out, prt_error *err)
{
    const uint32_t V = mesh->vertex_count, T = mesh->triangle_count;
    *nsplit_out = 0;
    uint64_t nsplit = 0;
    for (uint64_t i = 0; i <= marked->mask; i++)
        nsplit += marked->keys[i] != 0;
    if (!nsplit)
        return true;
    uint64_t nv_max = (uint64_t)V + 3 * (uint64_t)T, nt_max = 4 * (uint64_t)T;
    if (nv_max > UINT32_MAX || 3 * nt_max > UINT32_MAX)
        return prt_fail(err, "bake: refining %u triangles would exceed the mesh's 32-bit indices", T);
    u64_map mids = {0};
    uint32_t *tris = malloc(sizeof *tris * 3 * nt_max);
    bool ok = tris && map_init(&mids, 3 * (size_t)T) && grow((void **)&mesh->positions, sizeof(float) * 3 * nv_max) &&
              grow((void **)&mesh->normals, sizeof(float) * 3 * nv_max) &&
              (!mesh->uvs || grow((void **)&mesh->uvs, sizeof(float) * 2 * nv_max)) &&
              (!mesh->colors || grow((void **)&mesh->colors, sizeof(float) * 4 * nv_max)) &&
              grow((void **)&mesh->vertex_material, sizeof(uint32_t) * nv_max);
    if (!ok) {
        free(tris);
        map_free(&mids);
        return prt_fail(err, "bake: out of memory refining %u triangles", T);
    }
    /* Smooth: a welded edge whose index edges disagree in their ends'
     * normals (a hard edge) keeps flat midpoints, else its sides would
     * move apart (crack). hard.values: first index edge 3 t + e, then
     * UINT32_MAX once found hard. */
    u64_map hard = {0};
    if (smooth && !map_init(&hard, 3 * (size_t)T)) {
        free(tris);
        map_free(&mids);
        map_free(&hard);
        return prt_fail(err, "bake: out of memory refining %u triangles", T);
    }
    for (uint32_t t = 0; smooth && t < T; t++)
        for (int e = 0; e < 3; e++) {
            uint32_t a = mesh->indices[3 * t + e], b = mesh->indices[3 * t + (e + 1) % 3];
            if (!map_has(marked, pair_key(wid[a], wid[b])))
                continue;
            bool found;
            uint64_t slot = map_slot(&hard, pair_key(wid[a], wid[b]), &found);
            if (!found) {
                hard.values[slot] = 3 * t + (uint32_t)e;
                continue;
            }
            if (hard.values[slot] == UINT32_MAX)
                continue;
            uint32_t f = hard.values[slot] / 3, fe = hard.values[slot] % 3;
            uint32_t a0 = mesh->indices[3 * f + fe], b0 = mesh->indices[3 * f + (fe + 1) % 3];
            if (wid[a0] != wid[a]) {
                uint32_t x = a0;
                a0 = b0;
                b0 = x;
            }
            if (memcmp(&mesh->normals[3 * (size_t)a], &mesh->normals[3 * (size_t)a0], 12) ||
                memcmp(&mesh->normals[3 * (size_t)b], &mesh->normals[3 * (size_t)b0], 12))
                hard.values[slot] = UINT32_MAX;
        }
    uint32_t nv = V, nt = 0;
    for (uint32_t t = 0; t < T; t++) {
        const uint32_t c[3] = {mesh->indices[3 * t], mesh->indices[3 * t + 1], mesh->indices[3 * t + 2]};
        int64_t mid[3];
        int n = 0;
        for (int e = 0; e < 3; e++) {
            uint32_t a = c[e], b = c[(e + 1) % 3];
            bool in = map_has(marked, pair_key(wid[a], wid[b]));
            mid[e] = -1;
            if (!in)
                continue;
            n++;
            bool found;
            uint64_t slot = map_slot(&mids, pair_key(a, b), &found);
            if (!found) {
                mids.values[slot] = nv;
                /* 0.5 (p_a + p_b) is symmetric in a, b: welded seams get
                 * bit-identical midpoints. */
                mix_attr(mesh->positions, 3, nv, a, b);
                /* Smooth refinement (prt_bake_fit_params.smooth_refine):
                 * the midpoint on the edge's Phong tessellation, as
                 * --smooth-subdivide: a flat midpoint keeps the wedge
                 * between its facets' plane and the shading normals,
                 * blocked inside a facet but open at the corners where
                 * the bake's vertices are (README "Accuracy", issue 17). */
                bool moved_ok = false;
                if (smooth) {
                    bool hf;
                    uint64_t hs = map_slot(&hard, pair_key(wid[a], wid[b]), &hf);
                    moved_ok = hard.values[hs] != UINT32_MAX;
                }
                if (moved_ok)
                    prt_scene_phong_midpoint(mesh, nv, a, b);
                mix_attr(mesh->normals, 3, nv, a, b);
                float *nn = &mesh->normals[3 * (size_t)nv];
                float len = sqrtf(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
                for (int k = 0; k < 3 && len > 0; k++)
                    nn[k] /= len;
                if (mesh->uvs)
                    mix_attr(mesh->uvs, 2, nv, a, b);
                if (mesh->colors)
                    mix_attr(mesh->colors, 4, nv, a, b);
                mesh->vertex_material[nv] = mesh->vertex_material[a];
                nv++;
            }
            mid[e] = mids.values[slot];
        }
        uint32_t *o = &tris[3 * (size_t)nt];
        if (n == 0) {
            memcpy(o, c, sizeof c);
            nt += 1;
        } else if (n == 3) {
            const uint32_t m0 = (uint32_t)mid[0], m1 = (uint32_t)mid[1], m2 = (uint32_t)mid[2];
            const uint32_t q[12] = {c[0], m0, m2, m0, c[1], m1, m2, m1, c[2], m0, m1, m2};
            memcpy(o, q, sizeof q);
            nt += 4;
        } else if (n == 2) {
            /* Only where the third edge is degenerate (closure splits the
             * rest): cut the corner between the two midpoints, halve the quad. */
            int e = mid[0] < 0 ? 0 : mid[1] < 0 ? 1 : 2;
            const uint32_t a = c[e], b = c[(e + 1) % 3], d = c[(e + 2) % 3];
            const uint32_t mb = (uint32_t)mid[(e + 1) % 3], md = (uint32_t)mid[(e + 2) % 3];
            const uint32_t q[9] = {md, mb, d, a, b, mb, a, mb, md};
            memcpy(o, q, sizeof q);
            nt += 3;
        } else {
            /* One split edge: halve across it. */
            int e = mid[0] >= 0 ? 0 : mid[1] >= 0 ? 1 : 2;
            const uint32_t m = (uint32_t)mid[e], a = c[e], b = c[(e + 1) % 3], d = c[(e + 2) % 3];
            const uint32_t q[6] = {a, m, d, m, b, d};
            memcpy(o, q, sizeof q);
            nt += 2;
        }
    }
    free(mesh->indices);
    mesh->indices = tris;
    map_free(&mids);
    map_free(&hard);
    *nsplit_out = (uint32_t)nsplit;
    mesh->vertex_count = nv;
    mesh->triangle_count = nt;
    return true;
}

bool prt_fit_refine(prt_scene *mesh, const prt_fit_samples *s, float threshold, uint64_t max_new, bool smooth, uint32_t *split,
                    prt_error *err)
{
    *split = 0;
    const uint32_t T = mesh->triangle_count;
    fit_criterion cr;
    u64_map marked = {0}, scratch = {0};
    fit_candidate *cand = NULL;
    bool ok = criterion_init(&cr, mesh, s, threshold, true) && map_init(&marked, 3 * (size_t)T) &&
              map_init(&scratch, 3 * (size_t)T);
    cand = ok ? malloc(sizeof *cand * (3 * (size_t)T + 1)) : NULL;
    if (!ok || !cand) {
        ok = prt_fail(err, "bake: out of memory refining %u triangles", T);
        goto done;
    }
    /* Candidates: edges (welded ends) over the threshold, the largest
     * disagreement of their index edges. */
    size_t nc = 0;
    const uint32_t *wid = cr.wid;
    for (uint32_t t = 0; t < T; t++) {
        const uint32_t *c = &mesh->indices[3 * t];
        for (int e = 0; e < 3; e++) {
            double score = criterion_score(&cr, mesh, s, t, e);
            if (score > 1) {
                uint32_t a = c[e], b = c[(e + 1) % 3];
                bool found;
                uint64_t slot = map_slot(&scratch, pair_key(wid[a], wid[b]), &found);
                if (!found) {
                    scratch.values[slot] = (uint32_t)nc;
                    cand[nc++] = (fit_candidate){pair_key(wid[a], wid[b]), score};
                } else if (score > cand[scratch.values[slot]].score) {
                    cand[scratch.values[slot]].score = score;
                }
            }
        }
    }
    /* The largest disagreements first, as many as the budget allows (the
     * closure's extra edges counted): the largest k whose split adds at
     * most max_new vertices, by bisection (added vertices grow with k). */
    qsort(cand, nc, sizeof *cand, cmp_candidate);
    size_t k_ok = nc;
    if (mark_first(mesh, wid, cand, nc, &marked, &scratch) > max_new) {
        size_t lo = 0, hi = nc; /* lo fits, hi does not */
        while (hi - lo > 1) {
            size_t mid = lo + (hi - lo) / 2;
            if (mark_first(mesh, wid, cand, mid, &marked, &scratch) <= max_new)
                lo = mid;
            else
                hi = mid;
        }
        k_ok = lo;
        mark_first(mesh, wid, cand, k_ok, &marked, &scratch);
    }
    ok = split_marked(mesh, wid, &marked, smooth, split, err);
done:
    criterion_free(&cr);
    free(cand);
    map_free(&marked);
    map_free(&scratch);
    return ok;
}

bool prt_fit_select_dense(const prt_scene *mesh, const prt_fit_samples *s, float threshold, uint8_t *selected,
                          uint32_t *count, prt_error *err)
{
    const uint32_t T = mesh->triangle_count;
    fit_criterion cr;
    *count = 0;
    bool ok = criterion_init(&cr, mesh, s, threshold, false);
    if (!ok) {
        criterion_free(&cr);
        return prt_fail(err, "bake: out of memory choosing the dense samples of %u triangles", T);
    }
    for (uint32_t t = 0; t < T; t++) {
        selected[t] = 0;
        for (int e = 0; e < 3 && !selected[t]; e++)
            selected[t] = criterion_score(&cr, mesh, s, t, e) > 1;
        *count += selected[t];
    }
    criterion_free(&cr);
    return true;
}

bool prt_fit_split_triangles(prt_scene *mesh, const uint8_t *selected, uint32_t *split, prt_error *err)
{
    const uint32_t V = mesh->vertex_count, T = mesh->triangle_count;
    uint32_t *wid = malloc(sizeof *wid * (V ? V : 1));
    u64_map marked = {0};
    bool ok = wid && weld(mesh, wid) && map_init(&marked, 3 * (size_t)T);
    if (!ok) {
        free(wid);
        map_free(&marked);
        return prt_fail(err, "bake: out of memory splitting %u triangles", T);
    }
    for (uint32_t t = 0; t < T; t++) {
        if (!selected[t])
            continue;
        const uint32_t *c = &mesh->indices[3 * t];
        for (int e = 0; e < 3; e++)
            if (wid[c[e]] != wid[c[(e + 1) % 3]]) {
                bool found;
                map_slot(&marked, pair_key(wid[c[e]], wid[c[(e + 1) % 3]]), &found);
            }
    }
    close_marks(mesh, wid, &marked);
    ok = split_marked(mesh, wid, &marked, false, split, err);
    free(wid);
    map_free(&marked);
    return ok;
}
