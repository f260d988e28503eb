/* Buried points (bake.h, "Buried points"): interpenetrating closed spheres.
 *
 * Sphere A (radius 1 at the origin, diffuse), sphere B (radius 0.5 at
 * (1, 0, 0), glossy) pushed into it, and sphere C (radius 0.2 at
 * (-0.5, 0, 0)) wholly inside A. All single-sided, normals outward.
 *  - Classification: a vertex is reported buried exactly when it lies
 *    inside the other sphere, except within BAND of its surface (ray
 *    offsets, the half-of-the-probes threshold).
 *  - Moved points are baked just outside the junction circle, where the two
 *    surfaces meet at a crease: their shadowed transfer must lie between the
 *    crease's visible fraction of the hemisphere (cosine-weighted; uniform for
 *    B's glossy M_00) and that fraction at the bisection's resolution (1/256
 *    of the longest edge) away from it, up to the bake's noise (NOISE_*). It
 *    rises steeply off the crease: 0.625 on it, 0.652 at 0.0005, 0.709 at
 *    0.005 (A). Both are computed here by a 512^2 stratified integral with
 *    exact ray-sphere tests (the same for every point of the circle by
 *    symmetry). A plain neighbour mean would come out far brighter (about
 *    0.85: the neighbours lie an edge from the crease); the baked value
 *    without moving is 0.
 *  - Points with no visible neighbour in reach of the bisection (deeper
 *    inside) are filled: each filled row lies in the range of its
 *    neighbours' rows, and is lit. C has no visible point at all: it keeps
 *    its shadowed rows (exactly 0) and is reported with flag 1 (its
 *    interreflection gathers from B's filled part inside A: not checked).
 *  - Unshadowed transfer is untouched (bit for bit an unshadowed-only
 *    bake), and the result does not depend on the thread count. */
#include "bake/bake_internal.h"
#include "test.h"
#include "test_meshes.h"

#define BAND 0.03
/* Relative, about 3.5 iid standard errors of a visible fraction near 0.6 at
 * S = 4096: 1.2% cosine-weighted (A's diffuse row), 1.3-1.7% from B's
 * uniform samples (its diffuse row and M_00). */
#define NOISE_COS 0.04
#define NOISE_UNIFORM 0.05

static const double cA[3] = {0, 0, 0}, rA = 1.0, cB[3] = {1, 0, 0}, rB = 0.5, cC[3] = {-0.5, 0, 0}, rC = 0.2;

static double dist3(const float *p, const double *c)
{
    double d = 0;
    for (int k = 0; k < 3; k++)
        d += (p[k] - c[k]) * (p[k] - c[k]);
    return sqrt(d);
}

/* Whether the ray o + t d (t > 1e-9) meets the sphere (c, r). */
static bool ray_hits_sphere(const double o[3], const double d[3], const double c[3], double r)
{
    double oc[3] = {o[0] - c[0], o[1] - c[1], o[2] - c[2]};
    double b = oc[0] * d[0] + oc[1] * d[1] + oc[2] * d[2];
    double q = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - r * r;
    double disc = b * b - q;
    if (disc < 0)
        return false;
    double s = sqrt(disc);
    return -b - s > 1e-9 || -b + s > 1e-9;
}

/* Visible fraction of the hemisphere about the outward normal of sphere
 * (c, r) at point p, occluded by sphere (oc, orad): cosine-weighted or
 * uniform (the bake's diffuse T_0 and glossy M_00 are these fractions times
 * Y_00 and Y_00^2 2 pi). */
static double crease_visibility(const double p[3], const double c[3], double r, const double oc[3], double orad,
                                bool uniform)
{
    double n[3] = {(p[0] - c[0]) / r, (p[1] - c[1]) / r, (p[2] - c[2]) / r};
    double t[3] = {0, 1, 0};
    if (fabs(n[1]) > 0.9) {
        t[0] = 1;
        t[1] = 0;
    }
    double dt = t[0] * n[0] + t[1] * n[1] + t[2] * n[2];
    for (int k = 0; k < 3; k++)
        t[k] -= dt * n[k];
    double tl = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    for (int k = 0; k < 3; k++)
        t[k] /= tl;
    double b[3] = {n[1] * t[2] - n[2] * t[1], n[2] * t[0] - n[0] * t[2], n[0] * t[1] - n[1] * t[0]};
    const int G = 512;
    long seen = 0;
    for (int i = 0; i < G; i++)
        for (int j = 0; j < G; j++) {
            double u = (i + 0.5) / G, ph = 2 * M_PI * (j + 0.5) / G;
            double z = uniform ? 1 - u : sqrt(1 - u), rr = sqrt(fmax(0, 1 - z * z));
            double d[3];
            for (int k = 0; k < 3; k++)
                d[k] = rr * cos(ph) * t[k] + rr * sin(ph) * b[k] + z * n[k];
            seen += !ray_hits_sphere(p, d, oc, orad);
        }
    return (double)seen / ((double)G * G);
}

