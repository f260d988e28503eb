/* The fitted bake's driver (bake_fit.h): sample bakes, refinement rounds
 * (bake_refine.c), the fit (bake_fit.c), progress, and the refined mesh's
 * hand-over to the scene. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bake/bake_fit.h"
#include "bake/bake_fit_internal.h"
#include "core/hash.h"
#include "core/parallel.h"
#include "core/timer.h"

int prt_fit_parse(const char *name)
{
    if (strcmp(name, "vertex") == 0)
        return PRT_FIT_VERTEX;
    if (strcmp(name, "least-squares") == 0)
        return PRT_FIT_LEAST_SQUARES;
    return -1;
}


/* Vertex sampling from samples: the coarse vertices' own rows. */
static bool take_vertices(const prt_scene *mesh, const prt_fit_samples *sm, prt_transfer *out)
{
    const uint32_t V = mesh->vertex_count;
    for (int k = 0; k < sm->count; k++) {
        const prt_transfer *ft = &sm->t[k];
        prt_transfer *t = &out[k];
        *t = *ft;
        t->vertex_count = V;
        t->glossy_slot = NULL;
        t->diffuse = NULL;
        t->glossy = NULL;
        if (!prt_fit_copy_back_sides(ft, V, t))
            return false;
        const size_t n2 = (size_t)ft->order * ft->order, dl = (size_t)ft->channels * n2, gl = dl * n2;
        t->glossy_count = 0;
        t->glossy_slot = malloc(sizeof(int32_t) * (V ? V : 1));
        t->diffuse = malloc(sizeof(float) * V * dl + 1);
        if (!t->glossy_slot || !t->diffuse)
            return false;
        for (uint32_t v = 0; v < V; v++)
            t->glossy_slot[v] = ft->glossy_slot[v] >= 0 ? (int32_t)t->glossy_count++ : -1;
        memcpy(t->diffuse, ft->diffuse, sizeof(float) * V * dl);
        t->glossy = t->glossy_count ? malloc(sizeof(float) * t->glossy_count * gl) : NULL;
        if (t->glossy_count && !t->glossy)
            return false;
        for (uint32_t v = 0; v < V; v++)
            if (t->glossy_slot[v] >= 0)
                memcpy(t->glossy + t->glossy_slot[v] * gl, ft->glossy + ft->glossy_slot[v] * gl, sizeof(float) * gl);
    }
    return true;
}

/* ---- The driver ----------------------------------------------------------- */

/* Maps one sub-bake's progress into its share of the whole. */
typedef struct fit_progress {
    const prt_bake_params *outer;
    double base, span;
    char stage[64];
    const char *prefix;
} fit_progress;

static void forward_progress(void *user, const prt_bake_progress *p)
{
    fit_progress *fp = user;
    prt_bake_progress q = *p;
    q.fraction = fp->base + fp->span * p->fraction;
    snprintf(fp->stage, sizeof fp->stage, "%s%s", fp->prefix, p->stage);
    q.stage = fp->stage;
    fp->outer->progress(fp->outer->progress_user, &q);
}

void prt_fit_samples_free(prt_fit_samples *s)
{
    prt_fit_mesh_free(&s->mesh);
    for (int k = 0; k < s->count; k++)
        prt_transfer_free(&s->t[k]);
    free(s->buried);
    free(s->row);
    free(s->mean_of);
    memset(s, 0, sizeof *s);
}

/* ---- Reuse of the previous round's points --------------------------------- */

/* A sample vertex's identity for reuse: what its bake depends on of the
 * vertex itself (position, normal, material), bit for bit. The refined
 * mesh's vertices and its samples' midpoints are computed as the previous
 * samples' were (0.5 (a + b), the normal normalised), so a point met again
 * has the same bits. */
static void vertex_key(const prt_scene *m, uint32_t v, uint32_t key[7])
{
    memcpy(key, m->positions + 3 * (size_t)v, sizeof(float) * 3);
    memcpy(key + 3, m->normals + 3 * (size_t)v, sizeof(float) * 3);
    key[6] = m->vertex_material ? m->vertex_material[v] : 0;
}

