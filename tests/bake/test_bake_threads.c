/* Results are bitwise independent of the thread count, and of whether the
 * bounces read stored hits or trace them again (hit budget too small). */
#include "test.h"
#include "test_meshes.h"

static bool same(const prt_transfer *a, const prt_transfer *b, size_t n2)
{
    size_t nd = (size_t)a->vertex_count * a->channels * n2, ng = (size_t)a->glossy_count * a->channels * n2 * n2;
    return a->vertex_count == b->vertex_count && a->channels == b->channels &&
           a->glossy_count == b->glossy_count && memcmp(a->diffuse, b->diffuse, nd * sizeof(float)) == 0 &&
           (ng == 0 || memcmp(a->glossy, b->glossy, ng * sizeof(float)) == 0) &&
           a->diffuse_stderr == b->diffuse_stderr && a->glossy_stderr == b->glossy_stderr;
}

int main(void)
{
    /* Sphere over a glossy plane inside an open double-sided cup: hits on
     * front and back faces, glossy and diffuse vertices. */
    prt_scene s;
    tm_begin(&s, 3);
    tm_material(&s, 0, 0.7f, 0.3f, 0);
    tm_material(&s, 1, 0.6f, 0, 0);
    tm_material(&s, 2, 0.5f, 0, 1);
    double o[3] = {-3, 0, -3}, u[3] = {0, 0, 6}, w[3] = {6, 0, 0};
    tm_quad(&s, o, u, w, 8, 0);
    double c[3] = {0, 1.2, 0};
    tm_sphere(&s, c, 1.0, 0, 10, 20, 0, 1);
    double o2[3] = {-3, 0, -3}, up[3] = {0, 3, 0}, side[3] = {6, 0, 0};
    tm_quad(&s, o2, side, up, 4, 2); /* a double-sided wall */
    tm_bounds(&s);
    const int order = 3;
    prt_bake_params p = {.policies = PRT_BAKE_ALL_POLICIES, .bounces = 2, .order = order, .samples = 96,
                         .seed = 77};
    prt_transfer ref[3], t[3];
    prt_error err;
    prt_bake_stats st;
    p.threads = 1;
    if (!prt_bake(&s, &p, ref, &st, &err)) {
        CHECK(0, "bake: %s", err.message);
        return prt_test_end("test_bake_threads");
    }
    CHECK(!st.retraced && st.hit_bytes > 0, "hits stored");
    CHECK(st.bake_points > s.vertex_count, "back sides of the double-sided wall baked");
    const int threads[3] = {2, 3, 2};
    for (int k = 0; k < 3; k++) {
        p.threads = threads[k];
        p.hit_memory = k == 2 ? 1 : 0; /* k = 2: no room for hits, bounces re-trace */
        CHECK(prt_bake(&s, &p, t, &st, &err), "bake: %s", err.message);
        if (k == 2)
            CHECK(st.retraced && st.hit_bytes == 0, "re-traced");
        for (int q = 0; q < 3; q++) {
            CHECK(same(&ref[q], &t[q], (size_t)order * order), "policy %d: %d threads%s = 1 thread bit for bit",
                  q, threads[k], k == 2 ? " re-tracing" : "");
            prt_transfer_free(&t[q]);
        }
    }
    /* A different seed gives different (but equally valid) samples. */
    p.seed = 78;
    p.threads = 2;
    p.hit_memory = 0;
    CHECK(prt_bake(&s, &p, t, NULL, &err), "bake: %s", err.message);
    CHECK(!same(&ref[1], &t[1], (size_t)order * order), "seed changes the samples");
    for (int q = 0; q < 3; q++) {
        prt_transfer_free(&t[q]);
        prt_transfer_free(&ref[q]);
    }
    tm_free(&s);
    return prt_test_end("test_bake_threads");
}