static bool bake(prt_scene *s, uint32_t policies, int threads, uint8_t *buried, prt_transfer *out,
                 prt_bake_stats *st)
{
    prt_bake_params p = {.policies = policies, .bounces = 1, .order = 3, .samples = 4096, .threads = threads,
                         .seed = 5, .buried = buried};
    prt_error err;
    bool ok = prt_bake(s, &p, out, st, &err);
    CHECK(ok, "bake: %s", err.message);
    return ok;
}

int main(void)
{
    prt_scene s;
    tm_begin(&s, 2);
    tm_material(&s, 0, 0.8f, 0, 0);
    tm_material(&s, 1, 0.5f, 0.5f, 0);
    tm_sphere(&s, cA, rA, 0, 32, 64, 0, 0);
    uint32_t b0 = s.vertex_count;
    tm_sphere(&s, cB, rB, 0, 24, 48, 0, 1);
    uint32_t c0 = s.vertex_count;
    tm_sphere(&s, cC, rC, 0, 8, 16, 0, 0);
    tm_bounds(&s);
    const uint32_t V = s.vertex_count;

    uint8_t *buried = calloc(V, 1), *buried1 = calloc(V, 1);
    prt_transfer t[3], t1[3], tu;
    prt_bake_stats st, st1;
    if (!bake(&s, PRT_BAKE_ALL_POLICIES, 2, buried, t, &st))
        return prt_test_end("bake_buried");

    /* Classification against the geometry. */
    uint32_t flagged = 0, moved = 0, deep = 0, wrong = 0;
    for (uint32_t v = 0; v < V; v++) {
        const float *p = s.positions + 3 * v;
        double depth = v < b0 ? rB - dist3(p, cB) : rA - dist3(p, cA); /* B and C: inside A */
        flagged += buried[v] != 0;
        moved += buried[v] == 2;
        if (fabs(depth) < BAND)
            continue;
        deep += depth > 0;
        if ((depth > 0) != (buried[v] != 0)) {
            if (wrong++ < 5)
                fprintf(stderr, "vertex %u at depth %.4f: buried flag %d\n", v, depth, buried[v]);
        }
    }
    printf("%u vertices: %u buried (%u moved), %u deeper than %.2f inside\n", V, flagged, moved, deep, BAND);
    CHECK(wrong == 0, "%u vertices classified against the geometry", wrong);
    CHECK(deep > 100, "the scene buries enough vertices (%u)", deep);
    CHECK(st.buried_points == flagged && st.buried_moved == moved, "stats %u/%u, flags %u/%u", st.buried_points,
          st.buried_moved, flagged, moved);

    /* Moved points: between the crease's visibility and that a bisection step away. */
    const double y00 = 0.28209479177387814;
    double edge[2] = {0, 0}; /* longest edge of A, of B */
    for (uint32_t f = 0; f < s.triangle_count; f++)
        for (int k = 0; k < 3; k++) {
            uint32_t a = s.indices[3 * f + k], b = s.indices[3 * f + (k + 1) % 3];
            if (a >= c0)
                continue;
            double d[3] = {s.positions[3 * a] - s.positions[3 * b], s.positions[3 * a + 1] - s.positions[3 * b + 1],
                           s.positions[3 * a + 2] - s.positions[3 * b + 2]};
            edge[a >= b0] = fmax(edge[a >= b0], sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]));
        }
    /* The junction circle lies at x = 0.875; crease points in the xy plane at
     * arc length `off` from it along A (polar angle from +x) and along B
     * (angle about cB, decreasing away from A). */
    double lim[3][2]; /* (A diffuse, B diffuse, B glossy M_00) x (on the crease, a step off) */
    for (int step = 0; step < 2; step++) {
        double da = step ? edge[0] / (1 << PRT_BAKE_MOVE_STEPS) : 0;
        double db = step ? edge[1] / (1 << PRT_BAKE_MOVE_STEPS) : 0;
        double th = acos(0.875) + da, ph = atan2(sqrt(1 - 0.875 * 0.875), 0.875 - 1) - db / rB;
        double pa[3] = {cos(th), sin(th), 0}, pb[3] = {cB[0] + rB * cos(ph), rB * sin(ph), 0};
        lim[0][step] = crease_visibility(pa, cA, rA, cB, rB, false);
        lim[1][step] = crease_visibility(pb, cB, rB, cA, rA, false);
        lim[2][step] = crease_visibility(pb, cB, rB, cA, rA, true);
    }
    printf("visible fraction at the crease / 1/256 edge off: A %.4f / %.4f, B %.4f / %.4f, B uniform %.4f / %.4f\n",
           lim[0][0], lim[0][1], lim[1][0], lim[1][1], lim[2][0], lim[2][1]);
    const prt_transfer *ts = &t[1], *ti = &t[2], *tun = &t[0];
    uint32_t na = 0, nb = 0, outside[3] = {0, 0, 0};
    double range[3][2] = {{INFINITY, -INFINITY}, {INFINITY, -INFINITY}, {INFINITY, -INFINITY}};
    for (uint32_t v = 0; v < c0; v++) {
        if (buried[v] != 2)
            continue;
        double got[3] = {ts->diffuse[9 * (size_t)v] / y00, 0, 0};
        int k0 = v < b0 ? 0 : 1, k1 = v < b0 ? 1 : 3;
        if (v >= b0) {
            got[1] = got[0];
            got[2] = ts->glossy[(size_t)ts->glossy_slot[v] * 81] / (y00 * y00 * 2 * M_PI);
        }
        na += v < b0;
        nb += v >= b0;
        for (int k = k0; k < k1; k++) {
            double r = got[v < b0 ? 0 : k] / lim[k][0];
            range[k][0] = fmin(range[k][0], r);
            range[k][1] = fmax(range[k][1], r);
            double noise = k == 0 ? NOISE_COS : NOISE_UNIFORM;
            outside[k] += r < 1 - noise || r > lim[k][1] / lim[k][0] + noise;
        }
        CHECK(ti->diffuse[27 * (size_t)v] >= ts->diffuse[9 * (size_t)v],
              "moved vertex %u: interreflected DC %g below its direct %g", v, ti->diffuse[27 * (size_t)v],
              ts->diffuse[9 * (size_t)v]);
    }
    static const char *what[3] = {"A diffuse", "B diffuse", "B glossy M_00"};
    for (int k = 0; k < 3; k++) {
        double noise = k == 0 ? NOISE_COS : NOISE_UNIFORM;
        printf("moved, %s: %.4f .. %.4f of the crease's (allowed %.3f .. %.3f)\n", what[k], range[k][0],
               range[k][1], 1 - noise, lim[k][1] / lim[k][0] + noise);
        CHECK(outside[k] == 0, "%s: %u moved points off the crease's visibility", what[k], outside[k]);
    }
    CHECK(na > 20 && nb > 20, "moved points on both spheres (%u, %u)", na, nb);

    /* Filled points: within their neighbours' range, lit; C dark. */
    prt_bake_rings rings;
    CHECK(prt_bake_rings_build(&rings, &s), "rings");
    uint32_t filled = 0, out_of_range = 0;
    for (uint32_t v = 0; v < c0; v++) {
        if (buried[v] != 1)
            continue;
        filled++;
        for (int pol = 1; pol < 3; pol++) {
            const prt_transfer *tt = &t[pol];
            int n = 9 * tt->channels;
            for (int k = 0; k < n; k++) {
                double lo = INFINITY, hi = -INFINITY, x = tt->diffuse[(size_t)v * n + k];
                for (uint32_t e = rings.start[v]; e < rings.start[v + 1]; e++) {
                    double y = tt->diffuse[(size_t)rings.next[e] * n + k];
                    lo = fmin(lo, y);
                    hi = fmax(hi, y);
                }
                out_of_range += x < lo - 1e-6 || x > hi + 1e-6;
            }
            CHECK(tt->diffuse[(size_t)v * n] > 0.2 * y00, "filled vertex %u, policy %d: DC %g is dark", v, pol,
                  tt->diffuse[(size_t)v * n]);
        }
    }
    printf("filled: %u on A and B\n", filled);
    CHECK(filled > 0, "some points are filled, not moved");
    CHECK(out_of_range == 0, "%u filled entries outside their neighbours' range", out_of_range);
    double c_max = 0;
    for (uint32_t v = c0; v < V; v++) {
        CHECK(buried[v] == 1, "C's vertex %u: flag %d, want 1 (nothing visible to move to)", v, buried[v]);
        for (int k = 0; k < 9; k++)
            c_max = fmax(c_max, fabs(ts->diffuse[9 * (size_t)v + k]));
    }
    CHECK(c_max == 0, "C wholly inside A keeps its dark shadowed rows (max %g)", c_max);
    prt_bake_rings_free(&rings);

    /* Unshadowed: bit for bit the unshadowed-only bake. Threads: bit for bit. */
    if (bake(&s, PRT_BAKE_POLICY_BIT(PRT_POLICY_UNSHADOWED), 2, NULL, &tu, NULL)) {
        CHECK(memcmp(tu.diffuse, tun->diffuse, sizeof(float) * 9 * V) == 0, "unshadowed diffuse unchanged");
        CHECK(memcmp(tu.glossy, tun->glossy, sizeof(float) * 81 * tu.glossy_count) == 0,
              "unshadowed glossy unchanged");
        prt_transfer_free(&tu);
    }
    if (bake(&s, PRT_BAKE_ALL_POLICIES, 1, buried1, t1, &st1)) {
        CHECK(memcmp(buried, buried1, V) == 0, "flags independent of the thread count");
        for (int k = 0; k < 3; k++) {
            size_t n = (size_t)V * 9 * t[k].channels, g = (size_t)t[k].glossy_count * 81 * t[k].channels;
            CHECK(memcmp(t[k].diffuse, t1[k].diffuse, sizeof(float) * n) == 0 &&
                      memcmp(t[k].glossy, t1[k].glossy, sizeof(float) * g) == 0,
                  "policy %d independent of the thread count", k);
            prt_transfer_free(&t1[k]);
        }
    }
    for (int k = 0; k < 3; k++)
        prt_transfer_free(&t[k]);
    free(buried);
    free(buried1);
    tm_free(&s);
    return prt_test_end("bake_buried");
}

