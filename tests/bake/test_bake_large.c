/* A 2M-triangle bake (hard suite): a 1000 x 1000-cell terrain with dents
 * (nothing rises above y = 0), S = 4, order 2, shadowed. It must finish,
 * stay within memory, and keep the flat-plane property at this density:
 * the vertices of the flat rim see the sky exactly as unshadowed, while the
 * dents do shadow themselves. */
#include <sys/resource.h>

#include "test.h"
#include "test_meshes.h"

int main(void)
{
    prt_scene s;
    tm_begin(&s, 1);
    double o[3] = {-50, 0, -50}, u[3] = {0, 0, 100}, v[3] = {100, 0, 0};
    tm_quad(&s, o, u, v, 1000, 0);
    /* Dents inside |x|, |z| < 40 (normals left at +y: the bake does not need
     * them to match); the rim stays flat. */
    for (uint32_t i = 0; i < s.vertex_count; i++) {
        float x = s.positions[3 * i], z = s.positions[3 * i + 2];
        if (fabsf(x) < 40 && fabsf(z) < 40)
            s.positions[3 * i + 1] = -0.5f * fabsf(sinf(0.5f * x) * sinf(0.5f * z));
    }
    tm_bounds(&s);
    CHECK(s.triangle_count >= 2000000, "%u triangles", s.triangle_count);
    prt_bake_params p = {.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_UNSHADOWED) |
                                     PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED),
                         .order = 2, .samples = 4, .threads = 2};
    prt_transfer t[2];
    prt_bake_stats st;
    prt_error err;
    if (!prt_bake(&s, &p, t, &st, &err)) {
        CHECK(0, "bake: %s", err.message);
        return prt_test_end("test_bake_large");
    }
    printf("%u vertices, %u triangles: %.1f M rays in %.2f s (BVH %.2f s)\n", s.vertex_count, s.triangle_count,
           st.rays / 1e6, st.seconds, st.build_seconds);
    uint32_t rim = 0, differ = 0, dents = 0;
    for (uint32_t i = 0; i < s.vertex_count; i++) {
        float x = s.positions[3 * i], z = s.positions[3 * i + 2];
        if (fabsf(x) < 45 && fabsf(z) < 45) {
            dents += t[1].diffuse[i * 4] < t[0].diffuse[i * 4];
            continue;
        }
        rim++;
        for (int k = 0; k < 4; k++)
            differ += t[0].diffuse[i * 4 + k] != t[1].diffuse[i * 4 + k];
    }
    CHECK(rim > 100000 && differ == 0, "flat rim: shadowed = unshadowed (%u of %u vertices' entries differ)",
          differ, rim);
    CHECK(dents > 10000, "the dents shadow themselves (%u vertices)", dents);
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    printf("peak memory %.0f MiB\n", ru.ru_maxrss / 1024.0);
    /* Scene ~60 MB, BVH ~200 MB, transfers 2 x 16 MB: well under 1 GiB. */
    CHECK(ru.ru_maxrss < 1024 * 1024, "peak memory %ld KiB under 1 GiB", ru.ru_maxrss);
    prt_transfer_free(&t[0]);
    prt_transfer_free(&t[1]);
    tm_free(&s);
    return prt_test_end("test_bake_large");
}
