/* Hard geometry for the bake: a single triangle, degenerate and zero-area
 * triangles, duplicate vertices, a non-manifold edge, and a double-sided box
 * with inconsistent winding. Each must bake to finite transfer, and where a
 * formula exists, to the right one. */
#include "bake/test_meshes.h"
#include "test.h"

#define ORDER 3
#define N2 (ORDER * ORDER)

static bool all_finite(const prt_transfer *t)
{
    size_t n = (size_t)t->vertex_count * t->channels * N2;
    for (size_t k = 0; k < n; k++)
        if (!isfinite(t->diffuse[k]))
            return false;
    return true;
}

static bool bake(const prt_scene *s, uint32_t policies, int samples, prt_transfer *out)
{
    prt_bake_params p = {.policies = policies, .order = ORDER, .samples = samples, .seed = 7,
                         .bounces = 2, .threads = 2};
    prt_error err;
    bool ok = prt_bake(s, &p, out, NULL, &err);
    if (!ok)
        fprintf(stderr, "bake failed: %s\n", err.message);
    return ok;
}

static uint32_t vtx(prt_scene *s, double x, double y, double z, double nx, double ny, double nz)
{
    double p[3] = {x, y, z}, n[3] = {nx, ny, nz};
    return tm_vertex(s, p, n, 0);
}

