/* The fitted bake (bake/bake_fit.h):
 * - least squares reproduces a linear signal exactly (any mesh without the
 *   regulariser, a flat one with it), even with buried samples holding
 *   garbage (they must not pull the visible vertices);
 * - adaptive refinement of closed meshes is crack-free: every edge of a
 *   non-degenerate triangle is shared by exactly two of them (matched by
 *   position, across the box's unshared face vertices too), the area is
 *   unchanged, and the vertices went to the shadow boundary;
 * - the same bits on 1 and 2 threads (least squares + refinement);
 * - a vertex budget caps what refinement adds (largest disagreements first)
 *   and still beats vertex sampling;
 * - sphere over a plane (test_bake_sphere_plane.c's analytic exit radiance
 *   a (1 - r^2 h / D^3)) sampled between the vertices: least squares and
 *   refinement are never worse than vertex sampling, and better;
 * - back sides of double-sided materials survive the fit (every policy
 *   stores them): one per coarse vertex, in vertex order, each the front's
 *   mirror (a lone flat sheet, unshadowed: band 0 equal, band 1 negated,
 *   within 5 of the bake's standard errors), for vertex sampling and least
 *   squares, with all four policies at once (the fit's sample transfers
 *   hold one per policy);
 * - adaptive refinement compares back sides too: a double-sided sheet whose
 *   front is uniformly lit is split where its back side is shadowed;
 * - smooth refinement (smooth_refine) puts the new vertices of a coarse
 *   sphere on the edges' Phong tessellation, outside the flat midpoints and
 *   closer to the sphere, crack-free and the same on 1 and 2 threads;
 * - moved_samples: buried samples moved just outside enter the fit, filled
 *   ones never do. */
#include "bake/bake_fit.h"
#include "bake/bake_fit_internal.h"
#include "test.h"
#include "test_meshes.h"
#include "sphere_over_box.h"

/* Linear signal per entry i: c_i + g_i . p. */
static double linear(int i, const float *p)
{
    return 0.3 * i - 0.1 + (0.5 + 0.1 * i) * p[0] - 0.2 * i * p[1] + (1.0 - 0.05 * i) * p[2];
}

/* Samples of a linear signal on mesh subdivided `levels` times; every
 * sample flagged in `bury` (a function of the sample index) buried and set
 * to garbage. */
static void linear_samples(const prt_scene *mesh, int levels, int n2, bool bury_midpoints, prt_fit_samples *sm)
{
    prt_error err;
    memset(sm, 0, sizeof *sm);
    sm->levels = levels;
    CHECK(prt_fit_mesh_clone(&sm->mesh, mesh, &err) && prt_scene_subdivide(&sm->mesh, levels, &err), "%s",
          err.message);
    uint32_t V = sm->mesh.vertex_count;
    sm->count = 1;
    prt_transfer *t = &sm->t[0];
    t->order = (int)lround(sqrt(n2));
    t->channels = 1;
    t->vertex_count = V;
    t->diffuse = malloc(sizeof(float) * V * n2);
    t->glossy_slot = malloc(sizeof(int32_t) * V);
    sm->buried = calloc(V, 1);
    for (uint32_t v = 0; v < V; v++) {
        t->glossy_slot[v] = -1;
        /* Every third sample that is not a mesh vertex: buried, garbage. */
        bool bad = bury_midpoints && v >= mesh->vertex_count && v % 3 == 0;
        sm->buried[v] = bad ? 1 : 0;
        for (int i = 0; i < n2; i++)
            t->diffuse[(size_t)v * n2 + i] = bad ? 1e3f : (float)linear(i, &sm->mesh.positions[3 * v]);
    }
}

static void samples_free(prt_fit_samples *sm)
{
    prt_fit_mesh_free(&sm->mesh);
    prt_transfer_free(&sm->t[0]);
    free(sm->buried);
}

