/* The bake does not depend on the CPU: the same scene baked under every
 * Embree kernel set this machine runs (PRT_EMBREE_ISA = sse2 .. avx512)
 * gives the same transfer as the widest, within what the kernels' own
 * rounding can change. Pass 0 traces in packets of the kernel set's native
 * width (16 rays on AVX-512, 8 on AVX2, 4 below); the one-ray loop
 * (PRT_BAKE_PACKET=1) under the widest kernels is held to the same bound, as
 * packet and one-ray queries are Embree kernels of their own too.
 *
 * Each kernel computes a ray's hit distance and barycentrics in its own
 * order of float operations, so a ray that grazes an edge may hit on one
 * and miss on another (a flip), and the stored barycentrics may move by a
 * rounding unit. A flip changes an entry of one vertex by at most
 * w max|Y_i| / S (w <= 2, the uniform weight of glossy vertices; |Y_i| <= 0.63
 * at order 3) for shadowed transfer, and by that plus the largest exit
 * transfer row entry (albedo x T, at most 2 x 0.63 x 1 in the same way) for
 * interreflected transfer: the limit is FLIPS such flips at the worst
 * entry, and on the RMS over all entries a tenth of the Monte Carlo error
 * (flips are rare: grazing rays are a set of measure zero). Glossy matrices
 * get the same bound times 2 pi max|Y| (their rays carry Y_j Y_k 2 pi / S).
 *
 * Scenes: test_bake_scale's (plane, closed box, cup; at scale 1 and 1e-3,
 * where the AVX-512 and SSE kernels disagreed) and the Newell teapot from
 * ../shared/assets (interpenetrating patches: the buried-point probes, every
 * policy, a glossy material). */
#include <stdlib.h>

#include "core/cpu.h"
#include "scene/scene.h"
#include "test.h"
#include "test_meshes.h"

#define FLIPS 2
#define S 64
#define YMAX 0.631f /* max |Y_lm| for l < 3: Y_20 at the poles, sqrt(5 / 4 pi) */

typedef struct result {
    prt_transfer t[3];
    prt_bake_stats st;
    bool ok;
} result;

/* Bakes under kernel set isa; packet: PRT_BAKE_PACKET's value, NULL for the native width. */
static void bake_under(const prt_scene *s, int isa, const char *packet, result *r)
{
    setenv("PRT_EMBREE_ISA", prt_embree_isa_names[isa], 1);
    if (packet)
        setenv("PRT_BAKE_PACKET", packet, 1);
    prt_bake_params p = {.policies = PRT_BAKE_ALL_POLICIES, .bounces = 2, .order = 3, .samples = S,
                         .threads = 2, .seed = 5};
    prt_error err;
    r->ok = prt_bake(s, &p, r->t, &r->st, &err);
    CHECK(r->ok, "bake under %s: %s", prt_embree_isa_names[isa], err.message);
    unsetenv("PRT_EMBREE_ISA");
    unsetenv("PRT_BAKE_PACKET");
}

static void compare(const char *what, const char *isa, const result *a, const result *ref)
{
    for (int q = 0; q < 3; q++) {
        const prt_transfer *t = &a->t[q], *r = &ref->t[q];
        const float flip = (2 * YMAX + (q == 2 ? 2 * YMAX : 0)) / S;
        size_t n = (size_t)t->vertex_count * t->channels * 9, ng = (size_t)t->glossy_count * t->channels * 81;
        double worst = 0, sq = 0, gworst = 0;
        size_t differ = 0;
        for (size_t i = 0; i < n; i++) {
            double d = fabs(t->diffuse[i] - r->diffuse[i]);
            worst = fmax(worst, d);
            sq += d * d;
            differ += d > 0;
        }
        for (size_t i = 0; i < ng; i++)
            gworst = fmax(gworst, fabs(t->glossy[i] - r->glossy[i]));
        double rms = n ? sqrt(sq / n) : 0;
        printf("%s, %s vs %s, %s: %zu of %zu diffuse entries differ, max %.3g (limit %.3g), rms %.3g (limit "
               "%.3g); glossy max %.3g (limit %.3g)\n",
               what, isa, "widest", prt_policy_name(t->policy), differ, n, worst,
               FLIPS * flip, rms, 0.1 * r->diffuse_stderr, gworst, FLIPS * flip * 2 * M_PI * YMAX);
        CHECK(worst <= FLIPS * flip, "%s under %s, %s: diffuse max difference %.3g", what,
              isa, prt_policy_name(t->policy), worst);
        CHECK(rms <= 0.1 * r->diffuse_stderr, "%s under %s, %s: rms %.3g", what, isa,
              prt_policy_name(t->policy), rms);
        CHECK(gworst <= FLIPS * flip * 2 * M_PI * YMAX, "%s under %s, %s: glossy max difference %.3g", what,
              isa, prt_policy_name(t->policy), gworst);
    }
    CHECK(a->st.buried_points == ref->st.buried_points && a->st.buried_moved == ref->st.buried_moved,
          "%s under %s: buried points %u/%u, widest %u/%u", what, isa, a->st.buried_points,
          a->st.buried_moved, ref->st.buried_points, ref->st.buried_moved);
}

static void free_result(result *r)
{
    if (r->ok)
        for (int q = 0; q < 3; q++)
            prt_transfer_free(&r->t[q]);
}

static void all_isas(const char *what, const prt_scene *s)
{
    prt_error err;
    int widest = prt_embree_isa(&err);
    CHECK(widest >= 0, "%s", err.message);
    if (widest < 0)
        return;
    result ref;
    bake_under(s, widest, NULL, &ref);
    for (int isa = 0; isa < widest && ref.ok; isa++) {
        if (!prt_cpu_has_embree_isa(isa))
            continue;
        result r;
        bake_under(s, isa, NULL, &r);
        if (r.ok)
            compare(what, prt_embree_isa_names[isa], &r, &ref);
        free_result(&r);
    }
    if (ref.ok) {
        result r;
        bake_under(s, widest, "1", &r);
        if (r.ok)
            compare(what, "the one-ray loop", &r, &ref);
        free_result(&r);
    }
    free_result(&ref);
}

int main(void)
{
    unsetenv("PRT_EMBREE_ISA");
    const char *teapot = prt_test_asset("models/newell-teapot/teapot.glb");
    prt_error err;
    int widest = prt_embree_isa(&err);
    printf("widest Embree kernels here: %s\n", widest >= 0 ? prt_embree_isa_names[widest] : err.message);

    const double scales[2] = {1, 1e-3}, zero[3] = {0, 0, 0};
    for (int k = 0; k < 2; k++) {
        prt_scene s;
        tm_scale_scene(&s, scales[k], zero, false);
        char what[64];
        snprintf(what, sizeof what, "scale scene at %g", scales[k]);
        all_isas(what, &s);
        tm_free(&s);
    }
    prt_scene s;
    if (!prt_scene_load_gltf(teapot, &s, &err)) {
        CHECK(0, "%s", err.message);
        return prt_test_end("test_bake_isa");
    }
    all_isas("teapot", &s);
    prt_scene_free(&s);
    return prt_test_end("test_bake_isa");
}
