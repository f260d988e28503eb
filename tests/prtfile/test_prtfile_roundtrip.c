/* .prt write/read round trip: float32 storage is bit-exact; float16 storage is
 * within the half-precision bound and the stored error figures agree with the
 * data actually read back. */
#include <math.h>

#include "prtfile/half.h"
#include "synthetic.h"
#include "test.h"

static void compare_scene(const prt_scene *a, const prt_scene *b)
{
    CHECK(a->vertex_count == b->vertex_count && a->triangle_count == b->triangle_count, "counts");
    CHECK(a->material_count == b->material_count && a->texture_count == b->texture_count, "counts");
    size_t nv = a->vertex_count;
    CHECK(!memcmp(a->positions, b->positions, nv * 12), "positions exact");
    CHECK(!memcmp(a->normals, b->normals, nv * 12), "normals exact");
    CHECK(b->uvs && !memcmp(a->uvs, b->uvs, nv * 8), "uvs exact");
    CHECK(b->colors && !memcmp(a->colors, b->colors, nv * 16), "colors exact");
    CHECK(!memcmp(a->indices, b->indices, (size_t)a->triangle_count * 12), "indices exact");
    CHECK(!memcmp(a->vertex_material, b->vertex_material, nv * 4), "vertex_material exact");
    CHECK(!memcmp(a->materials, b->materials, a->material_count * sizeof(prt_material)), "materials exact");
    CHECK(!memcmp(a->bounds_min, b->bounds_min, 12) && !memcmp(a->bounds_max, b->bounds_max, 12), "bounds");
    CHECK(b->textures[0].width == 3 && b->textures[0].height == 2, "texture size");
    CHECK(!memcmp(a->textures[0].rgba, b->textures[0].rgba, 24), "texture bytes");
    CHECK(!memcmp(a->textures[0].average, b->textures[0].average, 12), "texture average");
}

static void compare_header(const prt_transfer *a, const prt_transfer *b)
{
    CHECK(a->policy == b->policy && a->order == b->order && a->bounces == b->bounces && a->samples == b->samples &&
              a->seed == b->seed && a->channels == b->channels && a->vertex_count == b->vertex_count &&
              a->glossy_count == b->glossy_count && a->diffuse_stderr == b->diffuse_stderr &&
              a->glossy_stderr == b->glossy_stderr && a->fit == b->fit &&
              a->refined_vertices == b->refined_vertices && a->refine_threshold == b->refine_threshold,
          "transfer header of policy %d", (int)a->policy);
    CHECK(!memcmp(&a->fit_record, &b->fit_record, sizeof a->fit_record), "fit record of policy %d", (int)a->policy);
    CHECK(!memcmp(a->glossy_slot, b->glossy_slot, a->vertex_count * 4), "glossy slots");
}

