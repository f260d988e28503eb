/* Dense least-squares samples only where needed (bake_fit.h,
 * sample_threshold; src/bake/bake_dense.c):
 * - the choice, analytic: on a flat grid of spacing h carrying
 *   f = 1 + c max(x, 0)^2 (order 1, albedo rho), an edge's midpoint misses
 *   its ends' mean by c dx^2 / 4 where both ends have x >= 0 and by nothing
 *   elsewhere, and the largest exit-radiance bound is rho (1 + c), so a
 *   triangle with x >= 0 scores c h^2 / (4 T (1 + c)): just under the
 *   critical threshold T* = c h^2 / (4 (1 + c)) exactly those triangles are
 *   chosen, just over it none, and a linear signal chooses none at all;
 * - the dense sample mesh is crack-free on a closed box (faces with their
 *   own vertices: seams), keeps the level-1 samples first and bit for bit,
 *   and lies between level 1 and level 2 in points;
 * - assembled level-2 samples: a linear signal stays linear at every
 *   level-2 point and the fit reproduces it; with nothing chosen the fit
 *   equals the level-1 fit (the interpolated midpoints carry the level-1
 *   piecewise-linear signal, whose integral is the same), with everything
 *   chosen the samples are the uniform level-2 ones bit for bit;
 * - the whole bake (sphere over a box, shadowed): fewer points traced than
 *   level 2, more than level 1, never worse than vertex sampling, the same
 *   bits on 1 and 2 threads. */
#include "bake/bake_fit.h"
#include "bake/bake_fit_internal.h"
#include "test.h"
#include "test_meshes.h"
#include "sphere_over_box.h"

typedef double (*signal_fn)(int entry, const float *p);

static double quad_bump(int entry, const float *p)
{
    (void)entry;
    return 1 + (p[0] > 0 ? (double)p[0] * p[0] : 0); /* c = 1 */
}

static double linear(int i, const float *p)
{
    return 0.3 * i - 0.1 + (0.5 + 0.1 * i) * p[0] - 0.2 * i * p[1] + (1.0 - 0.05 * i) * p[2];
}

static double wavy(int i, const float *p)
{
    return 1 + 0.3 * sin(3 * p[0] + i) * cos(2 * p[2]) + 0.1 * i * p[0] * p[2];
}

/* s->mesh's samples of f (order N, one channel, no noise, nothing buried). */
static void fill(prt_fit_samples *s, int order, signal_fn f)
{
    const uint32_t V = s->mesh.vertex_count;
    const int n2 = order * order;
    s->count = 1;
    prt_transfer *t = &s->t[0];
    memset(t, 0, sizeof *t);
    t->policy = PRT_POLICY_SHADOWED;
    t->order = order;
    t->channels = 1;
    t->vertex_count = V;
    t->diffuse = malloc(sizeof(float) * V * n2);
    t->glossy_slot = malloc(sizeof(int32_t) * V);
    s->buried = calloc(V + 1, 1);
    for (uint32_t v = 0; v < V; v++) {
        t->glossy_slot[v] = -1;
        for (int i = 0; i < n2; i++)
            t->diffuse[(size_t)v * n2 + i] = (float)f(i, &s->mesh.positions[3 * (size_t)v]);
    }
}

static void level_samples(const prt_scene *mesh, int levels, int order, signal_fn f, prt_fit_samples *s)
{
    prt_error err;
    memset(s, 0, sizeof *s);
    s->levels = levels;
    CHECK(prt_fit_mesh_clone(&s->mesh, mesh, &err) && prt_scene_subdivide(&s->mesh, levels, &err), "%s",
          err.message);
    fill(s, order, f);
}

/* The grid [-1, 1]^2 in x, z at y = 0, n x n cells, albedo 0.8. */
static void grid(prt_scene *s, int n)
{
    tm_begin(s, 1);
    tm_material(s, 0, 0.8f, 0, 0);
    double o[3] = {-1, 0, -1}, u[3] = {0, 0, 2}, v[3] = {2, 0, 0};
    tm_quad(s, o, u, v, n, 0);
    tm_bounds(s);
}

/* Triangles chosen at threshold; bit 31 set when they are not exactly
 * those with x >= 0 (*want of them). */