static uint64_t key_hash(const uint32_t key[7])
{
    uint64_t h = 0;
    for (int k = 0; k < 7; k++)
        h = prt_hash_mix64(h ^ key[k]);
    return h;
}

/* from[v] = the vertex of prev (the previous round's sample mesh) with v's
 * key, or -1: open addressing over prev's vertices (the first of equal
 * keys wins: a seam's copies that differ in uv only). NULL when out of
 * memory. */
int32_t *prt_fit_match_points(const prt_scene *prev, const prt_scene *mesh)
{
    uint64_t size = 16;
    while (size < 2 * (uint64_t)prev->vertex_count)
        size *= 2;
    int32_t *table = malloc(sizeof(int32_t) * size);
    int32_t *from = malloc(sizeof(int32_t) * (mesh->vertex_count ? mesh->vertex_count : 1));
    if (!table || !from) {
        free(table);
        free(from);
        return NULL;
    }
    for (uint64_t i = 0; i < size; i++)
        table[i] = -1;
    uint32_t key[7], other[7];
    for (uint32_t v = 0; v < prev->vertex_count; v++) {
        vertex_key(prev, v, key);
        for (uint64_t i = key_hash(key) & (size - 1);; i = (i + 1) & (size - 1)) {
            if (table[i] < 0) {
                table[i] = (int32_t)v;
                break;
            }
            vertex_key(prev, (uint32_t)table[i], other);
            if (memcmp(key, other, sizeof key) == 0)
                break;
        }
    }
    for (uint32_t v = 0; v < mesh->vertex_count; v++) {
        vertex_key(mesh, v, key);
        from[v] = -1;
        for (uint64_t i = key_hash(key) & (size - 1); table[i] >= 0; i = (i + 1) & (size - 1)) {
            vertex_key(prev, (uint32_t)table[i], other);
            if (memcmp(key, other, sizeof key) == 0) {
                from[v] = table[i];
                break;
            }
        }
    }
    free(table);
    return from;
}

static void add_stats(prt_bake_stats *sum, const prt_bake_stats *st)
{
    sum->rays += st->rays;
    sum->build_seconds += st->build_seconds;
    sum->bake_points = st->bake_points;
    sum->glossy_vertices = st->glossy_vertices;
    if (st->hit_bytes > sum->hit_bytes)
        sum->hit_bytes = st->hit_bytes;
    sum->retraced = sum->retraced || st->retraced;
    sum->threads = st->threads;
    sum->buried_points = st->buried_points;
    sum->buried_moved = st->buried_moved;
    sum->loose_vertices = st->loose_vertices;
}

/* Bakes mesh subdivided `levels` times into s, round `round` of the fit.
 * With prev (the previous round's samples and their record), the points
 * met there are taken from it, not traced again; rec (may be NULL) gets
 * this bake's record for the next round. *traced: the points traced. */
static bool bake_points(int round, const prt_bake_params *params, fit_progress *prog, const prt_fit_samples *prev,
                        const prt_bake_record *prev_rec, prt_bake_record *rec, prt_fit_samples *s,
                        prt_bake_stats *sum, uint64_t *traced, prt_error *err);

static bool bake_samples(const prt_scene *mesh, int levels, int round, const prt_bake_params *params,
                         fit_progress *prog, const prt_fit_samples *prev, const prt_bake_record *prev_rec,
                         prt_bake_record *rec, prt_fit_samples *s, prt_bake_stats *sum, uint64_t *traced,
                         prt_error *err)
{
    memset(s, 0, sizeof *s);
    s->levels = levels;
    if (!prt_fit_mesh_clone(&s->mesh, mesh, err) || !prt_scene_subdivide(&s->mesh, levels, err))
        return false;
    return bake_points(round, params, prog, prev, prev_rec, rec, s, sum, traced, err);
}