int main(void)
{
    prt_file f, g;
    prt_error err;
    synth_file(&f, 3, 8);
    const char *path32 = prt_test_tmp("roundtrip32.prt"), *path16 = prt_test_tmp("roundtrip16.prt");

    prt_write_options o32 = {0};
    CHECK(prt_file_write(path32, &f, &o32, &err), "write float32: %s", err.message);
    CHECK(prt_file_read(path32, &g, &err), "read float32: %s", err.message);
    if (g.transfer_count == 3) {
        compare_scene(&f.scene, &g.scene);
        CHECK(!strcmp(g.source, f.source), "source path");
        CHECK(g.stored_half == 0, "float32 flag");
        for (int p = 0; p < 3; p++) {
            const prt_transfer *a = &f.transfers[p], *b = prt_file_find(&g, (prt_policy)p);
            CHECK(b != NULL, "policy %d present", p);
            if (!b)
                continue;
            compare_header(a, b);
            size_t n2 = (size_t)(a->order * a->order);
            CHECK(!memcmp(a->diffuse, b->diffuse, a->vertex_count * a->channels * n2 * 4), "diffuse bit-exact");
            CHECK(!memcmp(a->glossy, b->glossy, a->glossy_count * a->channels * n2 * n2 * 4), "glossy bit-exact");
            CHECK(b->half_max_rel_error == 0 && b->half_rms_rel_error == 0, "no half error for float32");
        }
    }
    prt_file_free(&g);

    prt_write_options o16 = {.half = true};
    CHECK(prt_file_write(path16, &f, &o16, &err), "write float16: %s", err.message);
    CHECK(prt_file_read(path16, &g, &err), "read float16: %s", err.message);
    CHECK(g.stored_half == 1, "float16 flag");
    if (g.transfer_count == 3) {
        compare_scene(&f.scene, &g.scene);
        for (int p = 0; p < 3; p++) {
            const prt_transfer *a = &f.transfers[p], *b = prt_file_find(&g, (prt_policy)p);
            if (!b)
                continue;
            compare_header(a, b);
            /* Bound: round-to-nearest binary16 has relative error <= 2^-11 for
             * normal values; below 2^-14 the absolute error is <= 2^-25, i.e.
             * 2^-11 relative to the 2^-14 floor. Every value stays inside it. */
            size_t n2 = (size_t)(a->order * a->order);
            size_t nd = a->vertex_count * a->channels * n2, ng = a->glossy_count * a->channels * n2 * n2;
            double mx = 0, sq = 0;
            for (size_t i = 0; i < nd + ng; i++) {
                float x = i < nd ? a->diffuse[i] : a->glossy[i - nd];
                float y = i < nd ? b->diffuse[i] : b->glossy[i - nd];
                double e = fabs((double)y - x) / fmax(fabs((double)x), 0x1p-14);
                mx = fmax(mx, e);
                sq += e * e;
            }
            CHECK(mx <= 0x1p-11, "float16 max relative error %.3g <= 2^-11", mx);
            CHECK(mx > 0x1p-14, "float16 actually rounded (max error %.3g)", mx);
            /* The stored figures are the measured ones (float32-rounded). */
            CHECK_NEAR(b->half_max_rel_error, mx, 1e-6 * mx, "stored max error");
            CHECK_NEAR(b->half_rms_rel_error, sqrt(sq / (double)(nd + ng)), 1e-5 * mx, "stored rms error");
            double m2, r2;
            prt_transfer_half_error(a, &m2, &r2);
            CHECK_NEAR(m2, mx, 1e-12, "prt_transfer_half_error max");
        }
    }
    prt_file_free(&g);

    /* One transfer, no glossy part: the reader still gives a slot array of -1. */
    prt_transfer_free(&f.transfers[1]);
    prt_transfer_free(&f.transfers[2]);
    f.transfer_count = 1;
    free(f.transfers[0].glossy);
    free(f.transfers[0].glossy_slot);
    f.transfers[0].glossy = NULL;
    f.transfers[0].glossy_slot = NULL;
    f.transfers[0].glossy_count = 0;
    CHECK(prt_file_write(path32, &f, &o32, &err), "write diffuse only: %s", err.message);
    CHECK(prt_file_read(path32, &g, &err), "read diffuse only: %s", err.message);
    CHECK(g.transfer_count == 1 && g.transfers[0].glossy_count == 0 && g.transfers[0].glossy_slot &&
              g.transfers[0].glossy_slot[0] == -1 && g.transfers[0].glossy_slot[g.scene.vertex_count - 1] == -1,
          "slots all -1");
    CHECK(prt_file_find(&g, PRT_POLICY_SHADOWED) == NULL, "absent policy gives NULL");
    prt_file_free(&g);

    /* The writer refuses inconsistent data instead of writing a file the reader rejects. */
    f.scene.indices[4] = f.scene.vertex_count;
    CHECK(!prt_file_write(path32, &f, &o32, &err), "bad index refused");
    CHECK(strstr(err.message, "roundtrip32.prt") && strstr(err.message, "index"), "message: %s", err.message);
    f.scene.indices[4] = 0;
    f.transfers[0].diffuse[3] = NAN;
    CHECK(!prt_file_write(path32, &f, &o32, &err), "NaN transfer refused");
    prt_file_free(&f);
    return prt_test_end("test_prtfile_roundtrip");
}