static uint32_t chosen(const prt_scene *mesh, const prt_fit_samples *s1, float threshold, uint32_t *want)
{
    uint8_t *sel = malloc(mesh->triangle_count);
    uint32_t count = 0, mismatch = 0;
    prt_error err;
    CHECK(prt_fit_select_dense(mesh, s1, threshold, sel, &count, &err), "select: %s", err.message);
    *want = 0;
    for (uint32_t t = 0; t < mesh->triangle_count; t++) {
        const uint32_t *c = &mesh->indices[3 * t];
        bool right = mesh->positions[3 * c[0]] >= 0 && mesh->positions[3 * c[1]] >= 0 &&
                     mesh->positions[3 * c[2]] >= 0;
        *want += right;
        mismatch += sel[t] != right;
    }
    free(sel);
    return count | (mismatch ? 0x80000000u : 0);
}

static void check_choice(void)
{
    prt_scene g;
    grid(&g, 8); /* h = 0.25, x = 0 a grid line */
    const double h = 0.25, c = 1, t_crit = c * h * h / (4 * (1 + c));
    prt_fit_samples s1;
    level_samples(&g, 1, 1, quad_bump, &s1);
    uint32_t want, got = chosen(&g, &s1, (float)(0.95 * t_crit), &want);
    CHECK(got == want && want == g.triangle_count / 2,
          "at 0.95 T* exactly the triangles with x >= 0 are chosen (%u%s, want %u of %u)", got & 0x7fffffffu,
          got >> 31 ? ", others too" : "", want, g.triangle_count);
    got = chosen(&g, &s1, (float)(1.05 * t_crit), &want) & 0x7fffffffu;
    CHECK(got == 0, "at 1.05 T* none is chosen (%u)", got);
    prt_fit_samples_free(&s1);
    level_samples(&g, 1, 1, linear, &s1);
    got = chosen(&g, &s1, 1e-6f, &want) & 0x7fffffffu;
    CHECK(got == 0, "a linear signal chooses no triangle, even at threshold 1e-6 (%u)", got);
    prt_fit_samples_free(&s1);
    tm_free(&g);
}

static void check_dense_mesh(void)
{
    prt_scene box;
    tm_begin(&box, 1);
    tm_material(&box, 0, 0.8f, 0, 0);
    double c0[3] = {0, 0, 0};
    tm_box(&box, c0, 1, 0, 4, 0);
    tm_bounds(&box);
    prt_fit_samples s1, s2;
    level_samples(&box, 1, 1, quad_bump, &s1);
    level_samples(&box, 2, 1, quad_bump, &s2);
    prt_scene d = {0};
    uint32_t sel = 0;
    prt_error err;
    /* h = 0.5: T* = 1/32; the faces x = +-1 carry a constant, the other
     * four their x >= 0 halves' 16 triangles each. */
    bool ok = prt_fit_dense_mesh(&box, &s1, 0.9f / 32, &d, &sel, &err);
    CHECK(ok, "dense mesh: %s", ok ? "" : err.message);
    if (ok) {
        printf("box: %u of %u triangles chosen; samples %u (level 1), %u (dense), %u (level 2)\n", sel,
               box.triangle_count, s1.mesh.vertex_count, d.vertex_count, s2.mesh.vertex_count);
        CHECK(sel == 64, "64 triangles chosen on the box (%u)", sel);
        CHECK(unshared_edges(&s1.mesh) == 0, "level-1 samples closed");
        long bad = unshared_edges(&d);
        CHECK(bad == 0, "dense samples crack-free (%ld edges not shared by two)", bad);
        CHECK(fabs(total_area(&d) - total_area(&box)) < 1e-6 * total_area(&box), "area unchanged");
        CHECK(d.vertex_count > s1.mesh.vertex_count && d.vertex_count < s2.mesh.vertex_count,
              "between level 1 and level 2 in points");
        CHECK(memcmp(d.positions, s1.mesh.positions, 12 * (size_t)s1.mesh.vertex_count) == 0 &&
                  memcmp(d.normals, s1.mesh.normals, 12 * (size_t)s1.mesh.vertex_count) == 0,
              "the level-1 samples first, bit for bit");
        int32_t *from = prt_fit_match_points(&s2.mesh, &d);
        uint32_t missing = 0;
        for (uint32_t v = 0; from && v < d.vertex_count; v++)
            missing += from[v] < 0;
        CHECK(from && missing == 0, "every dense sample is a level-2 sample, bit for bit (%u are not)", missing);
        free(from);
    }
    prt_fit_mesh_free(&d);
    prt_fit_samples_free(&s1);
    prt_fit_samples_free(&s2);
    tm_free(&box);
}

/* The dense samples of f on mesh (chosen at threshold from f's level-1
 * samples), assembled into level-2 samples. */