/* Bakes s->mesh's points into s (the rest as bake_samples). */
static bool bake_points(int round, const prt_bake_params *params, fit_progress *prog, const prt_fit_samples *prev,
                        const prt_bake_record *prev_rec, prt_bake_record *rec, prt_fit_samples *s,
                        prt_bake_stats *sum, uint64_t *traced, prt_error *err)
{
    s->buried = calloc(s->mesh.vertex_count + 1, 1);
    if (!s->buried)
        return prt_fail(err, "bake: out of memory");
    prt_bake_params p = *params;
    p.buried = s->buried;
    /* Each round's rays from its own hash of (seed, point index): a point
     * kept from an earlier round never shares its rays with a new one of
     * the same index. Round 0 keeps the seed (the unrefined bake's rays). */
    p.seed = params->seed ^ (0x9E3779B9u * (uint32_t)round);
    if (params->progress) {
        p.progress = forward_progress;
        p.progress_user = prog;
    }
    prt_bake_reuse reuse = {0};
    if (prev && prev_rec) {
        reuse.record = prev_rec;
        reuse.t = prev->t;
        reuse.from = prt_fit_match_points(&prev->mesh, &s->mesh);
        if (!reuse.from)
            return prt_fail(err, "bake: out of memory");
        p.reuse = &reuse;
    }
    p.record = rec;
    prt_bake_stats st;
    bool ok = prt_bake(&s->mesh, &p, s->t, &st, err);
    free((void *)reuse.from);
    if (!ok)
        return false;
    s->count = prt_bake_policy_count(params);
    add_stats(sum, &st);
    *traced += st.bake_points - st.reused_points;
    return true;
}

