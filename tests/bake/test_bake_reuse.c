/* Reuse of an earlier bake's points (bake/bake.h "Reuse"), on a scene with
 * every kind of point: a glossy sphere over a box, a double-sided sheet
 * (back sides), a small sphere half inside the box (buried points), bake
 * of unshadowed, shadowed and interreflected (2 bounces: the record's
 * transfer between bounces):
 * - reusing every point of a bake of the same mesh gives its bits again,
 *   every output (back sides and glossy matrices included), tracing none
 *   of its points;
 * - reusing the coarse mesh's points in a bake of the mesh subdivided once:
 *   the coarse vertices carry the coarse bake's rows (bit for bit, the
 *   buried ones filled from neighbours excepted), the new points' unshadowed
 *   and shadowed rows are the full bake's bits (the same rays: same mesh,
 *   index and seed), their interreflected rows differ from the full bake's
 *   only through the coarse vertices' values they gather (less than the
 *   bake's standard error, RMS), and 1 and 2 threads give the same bits;
 * - the fitted bake (least squares + refinement, two rounds) traces fewer
 *   points with reuse than without, and vertex sampling + one round of
 *   refinement no more than its first round (the refined mesh's points are
 *   all known). */
#include "bake/bake.h"
#include "bake/bake_fit.h"
#include "bake/bake_fit_internal.h"
#include "test.h"
#include "test_meshes.h"

static void scene(prt_scene *s)
{
    tm_begin(s, 3);
    tm_material(s, 0, 0.8f, 0, 0);
    tm_material(s, 1, 0.5f, 0.3f, 0);
    tm_material(s, 2, 0.6f, 0, 1);
    double bc[3] = {0, -5, 0};
    tm_box(s, bc, 5, 0, 4, 0);
    double c[3] = {0, 1.5, 0};
    tm_sphere(s, c, 1, 0, 6, 12, 0, 1);
    double c2[3] = {2.5, 0, 0.5};
    tm_sphere(s, c2, 0.6, 0, 6, 12, 0, 0);
    double o[3] = {-3, 1, -3}, u[3] = {0, 0.5, 2}, v[3] = {2, 1, 0};
    tm_quad(s, o, u, v, 3, 2);
    tm_bounds(s);
}

static const prt_bake_params base = {.policies = PRT_BAKE_ALL_POLICIES, .order = 3, .samples = 256, .bounces = 2,
                                     .threads = 2, .seed = 11};

static size_t row_len(const prt_transfer *t) { return (size_t)t->channels * t->order * t->order; }

static bool same_transfer(const prt_transfer *a, const prt_transfer *b)
{
    const size_t len = row_len(a), n2 = (size_t)a->order * a->order;
    return a->vertex_count == b->vertex_count && a->glossy_count == b->glossy_count &&
           a->back_count == b->back_count && a->diffuse_stderr == b->diffuse_stderr &&
           memcmp(a->diffuse, b->diffuse, sizeof(float) * a->vertex_count * len) == 0 &&
           (!a->glossy_count || memcmp(a->glossy, b->glossy, sizeof(float) * a->glossy_count * len * n2) == 0) &&
           (!a->back_count || memcmp(a->back_diffuse, b->back_diffuse, sizeof(float) * a->back_count * len) == 0);
}

static const float *glossy_of(const prt_transfer *t, uint32_t v)
{
    const size_t n2 = (size_t)t->order * t->order;
    return t->glossy_slot[v] >= 0 ? t->glossy + (size_t)t->glossy_slot[v] * row_len(t) * n2 : NULL;
}