static bool assembled(const prt_scene *mesh, int order, signal_fn f, float threshold, prt_fit_samples *out,
                      uint32_t *sel)
{
    prt_fit_samples s1, d = {0};
    prt_error err;
    level_samples(mesh, 1, order, f, &s1);
    d.levels = 1;
    bool ok = prt_fit_dense_mesh(mesh, &s1, threshold, &d.mesh, sel, &err);
    CHECK(ok, "dense mesh: %s", ok ? "" : err.message);
    if (ok) {
        fill(&d, order, f);
        ok = prt_fit_dense_assemble(mesh, &d, out, &err);
        CHECK(ok, "assemble: %s", ok ? "" : err.message);
    }
    prt_fit_samples_free(&s1);
    prt_fit_samples_free(&d);
    return ok;
}

static bool fit(const prt_scene *mesh, const prt_fit_samples *s, prt_transfer *out)
{
    prt_bake_fit_params fp = {.fit = PRT_FIT_LEAST_SQUARES};
    prt_bake_fit_stats fs = {0};
    memset(out, 0, sizeof *out);
    bool ok = prt_fit_least_squares(mesh, s, &fp, 2, out, &fs);
    CHECK(ok, "fit");
    return ok;
}

static void check_assembly(void)
{
    prt_scene g;
    grid(&g, 6);
    const int order = 2, n2 = 4;
    uint32_t sel;
    /* Linear: every level-2 point linear (floats: 6e-8 relative of the
     * ends' values and the mean's rounding), the fit exact (the bound of
     * test_bake_fit.c's check_linear: the CG tolerance times the Jacobi
     * system's condition number, 2e-5). The threshold is low enough that
     * the level-1 samples' float rounding chooses some triangles. */
    prt_fit_samples a;
    if (assembled(&g, order, linear, 1e-9f, &a, &sel)) {
        double worst = 0;
        for (uint32_t v = 0; v < a.mesh.vertex_count; v++)
            for (int i = 0; i < n2; i++) {
                double want = linear(i, &a.mesh.positions[3 * (size_t)v]);
                worst = fmax(worst, fabs(prt_fit_sample_value(&a, 0, v, (size_t)i) - want) / (1 + fabs(want)));
            }
        CHECK(worst < 1e-6, "a linear signal's assembled samples are linear (worst %.3g, %u chosen)", worst, sel);
        prt_transfer t;
        if (fit(&g, &a, &t)) {
            double w2 = 0;
            for (uint32_t v = 0; v < g.vertex_count; v++)
                for (int i = 0; i < n2; i++) {
                    double want = linear(i, &g.positions[3 * (size_t)v]);
                    w2 = fmax(w2, fabs(t.diffuse[(size_t)v * n2 + i] - want) / (1 + fabs(want)));
                }
            CHECK(w2 < 1e-4, "the fit reproduces the linear signal (worst %.3g)", w2);
            prt_transfer_free(&t);
        }
        prt_fit_samples_free(&a);
    }
    /* Nothing chosen: the level-1 fit (same integral; left: the CG
     * tolerance as above). */
    prt_fit_samples s1;
    level_samples(&g, 1, order, wavy, &s1);
    prt_transfer t1, t2;
    if (assembled(&g, order, wavy, 1e9f, &a, &sel) && fit(&g, &s1, &t1)) {
        CHECK(sel == 0, "nothing chosen at threshold 1e9 (%u)", sel);
        if (fit(&g, &a, &t2)) {
            double worst = 0;
            for (size_t k = 0; k < (size_t)g.vertex_count * n2; k++)
                worst = fmax(worst, fabs(t1.diffuse[k] - t2.diffuse[k]) / (1 + fabs(t1.diffuse[k])));
            CHECK(worst < 1e-4, "nothing chosen: the level-1 fit (worst %.3g)", worst);
            prt_transfer_free(&t2);
        }
        prt_transfer_free(&t1);
        prt_fit_samples_free(&a);
    }
    prt_fit_samples_free(&s1);
    /* Everything chosen (wavy varies everywhere): the level-2 samples. */
    prt_fit_samples s2;
    level_samples(&g, 2, order, wavy, &s2);
    if (assembled(&g, order, wavy, 1e-6f, &a, &sel)) {
        CHECK(sel == g.triangle_count, "every triangle chosen at 1e-6 (%u of %u)", sel, g.triangle_count);
        bool same = a.mesh.vertex_count == s2.mesh.vertex_count;
        for (uint32_t v = 0; same && v < s2.mesh.vertex_count; v++)
            for (int i = 0; i < n2; i++) {
                float x = prt_fit_sample_value(&a, 0, v, (size_t)i);
                same = same && memcmp(&x, &s2.t[0].diffuse[(size_t)v * n2 + i], sizeof x) == 0;
            }
        CHECK(same, "everything chosen: the level-2 samples bit for bit");
        prt_fit_samples_free(&a);
    }
    prt_fit_samples_free(&s2);
    tm_free(&g);
}