bool prt_bake_fitted(prt_scene *scene, const prt_bake_params *params, const prt_bake_fit_params *fit,
                     prt_transfer *out, prt_bake_stats *stats, prt_bake_fit_stats *fstats, prt_error *err)
{
    prt_bake_params defaults = {0};
    prt_bake_fit_params fdef = {0};
    prt_bake_fit_stats fsdummy = {0};
    if (!params)
        params = &defaults;
    if (!fit)
        fit = &fdef;
    if (!fstats)
        fstats = &fsdummy;
    bool want_buried = fstats->want_buried;
    memset(fstats, 0, sizeof *fstats);
    prt_bake_stats sum = {0};
    const int nout = prt_bake_policy_count(params);
    for (int i = 0; i < nout; i++)
        memset(&out[i], 0, sizeof out[i]);
    if (stats)
        memset(stats, 0, sizeof *stats);
    if (fit->fit != PRT_FIT_VERTEX && fit->fit != PRT_FIT_LEAST_SQUARES)
        return prt_fail(err, "bake: unknown fit %d", fit->fit);
    const int levels = fit->sample_levels ? fit->sample_levels : PRT_FIT_DEFAULT_SAMPLE_LEVELS;
    const int depth_max = fit->adaptive > 0 ? (fit->max_depth ? fit->max_depth : PRT_FIT_DEFAULT_DEPTH) : 0;
    if (levels < 1 || levels > PRT_FIT_MAX_SAMPLE_LEVELS)
        return prt_fail(err, "bake: %d sample levels is outside 1..%d", levels, PRT_FIT_MAX_SAMPLE_LEVELS);
    if (depth_max < 0 || depth_max > PRT_FIT_MAX_DEPTH)
        return prt_fail(err, "bake: refinement depth %d is outside 1..%d", depth_max, PRT_FIT_MAX_DEPTH);
    if (!(fit->adaptive >= 0) || !(fit->smoothness >= 0) || !isfinite(fit->adaptive) || !isfinite(fit->smoothness))
        return prt_fail(err, "bake: the refinement threshold and smoothness must be finite and >= 0");
    if (!(fit->vertex_budget == 0 || (fit->vertex_budget >= 1 && isfinite(fit->vertex_budget))))
        return prt_fail(err, "bake: the vertex budget must be 0 (none) or a finite ratio >= 1");
    if (!(fit->sample_threshold >= 0) || !isfinite(fit->sample_threshold))
        return prt_fail(err, "bake: the sample threshold must be finite and >= 0");
    const bool ls = fit->fit == PRT_FIT_LEAST_SQUARES;
    /* Dense samples where needed: level 1 everywhere, level 2 where chosen. */
    const bool dense = ls && fit->sample_threshold > 0;
    if (dense && levels != 2)
        return prt_fail(err, "bake: a sample threshold wants 2 sample levels, not %d", levels);
    const int threads = params->threads > 0 ? params->threads : prt_parallel_default_threads();
    double t0 = prt_now_seconds();
    fstats->input_vertices = scene->vertex_count;

    if (!ls && depth_max == 0) {
        /* Plain vertex sampling: the bake as it is. */
        bool ok;
        if (want_buried) {
            fstats->buried = calloc(scene->vertex_count + 1, 1);
            if (!fstats->buried)
                return prt_fail(err, "bake: out of memory");
        }
        prt_bake_params p = *params;
        p.buried = fstats->buried;
        ok = prt_bake(scene, &p, out, stats, err);
        fstats->sample_points = fstats->traced_points = scene->vertex_count;
        if (!ok) {
            free(fstats->buried);
            fstats->buried = NULL;
        }
        return ok;
    }

    prt_scene mesh = {0};
    prt_fit_samples sm = {0}, prev = {0};
    prt_bake_record rec = {0}, prev_rec = {0};
    /* Reuse of each round's points in the next (not for glossy-interreflected,
     * bake.h "Reuse"); off on request (to compare). */
    const bool reuse = (depth_max > 0 || dense) && !fit->no_reuse &&
                       !(params->policies & PRT_BAKE_POLICY_BIT(PRT_POLICY_GLOSSY_INTERREFLECTED));
    bool ok = prt_fit_mesh_clone(&mesh, scene, err);
    fit_progress prog = {.outer = params};
    char prefix[48] = "";
    /* Progress: each round's bake an equal share (the last one the rest,
     * but for the dense samples' bake's share). */
    const double rounds = depth_max + 1 + dense;
    for (int round = 0; ok; round++) {
        bool last = round == depth_max;
        int lv = ls ? (dense ? 1 : levels) : last ? 0 : 1;
        if (depth_max)
            snprintf(prefix, sizeof prefix, "refine %d/%d: %s", round + 1, depth_max + 1, lv ? "samples, " : "");
        else
            snprintf(prefix, sizeof prefix, "samples: ");
        prog.prefix = prefix;
        prog.base = round / rounds;
        prog.span = last && !dense ? 1 - prog.base : 1 / rounds;
        const bool have_prev = round > 0 && reuse;
        if (!bake_samples(&mesh, lv, round, params, &prog, have_prev ? &prev : NULL, have_prev ? &prev_rec : NULL,
                          reuse && (!last || dense) ? &rec : NULL, &sm, &sum, &fstats->traced_points, err)) {
            ok = false;
            break;
        }
        prt_fit_samples_free(&prev);
        prt_bake_record_free(&prev_rec);
        fstats->sample_points = sm.mesh.vertex_count;
        uint32_t split = 0;
        if (!last) {
            /* The budget's share of this round: what is left over the
             * rounds left (a round that uses less leaves it to the next). */
            uint64_t max_new = UINT64_MAX;
            if (fit->vertex_budget > 0) {
                uint64_t cap = (uint64_t)floor(((double)fit->vertex_budget - 1) * scene->vertex_count);
                uint64_t used = mesh.vertex_count - scene->vertex_count;
                max_new = cap > used ? (cap - used) / (uint64_t)(depth_max - round) : 0;
            }
            if (!prt_fit_refine(&mesh, &sm, fit->adaptive, max_new, fit->smooth_refine, &split, err)) {
                ok = false;
                break;
            }
            if (split)
                fstats->depth = round + 1;
            else
                last = true; /* nothing to split: these samples serve the fit */
        }
        if (last && dense) {
            /* The level-1 samples of the final mesh choose where level 2
             * goes; the dense sample mesh reuses their points. */
            prt_fit_samples d = {0};
            d.levels = 1;
            snprintf(prefix, sizeof prefix, "dense samples: ");
            prog.base = (round + 1) / rounds;
            prog.span = 1 - prog.base;
            ok = prt_fit_dense_mesh(&mesh, &sm, fit->sample_threshold, &d.mesh, &fstats->dense_triangles, err) &&
                 bake_points(round + 1, params, &prog, reuse ? &sm : NULL, reuse ? &rec : NULL, NULL, &d, &sum,
                             &fstats->traced_points, err);
            prt_bake_record_free(&rec);
            prt_fit_samples_free(&sm);
            if (ok) {
                fstats->sample_points = d.mesh.vertex_count;
                ok = prt_fit_dense_assemble(&mesh, &d, &sm, err);
            }
            prt_fit_samples_free(&d);
            if (!ok)
                break;
        }
        if (last) {
            /* The refined mesh has its samples in sm (or, vertex fit at the
             * last round, is itself sm's mesh at level 0). */
            double tf = prt_now_seconds();
            ok = ls ? prt_fit_least_squares(&mesh, &sm, fit, threads, out, fstats) : take_vertices(&mesh, &sm, out);
            fstats->fit_seconds = prt_now_seconds() - tf;
            if (!ok)
                prt_fail(err, "bake: out of memory fitting %u vertices", mesh.vertex_count);
            if (ok && want_buried) {
                fstats->buried = malloc(mesh.vertex_count + 1);
                ok = fstats->buried != NULL;
                if (ok)
                    memcpy(fstats->buried, sm.buried, mesh.vertex_count);
                else
                    prt_fail(err, "bake: out of memory");
            }
            break;
        }
        /* This round's samples serve the next round's bake. */
        prev = sm;
        prev_rec = rec;
        memset(&sm, 0, sizeof sm);
        memset(&rec, 0, sizeof rec);
    }
    prt_fit_samples_free(&sm);
    prt_fit_samples_free(&prev);
    prt_bake_record_free(&rec);
    prt_bake_record_free(&prev_rec);
    if (!ok) {
        for (int i = 0; i < nout; i++)
            prt_transfer_free(&out[i]);
        prt_fit_mesh_free(&mesh);
        return false;
    }
    fstats->added_vertices = mesh.vertex_count - scene->vertex_count;
    for (int i = 0; i < nout; i++) {
        out[i].fit = fit->fit;
        out[i].refined_vertices = fstats->added_vertices;
        out[i].refine_threshold = depth_max ? fit->adaptive : 0;
        /* What the header has no room for (transfer.h prt_fit_record). */
        out[i].fit_record = (prt_fit_record){
            .sample_levels = ls ? levels : 0,
            .sample_threshold = dense ? fit->sample_threshold : 0,
            .dense_triangles = fstats->dense_triangles,
            .smoothness = ls ? fit->smoothness : 0,
            .max_depth = depth_max,
            .vertex_budget = depth_max ? fit->vertex_budget : 0,
            .smooth_refine = depth_max && fit->smooth_refine,
            .moved_samples = ls && fit->moved_samples,
        };
    }
    /* The refined mesh replaces the scene's (materials and textures stay). */
    if (fstats->added_vertices || mesh.triangle_count != scene->triangle_count) {
        prt_scene old = {0};
        old.positions = scene->positions;
        old.normals = scene->normals;
        old.uvs = scene->uvs;
        old.colors = scene->colors;
        old.indices = scene->indices;
        old.vertex_material = scene->vertex_material;
        scene->vertex_count = mesh.vertex_count;
        scene->triangle_count = mesh.triangle_count;
        scene->positions = mesh.positions;
        scene->normals = mesh.normals;
        scene->uvs = mesh.uvs;
        scene->colors = mesh.colors;
        scene->indices = mesh.indices;
        scene->vertex_material = mesh.vertex_material;
        mesh.positions = mesh.normals = mesh.uvs = mesh.colors = NULL;
        mesh.indices = mesh.vertex_material = NULL;
        prt_fit_mesh_free(&old);
    }
    prt_fit_mesh_free(&mesh);
    if (stats) {
        *stats = sum;
        stats->seconds = prt_now_seconds() - t0;
        stats->rays_per_second = stats->seconds > 0 ? stats->rays / stats->seconds : 0;
        stats->glossy_vertices = out[0].glossy_count;
    }
    return true;
}
