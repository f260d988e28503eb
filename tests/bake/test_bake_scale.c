/* Scene scale and position: the same model at scale 1, 1e-3 and 1e4, and
 * translated by 1e5, bakes to the same transfer (the rays are the same; only
 * rounding of the geometry differs), with
 *  - no acne: a tilted flat plane that sees nothing else has shadowed =
 *    unshadowed transfer, bit for bit;
 *  - no leaks: the inside of a closed box (flat faces, vertices not shared
 *    between faces, so corners and edges are cracks in index space) sees no
 *    environment: shadowed and interreflected transfer exactly 0;
 *  - a cup (box without its top) shadows and interreflects the same.
 * Float positions at 1e5 are themselves rounded to 8 mm, so the translated
 * model is compared with the same rounded shape moved back to the origin
 * (exact in double), and with the unrounded model only loosely. */
#include "test.h"
#include "test_meshes.h"

static void build(prt_scene *s, double scale, const double off[3], bool back)
{
    tm_begin(s, 1);
    tm_material(s, 0, 0.7f, 0, 0);
    /* Tilted plane about the origin, normal (0.3, 0.9, 0.3) / |.|. */
    double o[3] = {-1, 0.0, -1}, u[3] = {0, -2.0 / 3.0 * 0, 2}, v[3] = {2, 0, 0};
    u[1] = -0.3 * 2 / 0.9; /* along z, tilted so that u x v ~ (0.3, 0.9, 0.3) */
    v[1] = -0.3 * 2 / 0.9;
    o[1] = 0.3 * 2 / 0.9;
    tm_quad(s, o, u, v, 6, 0);
    double box[3] = {0, -6, -6}, cup[3] = {0, -8, 6};
    tm_box(s, box, 1.0, 1, 3, 0);
    uint32_t cup_first_tri = s->triangle_count;
    tm_box(s, cup, 1.0, 1, 3, 0);
    /* Drop the cup's +y face (the 4th face: axis 1, side +1). */
    uint32_t per_face = 2 * 3 * 3, top = cup_first_tri + 3 * per_face;
    memmove(s->indices + 3 * top, s->indices + 3 * (top + per_face),
            sizeof(uint32_t) * 3 * (s->triangle_count - top - per_face));
    s->triangle_count -= per_face;
    tm_transform(s, scale, off);
    if (back) /* the rounded shape, moved back exactly */
        for (uint32_t i = 0; i < s->vertex_count; i++)
            for (int k = 0; k < 3; k++)
                s->positions[3 * i + k] = (float)((double)s->positions[3 * i + k] - off[k]);
    tm_bounds(s);
}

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
        build(&s, scales[k], offs[k], k == 3);
        if (!prt_bake(&s, &p, t, NULL, &err)) {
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
