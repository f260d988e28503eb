/* A 2M-triangle mesh bakes with bounded memory. A 1000 x 1000 grid of quads
 * (1,002,001 vertices, 2,000,000 triangles) bumped by a height field, shadowed,
 * order 3, 8 samples a vertex. The bound, from bake.h's memory model:
 *   Embree BVH ~100 B/triangle (200 MB) + mesh (28 B/vertex + 12 B/triangle:
 *   52 MB) + transfer out 4 N^2 B/vertex (36 MB) + working set per vertex,
 * stated as 1 GiB of peak resident memory for the whole process. */
#include <sys/resource.h>

#include "bake/test_meshes.h"
#include "test.h"

#define GRID 1000

int main(void)
{
    prt_scene s;
    tm_begin(&s, 1);
    const uint32_t side = GRID + 1;
    s.vertex_count = side * side;
    s.triangle_count = 2u * GRID * GRID;
    s.positions = malloc(sizeof(float) * 3 * s.vertex_count);
    s.normals = malloc(sizeof(float) * 3 * s.vertex_count);
    s.vertex_material = calloc(s.vertex_count, sizeof(uint32_t));
    s.indices = malloc(sizeof(uint32_t) * 3 * s.triangle_count);
    CHECK(s.positions && s.normals && s.vertex_material && s.indices, "allocation");
    for (uint32_t j = 0; j < side; j++)
        for (uint32_t i = 0; i < side; i++) {
            uint32_t v = j * side + i;
            double x = (double)i / GRID - 0.5, z = (double)j / GRID - 0.5;
            double h = 0.02 * sin(40 * x) * cos(30 * z);
            double dhx = 0.02 * 40 * cos(40 * x) * cos(30 * z), dhz = -0.02 * 30 * sin(40 * x) * sin(30 * z);
            double n[3] = {-dhx, 1, -dhz}, l = sqrt(n[0] * n[0] + 1 + n[2] * n[2]);
            s.positions[3 * v] = (float)x;
            s.positions[3 * v + 1] = (float)h;
            s.positions[3 * v + 2] = (float)z;
            for (int k = 0; k < 3; k++)
                s.normals[3 * v + k] = (float)(n[k] / l);
        }
    uint32_t *ix = s.indices;
    for (uint32_t j = 0; j < GRID; j++)
        for (uint32_t i = 0; i < GRID; i++) {
            uint32_t a = j * side + i, b = a + 1, c = a + side, d = c + 1;
            *ix++ = a, *ix++ = c, *ix++ = b; /* counter-clockwise seen from +Y */
            *ix++ = b, *ix++ = c, *ix++ = d;
        }
    tm_bounds(&s);

    prt_bake_params p = {.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED), .order = 3, .samples = 8,
                         .seed = 1, .threads = 2};
    prt_transfer t;
    prt_bake_stats st;
    prt_error err;
    bool ok = prt_bake(&s, &p, &t, &st, &err);
    CHECK(ok, "2M-triangle bake: %s", ok ? "" : err.message);
    if (ok) {
        bool finite = true;
        double mean = 0;
        for (uint32_t v = 0; v < t.vertex_count; v++) {
            finite = finite && isfinite(t.diffuse[(size_t)v * 9]);
            mean += t.diffuse[(size_t)v * 9];
        }
        mean /= t.vertex_count;
        CHECK(finite, "finite transfer");
        /* A gently bumped plane: mostly unoccluded, T_00 close to the flat
         * value A_0 / pi Y_00 = 0.2821 (bumps slope up to 0.8, so some loss). */
        CHECK(mean > 0.2 && mean < 0.2822, "mean T_00 %g plausible for a bumped plane", mean);
        printf("2M triangles: %.1f s (BVH %.1f s), %.2f Mrays/s\n", st.seconds, st.build_seconds,
               st.rays_per_second * 1e-6);
        prt_transfer_free(&t);
    }
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    double peak_mib = ru.ru_maxrss / 1024.0;
    printf("peak resident memory %.0f MiB (bound 1024 MiB)\n", peak_mib);
    CHECK(peak_mib < 1024, "peak memory %.0f MiB under the 1 GiB bound", peak_mib);
    tm_free(&s);
    return prt_test_end("test_hard_big_mesh");
}