static void check_linear(const char *what, const prt_scene *mesh, int levels, float smoothness, bool bury)
{
    const int n2 = 9;
    prt_fit_samples sm;
    linear_samples(mesh, levels, n2, bury, &sm);
    prt_bake_fit_params fp = {.fit = PRT_FIT_LEAST_SQUARES, .smoothness = smoothness};
    prt_bake_fit_stats fs = {0};
    prt_transfer out = {0};
    CHECK(prt_fit_least_squares(mesh, &sm, &fp, 2, &out, &fs), "%s: fit", what);
    double worst = 0;
    for (uint32_t v = 0; out.diffuse && v < mesh->vertex_count; v++)
        for (int i = 0; i < n2; i++) {
            double want = linear(i, &mesh->positions[3 * v]);
            double e = fabs(out.diffuse[(size_t)v * n2 + i] - want) / (1 + fabs(want));
            worst = fmax(worst, e);
        }
    printf("%s: worst relative error %.3g, %d CG iterations, residual %.2g\n", what, worst, fs.cg_iterations,
           fs.cg_residual);
    /* Exact in exact arithmetic. Left: float storage (6e-8) and the CG
     * tolerance (1e-8 relative residual) times the condition number of the
     * Jacobi-scaled system, at most ~2 / PRT_FIT_ANCHOR = 2000 (the anchor
     * bounds the smallest eigenvalue, Wathen's bound the largest): 2e-5. */
    CHECK(worst < 1e-4, "%s: linear signal reproduced (worst %.3g)", what, worst);
    CHECK(fs.cg_iterations > 0 && fs.cg_iterations < PRT_FIT_CG_MAX_ITERATIONS, "%s: CG converged (%d)", what,
          fs.cg_iterations);
    prt_transfer_free(&out);
    samples_free(&sm);
}

static bool same_bits(const prt_transfer *a, const prt_transfer *b)
{
    size_t n2 = (size_t)a->order * a->order;
    return a->vertex_count == b->vertex_count && a->glossy_count == b->glossy_count &&
           memcmp(a->diffuse, b->diffuse, sizeof(float) * a->vertex_count * a->channels * n2) == 0 &&
           (!a->glossy_count ||
            memcmp(a->glossy, b->glossy, sizeof(float) * a->glossy_count * a->channels * n2 * n2) == 0);
}

/* A lone double-sided sheet, every policy, fitted: its back sides. */
static void check_back_sides(int fit)
{
    prt_scene s;
    tm_begin(&s, 1);
    tm_material(&s, 0, 0.8f, 0, 1);
    double o[3] = {-1, 0, -1}, u[3] = {0, 0, 2}, v[3] = {2, 0, 0};
    tm_quad(&s, o, u, v, 3, 0);
    tm_bounds(&s);
    prt_bake_params bp = {.policies = PRT_BAKE_POLICY_MASK, .order = 2, .samples = 1024, .bounces = 1,
                          .threads = 2, .seed = 3};
    prt_bake_fit_params fp = {.fit = fit};
    prt_transfer t[PRT_POLICY_COUNT] = {{0}};
    prt_error err;
    bool ok = prt_bake_fitted(&s, &bp, &fp, t, NULL, NULL, &err);
    CHECK(ok, "fit %d, back sides: %s", (int)fit, err.message);
    for (int k = 0; ok && k < PRT_POLICY_COUNT; k++) {
        CHECK(t[k].back_count == s.vertex_count, "fit %d, %s: %u back sides for %u vertices", (int)fit,
              prt_policy_name(t[k].policy), t[k].back_count, s.vertex_count);
        if (t[k].policy != PRT_POLICY_UNSHADOWED || t[k].back_count != s.vertex_count)
            continue;
        const double tol = 5 * t[k].diffuse_stderr + 1e-6;
        for (uint32_t b = 0; b < t[k].back_count; b++) {
            const float *front = t[k].diffuse + 4 * (size_t)t[k].back_vertex[b], *back = t[k].back_diffuse + 4 * b;
            CHECK(t[k].back_vertex[b] == b, "back side %u has vertex %u", b, t[k].back_vertex[b]);
            CHECK(fabs(back[0] - front[0]) <= tol, "back side %u, band 0: %g, front %g", b, back[0], front[0]);
            for (int i = 1; i < 4; i++)
                CHECK(fabs(back[i] + front[i]) <= tol, "back side %u, band 1 entry %d: %g, front %g", b, i, back[i],
                      front[i]);
        }
    }
    for (int k = 0; k < PRT_POLICY_COUNT; k++)
        prt_transfer_free(&t[k]);
    tm_free(&s);
}

