/* Adaptive refinement (bake_fit.h): which edges to split, from the baked
 * samples at their midpoints, and the crack-free split. Also the mesh
 * copies the fitted bake works on. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bake/bake_fit_internal.h"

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

static uint64_t mix64(uint64_t k)
{
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdull;
    k ^= k >> 33;
    k *= 0xc4ceb9fe1a85ec53ull;
    k ^= k >> 33;
    return k;
}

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
    for (uint64_t i = mix64(key) & m->mask;; i = (i + 1) & m->mask) {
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
        uint64_t h = mix64((uint64_t)b[0] << 32 | b[1]) ^ mix64(b[2] + 0x9e3779b97f4a7c15ull);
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
    double scale;        /* 1 / the smallest disagreement that splits */
    double stderr_;      /* the transfer's RMS standard error per entry */
} fit_field_view;

static const float *view_row(const fit_field_view *f, uint32_t v)
{
    if (!f->slot)
        return f->data + (size_t)v * f->len;
    return f->slot[v] >= 0 ? f->data + (size_t)f->slot[v] * f->len : NULL;
}

/* Largest disagreement of midpoint m with the mean of a and b, in units of
 * the smallest that splits (> 1: split). */
static double midpoint_error(const fit_field_view *fv, int nf, uint32_t a, uint32_t b, uint32_t m)
{
    double worst = 0;
    for (int k = 0; k < nf; k++) {
        const float *ra = view_row(&fv[k], a), *rb = view_row(&fv[k], b), *rm = view_row(&fv[k], m);
        if (!ra || !rb || !rm)
            continue;
        double e = 0;
        for (size_t i = 0; i < fv[k].len; i++) {
            double d = rm[i] - 0.5 * ((double)ra[i] + rb[i]);
            e += d * d;
        }
        e = sqrt(e) * fv[k].scale;
        if (e > worst)
            worst = e;
    }
    return worst;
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

bool prt_fit_refine(prt_scene *mesh, const prt_fit_samples *s, float threshold, uint32_t *split, prt_error *err)
{
    *split = 0;
    const uint32_t V = mesh->vertex_count, T = mesh->triangle_count, per = 1u << (2 * s->levels);
    /* Fields: every transfer's diffuse rows and glossy matrices, and those
     * of the back sides of double-sided materials (transfer.h; what a back
     * face shows, e.g. a room's inside where the normals point out), each
     * relative to its largest row norm over visible vertices. */
    fit_field_view fv[4 * PRT_POLICY_COUNT];
    int32_t *back_slot[2 * PRT_POLICY_COUNT] = {0};
    int nf = 0, nb = 0;
    const uint32_t SV = s->mesh.vertex_count;
    for (int k = 0; k < s->count; k++) {
        const prt_transfer *t = &s->t[k];
        size_t n2 = (size_t)t->order * t->order, dl = (size_t)t->channels * n2;
        fit_field_view views[4] = {{t->diffuse, NULL, dl, 0, t->diffuse_stderr},
                                   {t->glossy, t->glossy_slot, dl * n2, 0, t->glossy_stderr}};
        int nviews = 2;
        if (t->back_count) { /* back rows by sample vertex: slot = row, or -1 */
            int32_t *bd = malloc(sizeof(int32_t) * (SV ? SV : 1)), *bg = malloc(sizeof(int32_t) * (SV ? SV : 1));
            back_slot[nb++] = bd;
            back_slot[nb++] = bg;
            if (!bd || !bg) {
                for (int i = 0; i < nb; i++)
                    free(back_slot[i]);
                return prt_fail(err, "bake: out of memory refining %u triangles", T);
            }
            for (uint32_t v = 0; v < SV; v++)
                bd[v] = bg[v] = -1;
            for (uint32_t b = 0; b < t->back_count; b++)
                if (t->back_vertex[b] < SV) {
                    bd[t->back_vertex[b]] = (int32_t)b;
                    bg[t->back_vertex[b]] = t->back_glossy_slot ? t->back_glossy_slot[b] : -1;
                }
            views[2] = (fit_field_view){t->back_diffuse, bd, dl, 0, t->diffuse_stderr};
            views[3] = (fit_field_view){t->back_glossy, bg, dl * n2, 0, t->glossy_stderr};
            nviews = 4;
        }
        for (int w = 0; w < nviews; w++) {
            fit_field_view f = views[w];
            if ((w == 1 && !t->glossy_count) || (w == 3 && !t->back_glossy_count))
                continue;
            double big = 0;
            for (uint32_t v = 0; v < V; v++) {
                const float *r = view_row(&f, v);
                if (!r || s->buried[v])
                    continue;
                double e = 0;
                for (size_t i = 0; i < f.len; i++)
                    e += (double)r[i] * r[i];
                big = fmax(big, e);
            }
            /* threshold x the largest row norm, and never less than the
             * Monte Carlo noise of the difference (variance
             * (1 + 1/4 + 1/4) sigma^2 per entry; sigma the bake's iid
             * estimate, an upper one): refinement must not chase noise. */
            double limit = fmax(threshold * sqrt(big), sqrt(1.5 * (double)f.len) * f.stderr_);
            f.scale = limit > 0 ? 1 / limit : 0;
            fv[nf++] = f;
        }
    }
    uint32_t *wid = malloc(sizeof *wid * (V ? V : 1));
    u64_map marked = {0}, mids = {0};
    uint32_t *tris = NULL;
    bool ok = wid && weld(mesh, wid) && map_init(&marked, 3 * (size_t)T) && map_init(&mids, 3 * (size_t)T);
    if (!ok)
        goto oom;
    /* Edges to split, by welded ends. */
    for (uint32_t t = 0; t < T; t++) {
        const uint32_t *c = &mesh->indices[3 * t];
        for (int e = 0; e < 3; e++) {
            uint32_t a = c[e], b = c[(e + 1) % 3];
            uint32_t m = s->mesh.indices[3 * ((size_t)t * per + prt_fit_midpoint_child(s->levels, e)) + e];
            if (s->buried[a] || s->buried[b] || s->buried[m] || wid[a] == wid[b])
                continue;
            if (midpoint_error(fv, nf, a, b, m) > 1) {
                bool found;
                map_slot(&marked, pair_key(wid[a], wid[b]), &found);
            }
        }
    }
    /* Closure: a triangle with two split edges splits its third, until stable. */
    for (bool changed = true; changed;) {
        changed = false;
        for (uint32_t t = 0; t < T; t++) {
            const uint32_t *c = &mesh->indices[3 * t];
            int n = 0, missing = -1;
            for (int e = 0; e < 3; e++) {
                uint64_t key = pair_key(wid[c[e]], wid[c[(e + 1) % 3]]) + 1;
                bool in = false;
                for (uint64_t i = mix64(key) & marked.mask; marked.keys[i]; i = (i + 1) & marked.mask)
                    if (marked.keys[i] == key) {
                        in = true;
                        break;
                    }
                if (in)
                    n++;
                else
                    missing = e;
            }
            if (n == 2 && wid[c[missing]] != wid[c[(missing + 1) % 3]]) {
                bool found;
                map_slot(&marked, pair_key(wid[c[missing]], wid[c[(missing + 1) % 3]]), &found);
                changed = true;
            }
        }
    }
    /* New vertices (one per split index edge) and triangles. */
    uint64_t nsplit = 0;
    for (uint64_t i = 0; i <= marked.mask; i++)
        nsplit += marked.keys[i] != 0;
    if (!nsplit)
        goto done;
    uint64_t nv_max = (uint64_t)V + 3 * (uint64_t)T, nt_max = 4 * (uint64_t)T;
    if (nv_max > UINT32_MAX || 3 * nt_max > UINT32_MAX) {
        ok = false;
        prt_fail(err, "bake: refining %u triangles would exceed the mesh's 32-bit indices", T);
        goto done;
    }
    tris = malloc(sizeof *tris * 3 * nt_max);
    ok = tris && grow((void **)&mesh->positions, sizeof(float) * 3 * nv_max) &&
         grow((void **)&mesh->normals, sizeof(float) * 3 * nv_max) &&
         (!mesh->uvs || grow((void **)&mesh->uvs, sizeof(float) * 2 * nv_max)) &&
         (!mesh->colors || grow((void **)&mesh->colors, sizeof(float) * 4 * nv_max)) &&
         grow((void **)&mesh->vertex_material, sizeof(uint32_t) * nv_max);
    if (!ok)
        goto oom;
    uint32_t nv = V, nt = 0;
    for (uint32_t t = 0; t < T; t++) {
        const uint32_t c[3] = {mesh->indices[3 * t], mesh->indices[3 * t + 1], mesh->indices[3 * t + 2]};
        int64_t mid[3];
        int n = 0;
        for (int e = 0; e < 3; e++) {
            uint32_t a = c[e], b = c[(e + 1) % 3];
            uint64_t key = pair_key(wid[a], wid[b]) + 1;
            bool in = false;
            for (uint64_t i = mix64(key) & marked.mask; marked.keys[i]; i = (i + 1) & marked.mask)
                if (marked.keys[i] == key) {
                    in = true;
                    break;
                }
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
    tris = NULL;
    *split = (uint32_t)nsplit;
    mesh->vertex_count = nv;
    mesh->triangle_count = nt;
    goto done;
oom:
    ok = false;
    prt_fail(err, "bake: out of memory refining %u triangles", T);
done:
    for (int i = 0; i < nb; i++)
        free(back_slot[i]);
    free(wid);
    free(tris);
    map_free(&marked);
    map_free(&mids);
    return ok;
}