static void check_bake(void)
{
    enum { CASES = 4 };
    const char *name[CASES] = {"vertex", "least squares, level 1", "least squares, level 2",
                               "least squares, level 2 where chosen (0.01)"};
    const prt_bake_fit_params fits[CASES] = {
        {.fit = PRT_FIT_VERTEX},
        {.fit = PRT_FIT_LEAST_SQUARES},
        {.fit = PRT_FIT_LEAST_SQUARES, .sample_levels = 2},
        {.fit = PRT_FIT_LEAST_SQUARES, .sample_levels = 2, .sample_threshold = 0.01f},
    };
    prt_bake_params bp = {.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED), .order = 3, .samples = 2048,
                          .threads = 2, .seed = 5};
    double rms[CASES] = {0};
    uint64_t traced[CASES] = {0};
    prt_error err;
    for (int k = 0; k < CASES; k++) {
        prt_scene s;
        sphere_over_box(&s, 8);
        prt_transfer t;
        prt_bake_fit_stats fs = {0};
        bool ok = prt_bake_fitted(&s, &bp, &fits[k], &t, NULL, &fs, &err);
        CHECK(ok, "%s: %s", name[k], ok ? "" : err.message);
        if (!ok) {
            tm_free(&s);
            continue;
        }
        rms[k] = plane_rms(&s, &t);
        traced[k] = fs.traced_points;
        printf("%s: %llu points traced, %u sample points, %u triangles with level-2 samples, plane RMS %.5f\n",
               name[k], (unsigned long long)fs.traced_points, fs.sample_points, fs.dense_triangles, rms[k]);
        /* What the .prt's fit record keeps (transfer.h prt_fit_record). */
        const prt_fit_record *fr = &t.fit_record;
        CHECK(fr->sample_levels == (k ? (fits[k].sample_levels ? fits[k].sample_levels : 1) : 0) &&
                  fr->sample_threshold == fits[k].sample_threshold && fr->dense_triangles == fs.dense_triangles &&
                  fr->max_depth == 0 && fr->vertex_budget == 0,
              "%s: fit record (levels %d, threshold %g, %u dense triangles)", name[k], fr->sample_levels,
              fr->sample_threshold, fr->dense_triangles);
        if (k == 3) {
            CHECK(fs.dense_triangles > 0 && fs.dense_triangles < s.triangle_count / 2,
                  "level 2 in some triangles, not most (%u of %u)", fs.dense_triangles, s.triangle_count);
            prt_scene s1;
            sphere_over_box(&s1, 8);
            prt_bake_params b1 = bp;
            b1.threads = 1;
            prt_transfer t1;
            CHECK(prt_bake_fitted(&s1, &b1, &fits[k], &t1, NULL, NULL, &err), "%s", err.message);
            size_t len = (size_t)t.vertex_count * t.order * t.order;
            CHECK(t1.vertex_count == t.vertex_count && memcmp(t1.diffuse, t.diffuse, sizeof(float) * len) == 0,
                  "%s: the same bits on 1 and 2 threads", name[k]);
            prt_transfer_free(&t1);
            tm_free(&s1);
        }
        prt_transfer_free(&t);
        tm_free(&s);
    }
    CHECK(traced[1] < traced[3] && traced[3] < traced[2], "points traced: level 1 %llu < chosen %llu < level 2 %llu",
          (unsigned long long)traced[1], (unsigned long long)traced[3], (unsigned long long)traced[2]);
    /* As test_bake_fit.c: the shadow edge's interpolation error (~0.0056
     * RMS for vertex sampling) is several times the bake's noise. */
    CHECK(rms[3] < rms[0], "never worse than vertex sampling (%.5f vs %.5f)", rms[3], rms[0]);
    /* A sample threshold wants 2 levels. */
    prt_scene s;
    sphere_over_box(&s, 8);
    prt_bake_fit_params bad = {.fit = PRT_FIT_LEAST_SQUARES, .sample_threshold = 0.01f, .sample_levels = 3};
    prt_transfer t;
    CHECK(!prt_bake_fitted(&s, &bp, &bad, &t, NULL, NULL, &err), "3 levels with a sample threshold refused");
    tm_free(&s);
}

int main(void)
{
    check_choice();
    check_dense_mesh();
    check_assembly();
    check_bake();
    return prt_test_end("test_bake_dense");
}