/* Adaptive refinement sees back sides: a double-sided sheet facing up
 * (+y, open sky: its front rows are the same everywhere) over a
 * single-sided sphere that only its back side sees. Refinement must split
 * the sheet under the sphere, where the back side's shadow varies, and
 * nowhere without the sphere (both sides uniform then). */
static uint32_t back_side_refinement(bool sphere, uint32_t *near_centre, uint32_t *on_sheet)
{
    prt_scene s;
    tm_begin(&s, 2);
    tm_material(&s, 0, 0.8f, 0, 1);
    tm_material(&s, 1, 0.5f, 0, 0);
    double o[3] = {-3, 0, -3}, u[3] = {0, 0, 6}, v[3] = {6, 0, 0}, c[3] = {0, -1.2, 0};
    tm_quad(&s, o, u, v, 6, 0);
    if (sphere)
        tm_sphere(&s, c, 1, 0, 8, 16, 0, 1);
    tm_bounds(&s);
    uint32_t v0 = s.vertex_count;
    prt_bake_params bp = {.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED), .order = 2, .samples = 4096,
                          .threads = 2, .seed = 9};
    prt_bake_fit_params fp = {.fit = PRT_FIT_VERTEX, .adaptive = 0.02f, .max_depth = 2};
    prt_bake_fit_stats fs = {0};
    prt_transfer t = {0};
    prt_error err;
    bool ok = prt_bake_fitted(&s, &bp, &fp, &t, NULL, &fs, &err);
    CHECK(ok, "back-side refinement: %s", err.message);
    *near_centre = *on_sheet = 0;
    for (uint32_t w = v0; ok && w < s.vertex_count; w++) {
        const float *p = &s.positions[3 * w];
        *on_sheet += fabsf(p[1]) < 1e-6f;
        *near_centre += fabsf(p[1]) < 1e-6f && p[0] * p[0] + p[2] * p[2] < 2.5f * 2.5f;
    }
    printf("back-side refinement, %s sphere below: %u vertices added, %u on the sheet, %u of those within 2.5 of "
           "the centre\n", sphere ? "a" : "no", fs.added_vertices, *on_sheet, *near_centre);
    prt_transfer_free(&t);
    tm_free(&s);
    return ok ? fs.added_vertices : 0;
}

/* moved_samples: buried samples that the bake moved just outside (state 2)
 * enter the fit with it and stay out without it; filled ones (1) never
 * enter. Worst relative error of the fitted linear signal. */
static double moved_fit(const prt_scene *mesh, uint8_t state, bool garbage, bool moved_samples)
{
    const int n2 = 9;
    prt_fit_samples sm;
    linear_samples(mesh, 1, n2, true, &sm);
    for (uint32_t v = 0; v < sm.mesh.vertex_count; v++)
        if (sm.buried[v]) {
            sm.buried[v] = state;
            for (int i = 0; !garbage && i < n2; i++)
                sm.t[0].diffuse[(size_t)v * n2 + i] = (float)linear(i, &sm.mesh.positions[3 * v]);
        }
    prt_bake_fit_params fp = {.fit = PRT_FIT_LEAST_SQUARES, .moved_samples = moved_samples};
    prt_bake_fit_stats fs = {0};
    prt_transfer out = {0};
    CHECK(prt_fit_least_squares(mesh, &sm, &fp, 2, &out, &fs), "moved samples: fit");
    double worst = 0;
    for (uint32_t v = 0; out.diffuse && v < mesh->vertex_count; v++)
        for (int i = 0; i < n2; i++) {
            double want = linear(i, &mesh->positions[3 * v]);
            worst = fmax(worst, fabs(out.diffuse[(size_t)v * n2 + i] - want) / (1 + fabs(want)));
        }
    prt_transfer_free(&out);
    samples_free(&sm);
    return worst;
}

