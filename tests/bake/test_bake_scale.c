/* Scene scale and position: the same model at scale 1, 1e-3 and 1e4, and
 * translated by 1e5, bakes to the same transfer (the rays are the same; only
 * rounding of the geometry differs), with
 *  - no acne: a tilted flat plane that sees nothing else has shadowed =
 *    unshadowed transfer, bit for bit;
 *  - no leaks: the inside of a closed box (flat faces, vertices not shared
 *    between faces, so corners and edges are cracks in index space) sees no
 *    environment: shadowed and interreflected transfer exactly 0;
 *  - a cup (box without its top) shadows and interreflects the same;
 *  - the 16 vertices of the cup's missing top, in no triangle, are not
 *    baked (zero transfer): one of them sits on the corner of two walls,
 *    where every ray ties between the walls at t = 0 and each Embree kernel
 *    (SSE, AVX, AVX-512) resolved the tie its own way.
 * Float positions at 1e5 are themselves rounded to 8 mm, so the translated
 * model is compared with the same rounded shape moved back to the origin
 * (exact in double), and with the unrounded model only loosely. */
#include "test.h"
#include "test_meshes.h"

int main(void)
{
    const int S = 128;
    prt_bake_params p = {.policies = PRT_BAKE_ALL_POLICIES, .bounces = 2, .order = 3, .samples = S,
                         .threads = 2, .seed = 21};
    const double scales[5] = {1, 1e-3, 1e4, 1, 1};
    const double offs[5][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {1e5, -1e5, 1e5}, {1e5, -1e5, 1e5}};
    prt_transfer ref[3], rounded[3];
    prt_scene s;
    prt_error err;
    for (int k = 0; k < 5; k++) {
        prt_transfer t[3];
        tm_scale_scene(&s, scales[k], offs[k], k == 3);
        prt_bake_stats st;
        if (!prt_bake(&s, &p, t, &st, &err)) {
            CHECK(0, "bake: %s", err.message);
            break;
        }
        const uint32_t plane_v = 49, box_v = 6 * 16;
        /* Normal of the tilted plane, from the geometry. */
        uint32_t acne = 0, leaks = 0;
        for (uint32_t v = 0; v < plane_v; v++)
            for (int i = 0; i < 9; i++)
                acne += t[0].diffuse[v * 9 + i] != t[1].diffuse[v * 9 + i];
        for (uint32_t v = plane_v; v < plane_v + box_v; v++)
            for (int i = 0; i < 9; i++) {
                leaks += t[1].diffuse[v * 9 + i] != 0;
                for (int c = 0; c < 3; c++)
                    leaks += t[2].diffuse[(v * 3 + c) * 9 + i] != 0;
            }
        const uint32_t top = plane_v + box_v + 3 * 16;
        uint32_t unbaked = 0;
        for (uint32_t v = top; v < top + 16; v++)
            for (int q = 0; q < 3; q++)
                for (int i = 0; i < 9 * t[q].channels; i++)
                    unbaked += t[q].diffuse[(size_t)v * t[q].channels * 9 + i] == 0;
        CHECK(st.loose_vertices == 16 && unbaked == 16 * 9 * 5, "vertices of no triangle: %u counted, %u of %u "
              "entries zero", st.loose_vertices, unbaked, 16 * 9 * 5);
        CHECK(acne == 0, "scale %g offset %g: flat plane shadowed = unshadowed (%u entries differ)", scales[k],
              offs[k][0], acne);
        CHECK(leaks == 0, "scale %g offset %g: closed box dark inside (%u entries lit)", scales[k], offs[k][0],
              leaks);
        if (k == 3) {
            memcpy(rounded, t, sizeof rounded);
            tm_free(&s);
            continue;
        }
        if (k == 0) {
            memcpy(ref, t, sizeof ref);
            double cup_t00 = 0;
            for (uint32_t v = plane_v + box_v; v < s.vertex_count; v++)
                cup_t00 += t[1].diffuse[v * 9];
            CHECK(cup_t00 > 0, "the cup sees the sky");
            tm_free(&s);
            continue;
        }
        /* Same transfer as at scale 1: a ray that grazes an edge may flip
         * (one ray changes an entry by at most 0.49 / S); allow 2 flips at the
         * worst entry and a tenth of the Monte Carlo error on the RMS. */
        for (int q = 0; q < 3; q++) {
            size_t n = (size_t)t[q].vertex_count * t[q].channels * 9;
            double worst = 0, sq = 0, loose = 0;
            const prt_transfer *r = k == 4 ? &rounded[q] : &ref[q];
            for (size_t i = 0; i < n; i++) {
                double d = fabs(t[q].diffuse[i] - r->diffuse[i]);
                loose = fmax(loose, fabs(t[q].diffuse[i] - ref[q].diffuse[i]));
                worst = fmax(worst, d);
                sq += d * d;
            }
            printf("scale %g offset %g policy %d: max diff %.3g, rms %.3g (stderr %.3g)\n", scales[k], offs[k][0],
                   q, worst, sqrt(sq / n), ref[q].diffuse_stderr);
            CHECK(worst <= 2 * 0.49 / S, "scale %g offset %g policy %d: same transfer (max %g)", scales[k],
                  offs[k][0], q, worst);
            CHECK(sqrt(sq / n) <= 0.1 * ref[q].diffuse_stderr, "rms difference within MC error");
            /* 8 mm of rounding on a 2 m model moves edges by 0.4%: a few percent
             * of the transfer at worst. */
            CHECK(loose < 0.05, "translated vs unrounded model: max %g", loose);
            prt_transfer_free(&t[q]);
        }
        tm_free(&s);
    }
    for (int q = 0; q < 3; q++) {
        prt_transfer_free(&ref[q]);
        prt_transfer_free(&rounded[q]);
    }
    return prt_test_end("test_bake_scale");
}