int main(void)
{
    prt_error err;
    uint32_t fine_points = 0;
    prt_scene m0;
    scene(&m0);
    const int n = prt_bake_policy_count(&base);
    prt_transfer t0[3], t1[3];
    prt_bake_record rec = {0}, rec1 = {0};
    uint8_t *buried0 = calloc(m0.vertex_count, 1);
    prt_bake_params p = base;
    p.record = &rec;
    p.buried = buried0;
    prt_bake_stats st0, st1;
    bool ok = prt_bake(&m0, &p, t0, &st0, &err);
    CHECK(ok, "coarse bake: %s", err.message);
    if (!ok)
        return prt_test_end("test_bake_reuse");
    printf("coarse: %u vertices, %u bake points, %u buried (%u moved), %llu rays\n", m0.vertex_count,
           st0.bake_points, st0.buried_points, st0.buried_moved, (unsigned long long)st0.rays);
    CHECK(st0.buried_points > 0 && st0.bake_points > m0.vertex_count && t0[0].glossy_count > 0,
          "the scene has buried points, back sides and glossy vertices");

    /* Every point reused: the same bits, nothing traced in pass 0. */
    int32_t *same = malloc(sizeof(int32_t) * m0.vertex_count);
    for (uint32_t v = 0; v < m0.vertex_count; v++)
        same[v] = (int32_t)v;
    prt_bake_reuse all = {.record = &rec, .t = t0, .from = same};
    p = base;
    p.reuse = &all;
    p.record = &rec1;
    ok = prt_bake(&m0, &p, t1, &st1, &err);
    CHECK(ok, "bake reusing every point: %s", err.message);
    for (int k = 0; ok && k < n; k++)
        CHECK(same_transfer(&t0[k], &t1[k]), "%s: every point reused gives the bits again",
              prt_policy_name(t0[k].policy));
    /* The error estimate traces every vertex of a mesh under 512 vertices again. */
    CHECK(!ok || (st1.reused_points == st0.bake_points && st1.rays == (uint64_t)m0.vertex_count * base.samples),
          "every point reused (%u of %u), rays of the error estimate only (%llu of %llu)", st1.reused_points,
          st0.bake_points, (unsigned long long)st1.rays, (unsigned long long)st0.rays);
    CHECK(!ok || (rec1.point_count == rec.point_count && memcmp(rec1.state, rec.state, rec.point_count) == 0 &&
                  memcmp(rec1.bounce, rec.bounce, sizeof(float) * rec.point_count * 3 * 9) == 0),
          "the record again: buried states, transfer after bounce 1");
    for (int k = 0; ok && k < n; k++)
        prt_transfer_free(&t1[k]);
    prt_bake_record_free(&rec1);
    free(same);

    /* The mesh subdivided once, its coarse vertices (first) reused. */
    prt_scene m1;
    CHECK(prt_fit_mesh_clone(&m1, &m0, &err) && prt_scene_subdivide(&m1, 1, &err), "%s", err.message);
    const uint32_t V0 = m0.vertex_count, V1 = m1.vertex_count;
    int32_t *from = malloc(sizeof(int32_t) * V1);
    for (uint32_t v = 0; v < V1; v++)
        from[v] = v < V0 ? (int32_t)v : -1;
    prt_transfer tf[3], tr[3], tr1[3];
    uint8_t *buried_f = calloc(V1, 1), *buried_r = calloc(V1, 1);
    p = base;
    p.buried = buried_f;
    prt_bake_stats stf, str;
    ok = prt_bake(&m1, &p, tf, &stf, &err);
    fine_points = ok ? stf.bake_points : 0;
    CHECK(ok, "fine bake: %s", err.message);
    prt_bake_reuse part = {.record = &rec, .t = t0, .from = from};
    p.reuse = &part;
    p.buried = buried_r;
    ok = ok && prt_bake(&m1, &p, tr, &str, &err);
    CHECK(ok, "fine bake reusing the coarse points: %s", err.message);
    if (ok) {
        printf("fine: %u vertices, %u bake points, %u reused; rays %llu (full bake %llu)\n", V1, str.bake_points,
               str.reused_points, (unsigned long long)str.rays, (unsigned long long)stf.rays);
        CHECK(str.reused_points == st0.bake_points, "every coarse point reused (%u of %u)", str.reused_points,
              st0.bake_points);
        long coarse_bad = 0, new_bad = 0, new_checked = 0;
        for (int k = 0; k < n; k++) {
            const size_t len = row_len(&tr[k]), glen = len * tr[k].order * tr[k].order;
            double d2 = 0, cnt = 0;
            for (uint32_t v = 0; v < V1; v++) {
                const float *a = tr[k].diffuse + v * len, *ga = glossy_of(&tr[k], v);
                if (v < V0) {
                    if (buried0[v] == 1)
                        continue; /* filled again from its new neighbours */
                    const float *g0 = glossy_of(&t0[k], v);
                    coarse_bad += memcmp(a, t0[k].diffuse + v * len, sizeof(float) * len) != 0 ||
                                  (ga && memcmp(ga, g0, sizeof(float) * glen) != 0);
                    continue;
                }
                if (buried_f[v] || buried_r[v])
                    continue;
                const float *b = tf[k].diffuse + v * len;
                if (tr[k].policy != PRT_POLICY_INTERREFLECTED) {
                    new_checked++;
                    new_bad += memcmp(a, b, sizeof(float) * len) != 0;
                    continue;
                }
                for (size_t i = 0; i < len; i++, cnt++)
                    d2 += (double)(a[i] - b[i]) * (a[i] - b[i]);
            }
            if (tr[k].policy == PRT_POLICY_INTERREFLECTED) {
                double rms = cnt > 0 ? sqrt(d2 / cnt) : 0;
                printf("interreflected, new points: RMS difference to the full bake %.3g, its standard error %.3g\n",
                       rms, tf[k].diffuse_stderr);
                /* A new point's bounce differs from the full bake's only where its hits
                 * interpolate a coarse corner (at most one of a fine triangle's three, a
                 * third of the weight on average at best), whose value differs by the two
                 * bakes' noise (sqrt 2 sigma), times the albedo (0.8): < 0.4 sigma. */
                CHECK(cnt > 0 && rms < 0.4 * tf[k].diffuse_stderr,
                      "interreflected at new points within 0.4 standard errors of the full bake (%.3g, %.3g)", rms,
                      tf[k].diffuse_stderr);
            }
        }
        CHECK(coarse_bad == 0, "coarse vertices carry the coarse bake's rows (%ld differ)", coarse_bad);
        CHECK(new_checked > 0 && new_bad == 0, "new points: unshadowed and shadowed rows are the full bake's (%ld of %ld "
              "differ)", new_bad, new_checked);
        /* Thread count: 1 thread, the same bits. */
        prt_bake_params p1 = p;
        p1.threads = 1;
        p1.buried = NULL;
        CHECK(prt_bake(&m1, &p1, tr1, NULL, &err), "%s", err.message);
        for (int k = 0; k < n; k++) {
            CHECK(same_transfer(&tr[k], &tr1[k]), "%s with reuse: the same bits on 1 and 2 threads",
                  prt_policy_name(tr[k].policy));
            prt_transfer_free(&tr1[k]);
        }
        for (int k = 0; k < n; k++) {
            prt_transfer_free(&tf[k]);
            prt_transfer_free(&tr[k]);
        }
    }
    free(from);
    free(buried_f);
    free(buried_r);
    prt_fit_mesh_free(&m1);

    /* A bake of other parameters cannot reuse the record. */
    int32_t *ident = malloc(sizeof(int32_t) * V0);
    for (uint32_t v = 0; v < V0; v++)
        ident[v] = (int32_t)v;
    prt_bake_reuse other = {.record = &rec, .t = t0, .from = ident};
    p = base;
    p.samples = 128;
    p.reuse = &other;
    CHECK(!prt_bake(&m0, &p, t1, NULL, &err) && strstr(err.message, "reused"), "other samples refused: %s",
          err.message);
    free(ident);
    for (int k = 0; k < n; k++)
        prt_transfer_free(&t0[k]);
    prt_bake_record_free(&rec);
    free(buried0);
    tm_free(&m0);

    /* The fitted bake: fewer points traced with reuse. */
    uint64_t traced[2];
    for (int r = 0; r < 2; r++) {
        prt_scene s;
        scene(&s);
        prt_bake_fit_params fp = {.fit = PRT_FIT_LEAST_SQUARES, .adaptive = 0.02f, .max_depth = 2, .no_reuse = r};
        prt_bake_fit_stats fs = {0};
        prt_transfer t[3];
        ok = prt_bake_fitted(&s, &base, &fp, t, NULL, &fs, &err);
        CHECK(ok, "fitted bake: %s", err.message);
        traced[r] = ok ? fs.traced_points : 0;
        printf("fitted, %s: %u vertices in, %u added in %d rounds, %llu points traced\n",
               r ? "no reuse" : "reuse", fs.input_vertices, fs.added_vertices, fs.depth,
               (unsigned long long)fs.traced_points);
        for (int k = 0; ok && k < n; k++)
            prt_transfer_free(&t[k]);
        tm_free(&s);
    }
    CHECK(traced[0] > 0 && traced[0] < traced[1], "reuse traces fewer points (%llu, without %llu)",
          (unsigned long long)traced[0], (unsigned long long)traced[1]);
    /* Vertex sampling, one round: the last bake (the refined mesh itself) is
     * all points of the first (its vertices and split midpoints): nothing
     * more is traced than the mesh subdivided once. */
    {
        prt_scene s;
        scene(&s);
        prt_bake_fit_params fp = {.fit = PRT_FIT_VERTEX, .adaptive = 0.02f, .max_depth = 1};
        prt_bake_fit_stats fs = {0};
        prt_transfer t[3];
        ok = prt_bake_fitted(&s, &base, &fp, t, NULL, &fs, &err);
        CHECK(ok && fs.added_vertices > 0 && fs.traced_points == fine_points,
              "vertex sampling + one round traces the first round's %u points only (%llu, %u added)", fine_points,
              (unsigned long long)fs.traced_points, fs.added_vertices);
        for (int k = 0; ok && k < n; k++)
            prt_transfer_free(&t[k]);
        tm_free(&s);
    }
    return prt_test_end("test_bake_reuse");
}