static void check_moved_samples(const prt_scene *mesh)
{
    double off = moved_fit(mesh, 2, true, false), on = moved_fit(mesh, 2, true, true);
    double filled = moved_fit(mesh, 1, true, true), valid = moved_fit(mesh, 2, false, true);
    printf("moved samples (garbage): left out %.3g, taken in %.3g; filled with the flag %.3g; valid moved %.3g\n",
           off, on, filled, valid);
    CHECK(off < 1e-4, "moved samples stay out without moved_samples (worst %.3g)", off);
    CHECK(on > 1e-2, "moved samples enter the fit with moved_samples (garbage pulls: worst %.3g)", on);
    CHECK(filled < 1e-4, "filled samples stay out even with moved_samples (worst %.3g)", filled);
    CHECK(valid < 1e-4, "valid moved samples keep a linear signal exact (worst %.3g)", valid);
}

/* Mean |1 - |p|| of the vertices refinement added to a unit sphere (6 x 12:
 * its unshadowed transfer bends with the normal between the vertices), and
 * the mesh; smooth or flat midpoints. */
static double sphere_refined(bool smooth, prt_scene *s, uint32_t *added)
{
    tm_begin(s, 1);
    tm_material(s, 0, 0.8f, 0, 0);
    double c[3] = {0, 0, 0};
    tm_sphere(s, c, 1, 0, 6, 12, 0, 0);
    for (size_t k = 0; k < 3 * (size_t)s->vertex_count; k++)
        if (fabsf(s->positions[k]) < 1e-6f)
            s->positions[k] = 0;
    tm_bounds(s);
    const uint32_t v0 = s->vertex_count;
    prt_bake_params bp = {.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_UNSHADOWED), .order = 3, .samples = 512,
                          .threads = 2, .seed = 3};
    prt_bake_fit_params fp = {.fit = PRT_FIT_LEAST_SQUARES, .adaptive = 0.002f, .max_depth = 1,
                              .smooth_refine = smooth};
    prt_transfer t;
    prt_error err;
    *added = 0;
    if (!prt_bake_fitted(s, &bp, &fp, &t, NULL, NULL, &err)) {
        CHECK(false, "sphere refinement: %s", err.message);
        return NAN;
    }
    prt_transfer_free(&t);
    double dev = 0;
    for (uint32_t v = v0; v < s->vertex_count; v++) {
        const float *p = &s->positions[3 * v];
        dev += fabs(1 - sqrt((double)p[0] * p[0] + (double)p[1] * p[1] + (double)p[2] * p[2]));
    }
    *added = s->vertex_count - v0;
    return *added ? dev / *added : NAN;
}