int main(void)
{
    prt_set_quiet(true);
    const uint32_t both = PRT_BAKE_POLICY_BIT(PRT_POLICY_UNSHADOWED) | PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED);
    double a_l[3] = {M_PI, 2 * M_PI / 3, M_PI / 4};

    /* A single triangle: nothing can block it, so shadowed equals unshadowed,
     * and both equal the clamped-cosine ZH rotated to +Y, T_lm = A_l / pi
     * Y_lm(n), within 5 standard errors (1024 samples). */
    prt_scene s;
    tm_begin(&s, 1);
    uint32_t v0 = vtx(&s, 0, 0, 0, 0, 1, 0), v1 = vtx(&s, 1, 0, 0, 0, 1, 0), v2 = vtx(&s, 0, 0, -1, 0, 1, 0);
    tm_tri(&s, v0, v2, v1);
    tm_bounds(&s);
    prt_transfer t[3];
    if (bake(&s, both, 1024, t)) {
        double y[N2], n[3] = {0, 1, 0};
        prt_sh_eval_d(ORDER, n, y);
        double worst = 0, worst_same = 0;
        for (uint32_t v = 0; v < 3; v++)
            for (int l = 0; l < ORDER; l++)
                for (int m = -l; m <= l; m++) {
                    int i = prt_sh_index(l, m);
                    double want = a_l[l] / M_PI * y[i];
                    worst = fmax(worst, fabs(t[1].diffuse[v * N2 + i] - want));
                    worst_same = fmax(worst_same, fabs(t[1].diffuse[v * N2 + i] - t[0].diffuse[v * N2 + i]));
                }
        CHECK(worst_same == 0, "single triangle: shadowed == unshadowed (max diff %g)", worst_same);
        CHECK(worst <= 5 * t[1].diffuse_stderr + 1e-6,
              "single triangle: analytic clamped cosine (max err %g, stderr %g)", worst, t[1].diffuse_stderr);
        CHECK(all_finite(&t[1]), "single triangle finite");
        prt_transfer_free(&t[0]);
        prt_transfer_free(&t[1]);
    }

    /* The same triangle plus degenerate ones: a triangle repeating an index,
     * three collinear vertices, and a zero-area triangle at one point,
     * placed above the triangle. They have no area, so they block nothing:
     * the first triangle's transfer is unchanged (same rays: same seed,
     * same vertex indices). */
    prt_transfer before[1];
    bool ok0 = bake(&s, PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED), 256, before);
    uint32_t d0 = vtx(&s, 0.2, 0.5, -0.2, 0, 1, 0), d1 = vtx(&s, 0.4, 0.5, -0.2, 0, 1, 0),
             d2 = vtx(&s, 0.6, 0.5, -0.2, 0, 1, 0), d3 = vtx(&s, 0.3, 0.7, -0.3, 0, 1, 0);
    tm_tri(&s, d0, d0, d1);     /* repeated index */
    tm_tri(&s, d0, d1, d2);     /* collinear */
    tm_tri(&s, d3, d3, d3);     /* a point */
    tm_bounds(&s);
    prt_transfer after[1];
    if (ok0 && bake(&s, PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED), 256, after)) {
        double diff = 0;
        for (int k = 0; k < 3 * N2; k++)
            diff = fmax(diff, fabs(after[0].diffuse[k] - before[0].diffuse[k]));
        CHECK(diff == 0, "degenerate triangles block nothing (max change %g)", diff);
        CHECK(all_finite(&after[0]), "degenerate triangles: every vertex finite, their own too");
        prt_transfer_free(&after[0]);
    }
    if (ok0)
        prt_transfer_free(&before[0]);
    tm_free(&s);

    /* Duplicate vertices (a split seam: same position and normal, different
     * index) bake to the same transfer within Monte Carlo error; a
     * non-manifold edge (three quads sharing the edge x = 0, like pages of a
     * book) bakes finite, with partial occlusion for page 0's outer corner
     * (page 1, perpendicular to it, fills part of its hemisphere): 0.5 T_00(unshadowed) < T_00 <
     * T_00(unshadowed) - 3 stderr. (Vertices ON the shared edge are
     * ill-posed: a ray from the edge never crosses a page through it, so their
     * occlusion depends only on the ray offset; they are only checked finite.) */
    tm_begin(&s, 1);
    tm_material(&s, 0, 0.8f, 0, 1);
    const double pages[3][2] = {{1, 0}, {0, 1}, {-0.70710678, -0.70710678}}; /* 0, 90, 225 deg */
    uint32_t corner_vertex = 0;
    for (int p = 0; p < 3; p++) {
        double px = pages[p][0], pz = pages[p][1];
        double nx = -pz, nz = px; /* page normal, perpendicular to the page in the xz plane */
        uint32_t a = vtx(&s, 0, 0, 0, nx, 0, nz), b = vtx(&s, px, 0, pz, nx, 0, nz);
        uint32_t c = vtx(&s, px, 1, pz, nx, 0, nz), d = vtx(&s, 0, 1, 0, nx, 0, nz);
        tm_tri(&s, a, b, c);
        tm_tri(&s, a, c, d);
        if (p == 0)
            corner_vertex = b;
    }
    /* A duplicate of page 0's far bottom corner. */
    uint32_t dup = vtx(&s, 1, 0, 0, 0, 0, 1);
    uint32_t dup_of = 1;
    tm_tri(&s, dup, dup_of, dup); /* referenced, zero area */
    tm_bounds(&s);
    const uint32_t three = both | PRT_BAKE_POLICY_BIT(PRT_POLICY_INTERREFLECTED);
    prt_transfer nm[3];
    if (bake(&s, three, 2048, nm)) {
        for (int k = 0; k < 3; k++)
            CHECK(all_finite(&nm[k]), "non-manifold edge: policy %d finite", k);
        double un = nm[0].diffuse[corner_vertex * N2], sh = nm[1].diffuse[corner_vertex * N2];
        CHECK(sh > 0.5 * un && sh < un - 3 * nm[1].diffuse_stderr,
              "outer corner partly occluded: shadowed %g, unshadowed %g, stderr %g", sh, un, nm[1].diffuse_stderr);
        double diff = 0;
        for (int i = 0; i < N2; i++)
            diff = fmax(diff, fabs(nm[1].diffuse[dup * N2 + i] - nm[1].diffuse[dup_of * N2 + i]));
        CHECK(diff <= 6 * nm[1].diffuse_stderr, "duplicate vertices agree within MC error (%g, stderr %g)",
              diff, nm[1].diffuse_stderr);
        for (int k = 0; k < 3; k++)
            prt_transfer_free(&nm[k]);
    }
    tm_free(&s);

    /* A double-sided unit box with inconsistent winding (every other face
     * wound inwards), normals pointing out: outside vertices bake finite,
     * non-negative T_00, and interreflection never exceeds the physical bound
     * (albedo 0.8, so the exit of a constant env 1 stays below 1). */
    tm_begin(&s, 1);
    tm_material(&s, 0, 0.8f, 0, 1);
    for (int f = 0; f < 6; f++) {
        int axis = f / 2;
        double sign = (f % 2) ? 1 : -1;
        double n[3] = {0, 0, 0}, u[3] = {0, 0, 0}, w[3] = {0, 0, 0};
        n[axis] = sign;
        u[(axis + 1) % 3] = 1;
        w[(axis + 2) % 3] = 1;
        uint32_t q[4];
        for (int k = 0; k < 4; k++) {
            double su = (k == 1 || k == 2) ? 0.5 : -0.5, sw = (k >= 2) ? 0.5 : -0.5;
            q[k] = vtx(&s, 0.5 * n[0] + su * u[0] + sw * w[0], 0.5 * n[1] + su * u[1] + sw * w[1],
                       0.5 * n[2] + su * u[2] + sw * w[2], n[0], n[1], n[2]);
        }
        if (f % 2) {
            tm_tri(&s, q[0], q[1], q[2]);
            tm_tri(&s, q[0], q[2], q[3]);
        } else {
            tm_tri(&s, q[0], q[2], q[1]);
            tm_tri(&s, q[0], q[3], q[2]);
        }
    }
    tm_bounds(&s);
    prt_transfer bx[3];
    if (bake(&s, three, 512, bx)) {
        double lo = INFINITY, hi = -INFINITY;
        for (uint32_t v = 0; v < s.vertex_count; v++)
            for (int c = 0; c < bx[2].channels; c++) {
                /* Exit under constant env 1 (L_00 = 2 sqrt(pi)): rho T_00 L_00. */
                double e = 0.8 * bx[2].diffuse[((size_t)v * bx[2].channels + c) * N2] * 2 * sqrt(M_PI);
                lo = fmin(lo, e);
                hi = fmax(hi, e);
            }
        for (int k = 0; k < 3; k++)
            CHECK(all_finite(&bx[k]), "inconsistent winding: policy %d finite", k);
        CHECK(lo >= -0.02 && hi <= 1.0, "inconsistent winding: exit in [0, 1] (%g .. %g)", lo, hi);
        for (int k = 0; k < 3; k++)
            prt_transfer_free(&bx[k]);
    }
    tm_free(&s);
    return prt_test_end("test_hard_geometry");
}