static void check_smooth_refine(void)
{
    prt_scene flat, smooth, again;
    uint32_t nf, ns, na;
    double df = sphere_refined(false, &flat, &nf), ds = sphere_refined(true, &smooth, &ns);
    printf("sphere refinement: flat %u vertices added, mean |1 - r| %.5f; smooth %u, %.5f\n", nf, df, ns, ds);
    CHECK(nf > 0 && nf == ns, "both split the same edges (%u, %u added)", nf, ns);
    /* A flat midpoint of a 30-degree chord sits 1 - cos 15 deg = 0.034
     * inside (more on the longer ones); the Phong midpoint with alpha 1/2
     * adds the arc's sagitta to second order (measured: 0.065 -> 0.006). */
    CHECK(ds < 0.25 * df, "smooth midpoints lie on the sphere (mean |1 - r| %.5f against flat %.5f)", ds, df);
    long bad = unshared_edges(&smooth);
    CHECK(bad == 0, "smooth refinement is crack-free (%ld edges not shared by two)", bad);
    CHECK(total_area(&smooth) > total_area(&flat), "smooth refinement grows the area toward the sphere's");
    /* The same on 1 thread (the bake is; the midpoints are per edge). */
    sphere_refined(true, &again, &na);
    CHECK(again.vertex_count == smooth.vertex_count &&
              memcmp(again.positions, smooth.positions, 12 * (size_t)smooth.vertex_count) == 0,
          "smooth refinement: the same mesh again");
    tm_free(&flat);
    tm_free(&smooth);
    tm_free(&again);
}

int main(void)
{
    check_smooth_refine();
    /* Linear reproduction. */
    prt_scene flat;
    tm_begin(&flat, 1);
    double o[3] = {-1, 0, -1}, u[3] = {0, 0, 2}, v[3] = {2, 0.5, 0};
    tm_quad(&flat, o, u, v, 6, 0);
    tm_bounds(&flat);
    check_linear("flat, L = 1", &flat, 1, 0, false);
    check_linear("flat, L = 2, smoothness 1", &flat, 2, 1.0f, false);
    check_linear("flat, L = 1, buried garbage samples", &flat, 1, 0, true);
    check_linear("flat, L = 2, smoothness 0.1, buried garbage samples", &flat, 2, 0.1f, true);
    check_moved_samples(&flat);
    tm_free(&flat);
    prt_scene sph;
    tm_begin(&sph, 1);
    double c0[3] = {0, 0, 0};
    tm_sphere(&sph, c0, 1, 0, 8, 16, 0, 0);
    tm_bounds(&sph);
    check_linear("sphere, L = 2, buried garbage samples", &sph, 2, 0, true);
    tm_free(&sph);
    check_back_sides(PRT_FIT_VERTEX);
    check_back_sides(PRT_FIT_LEAST_SQUARES);
    uint32_t near_centre, on_sheet;
    back_side_refinement(true, &near_centre, &on_sheet);
    CHECK(on_sheet > 0 && near_centre * 2 > on_sheet,
          "refinement splits the sheet where its back side's shadow varies (%u added on it, %u under the sphere)",
          on_sheet, near_centre);
    uint32_t added = back_side_refinement(false, &near_centre, &on_sheet);
    CHECK(added == 0, "refinement leaves a uniformly lit sheet alone (%u added)", added);

    /* Sphere over a box: vertex sampling, least squares, refinement. */
    prt_bake_params bp = {.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED), .order = 3, .samples = 2048,
                          .threads = 2, .seed = 5};
    prt_error err;
    enum { FITS = 5 };
    double rms[FITS] = {0};
    const char *name[FITS] = {"vertex", "least squares", "adaptive", "adaptive + least squares",
                              "adaptive + least squares, budget 1.01"};
    const prt_bake_fit_params fits[FITS] = {
        {.fit = PRT_FIT_VERTEX},
        {.fit = PRT_FIT_LEAST_SQUARES},
        {.fit = PRT_FIT_VERTEX, .adaptive = 0.01f, .max_depth = 2},
        {.fit = PRT_FIT_LEAST_SQUARES, .adaptive = 0.01f, .max_depth = 2},
        {.fit = PRT_FIT_LEAST_SQUARES, .adaptive = 0.01f, .max_depth = 2, .vertex_budget = 1.01f},
    };
    uint32_t verts[FITS] = {0};
    for (int k = 0; k < FITS; k++) {
        prt_scene s;
        sphere_over_box(&s, 8);
        uint32_t v0 = s.vertex_count;
        double area0 = total_area(&s);
        long bad0 = unshared_edges(&s);
        prt_transfer t;
        prt_bake_fit_stats fs = {0};
        bool ok = prt_bake_fitted(&s, &bp, &fits[k], &t, NULL, &fs, &err);
        CHECK(ok, "%s: %s", name[k], err.message);
        if (!ok) {
            tm_free(&s);
            continue;
        }
        verts[k] = s.vertex_count;
        rms[k] = plane_rms(&s, &t);
        printf("%s: %u vertices (%u added), plane RMS error %.5f\n", name[k], s.vertex_count, fs.added_vertices,
               rms[k]);
        CHECK(t.fit == fits[k].fit && t.refined_vertices == s.vertex_count - v0, "%s: fit recorded", name[k]);
        if (fits[k].adaptive > 0) {
            CHECK(bad0 == 0, "the input is closed (%ld unshared edges)", bad0);
            long bad = unshared_edges(&s);
            CHECK(bad == 0, "%s: crack-free, %ld edges not shared by exactly two triangles", name[k], bad);
            CHECK(fabs(total_area(&s) - area0) < 1e-5 * area0, "%s: area unchanged", name[k]);
            CHECK(fs.added_vertices > 0 && s.vertex_count < 2 * v0, "%s: refined, and only in places (%u -> %u)",
                  name[k], v0, s.vertex_count);
            /* The budget is a hard cap (the closure's edges counted). */
            if (fits[k].vertex_budget > 0)
                CHECK(s.vertex_count <= (uint32_t)(fits[k].vertex_budget * v0), "%s: %u vertices, over %.2f x %u",
                      name[k], s.vertex_count, fits[k].vertex_budget, v0);
            /* The added vertices are near the shadow, not on the box's sides. */
            uint32_t near = 0;
            for (uint32_t w = v0; w < s.vertex_count; w++) {
                const float *p = &s.positions[3 * w];
                near += p[1] > -0.01f && p[0] * p[0] + p[2] * p[2] < 25;
            }
            CHECK(near * 2 > fs.added_vertices, "%s: %u of %u added vertices on the shadowed top", name[k], near,
                  fs.added_vertices);
            /* Determinism: 1 thread gives the same bits. */
            prt_scene s1;
            sphere_over_box(&s1, 8);
            prt_bake_params b1 = bp;
            b1.threads = 1;
            prt_transfer t1;
            CHECK(prt_bake_fitted(&s1, &b1, &fits[k], &t1, NULL, NULL, &err), "%s", err.message);
            CHECK(s1.vertex_count == s.vertex_count &&
                      memcmp(s1.positions, s.positions, 12 * (size_t)s.vertex_count) == 0 &&
                      memcmp(s1.indices, s.indices, 12 * (size_t)s.triangle_count) == 0,
                  "%s: the same mesh on 1 and 2 threads", name[k]);
            CHECK(s1.vertex_count == s.vertex_count && same_bits(&t, &t1), "%s: the same bits on 1 and 2 threads",
                  name[k]);
            prt_transfer_free(&t1);
            tm_free(&s1);
        }
        prt_transfer_free(&t);
        tm_free(&s);
    }
    /* On 1.25 m cells the interpolation error at the shadow's edge (vertex
     * sampling: ~0.0056 RMS) is several times the 2048-sample bake's noise
     * (stratified, ~1e-3 on the exit radiance): each method must beat vertex
     * sampling outright. */
    for (int k = 1; k < FITS; k++)
        CHECK(rms[k] < rms[0], "%s (RMS %.5f) never worse than vertex sampling (%.5f)", name[k], rms[k], rms[0]);
    /* The budget binds here (unbudgeted refinement adds more than 1%: 13 vertices to 811). */
    CHECK(verts[3] > verts[4], "the budget binds: %u vertices with it, %u without", verts[4], verts[3]);
    CHECK(verts[1] == verts[0], "least squares keeps the vertices");
    return prt_test_end("test_bake_fit");
}
