/* Malformed or unsupported glTF files give one line naming the file and the
 * problem, never a crash: truncated .glb, bad JSON, accessors outside their
 * buffer, indices out of range, no triangles, NaN positions, a missing
 * external buffer, dangling indices, a node cycle, empty and garbage files. */
#include <math.h>

#include "core/fileio.h"
#include "gltf_builder.h"
#include "scene/scene.h"
#include "test.h"

static void expect_error(const char *path, const char *want, const char *what)
{
    prt_scene s;
    prt_error err;
    memset(&s, 0x5a, sizeof s);
    bool ok = prt_scene_load_gltf(path, &s, &err);
    CHECK(!ok, "%s: loaded", what);
    if (ok) {
        prt_scene_free(&s);
        return;
    }
    const char *name = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
    CHECK(strstr(err.message, name) != NULL, "%s: message names the file: '%s'", what, err.message);
    CHECK(strstr(err.message, want) != NULL, "%s: message '%s' lacks '%s'", what, err.message, want);
    CHECK(strchr(err.message, '\n') == NULL, "%s: one line: '%s'", what, err.message);
    CHECK(s.positions == NULL && s.vertex_count == 0, "%s: scene zeroed", what);
}

static const float quad[] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
static const uint16_t tris[] = {0, 1, 2, 0, 2, 3};

/* A one-quad glTF with a custom accessor list tweak. */
static void write_quad(const char *name, const char *mesh_json, const char *buffer_uri, const float *pos,
                       const uint16_t *idx, const char *pos_extra)
{
    gltf_builder *g = calloc(1, sizeof *g);
    gb_accessor(g, pos ? pos : quad, sizeof quad, GLTF_FLOAT, "VEC3", 4, pos_extra);
    gb_accessor(g, idx ? idx : tris, sizeof tris, GLTF_USHORT, "SCALAR", 6, NULL);
    char rest[2048];
    snprintf(rest, sizeof rest, "\"meshes\": [%s], \"nodes\": [{\"mesh\": 0}], \"scenes\": [{\"nodes\": [0]}]",
             mesh_json ? mesh_json : "{\"primitives\": [{\"attributes\": {\"POSITION\": 0}, \"indices\": 1}]}");
    CHECK(gb_write(g, prt_test_tmp(name), rest, buffer_uri), "write %s", name);
    free(g);
}

static void write_text(const char *name, const char *text)
{
    prt_error err;
    CHECK(prt_write_file_atomic(prt_test_tmp(name), text, strlen(text), &err), "write %s", name);
}

int main(void)
{
    prt_set_quiet(true);
    prt_error err;

    /* The control: the same builder's good file loads. */
    write_quad("good.gltf", NULL, NULL, NULL, NULL, NULL);
    prt_scene s;
    CHECK(prt_scene_load_gltf(prt_test_tmp("good.gltf"), &s, &err), "good file loads: %s", err.message);
    prt_scene_free(&s);

    /* Truncated .glb (of the default scene) at a set of cut points. */
    CHECK(prt_scene_build_default(&s, &err), "default scene");
    const char *glb = prt_test_tmp("whole.glb");
    CHECK(prt_scene_write_gltf(glb, &s, &err), "write glb: %s", err.message);
    prt_scene_free(&s);
    unsigned char *data;
    size_t size;
    CHECK(prt_read_file(glb, &data, &size, &err), "read glb");
    size_t cuts[] = {4, 11, 12, 19, 20, 21, 100, 1000, size / 3, size / 2, size - 100, size - 1};
    for (size_t k = 0; k < sizeof cuts / sizeof *cuts; k++) {
        char what[64];
        snprintf(what, sizeof what, "glb truncated to %zu of %zu", cuts[k], size);
        CHECK(prt_write_file_atomic(prt_test_tmp("truncated.glb"), data, cuts[k], &err), "write");
        expect_error(prt_test_tmp("truncated.glb"), "truncated", what);
    }
    /* A glb whose JSON chunk is cut: header length fixed up to match. */
    unsigned char *d2 = malloc(size);
    memcpy(d2, data, size);
    uint32_t jlen;
    memcpy(&jlen, d2 + 12, 4);
    uint32_t total = 20 + jlen / 2;
    memcpy(d2 + 8, &total, 4);
    CHECK(prt_write_file_atomic(prt_test_tmp("cutjson.glb"), d2, total, &err), "write");
    expect_error(prt_test_tmp("cutjson.glb"), "truncated", "glb with its JSON chunk cut");
    uint32_t version = 1;
    memcpy(d2, data, size);
    memcpy(d2 + 4, &version, 4);
    CHECK(prt_write_file_atomic(prt_test_tmp("v1.glb"), d2, size, &err), "write");
    expect_error(prt_test_tmp("v1.glb"), "version", "glb version 1");
    free(d2);
    free(data);

    write_text("badjson.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [");
    expect_error(prt_test_tmp("badjson.gltf"), "badjson.gltf", "bad JSON");
    write_text("empty.gltf", "");
    expect_error(prt_test_tmp("empty.gltf"), "empty.gltf", "empty file");
    write_text("garbage.glb", "\x01\x02\x03 not a gltf at all \xff\xfe");
    expect_error(prt_test_tmp("garbage.glb"), "garbage.glb", "garbage");
    expect_error(prt_test_tmp("does_not_exist.gltf"), "cannot open", "missing file");

    /* Accessor past the end of its buffer view (count 1000 of 4). */
    write_quad("range.gltf", NULL, NULL, NULL, NULL, NULL);
    {
        gltf_builder *g = calloc(1, sizeof *g);
        gb_accessor(g, quad, sizeof quad, GLTF_FLOAT, "VEC3", 1000, NULL);
        gb_accessor(g, tris, sizeof tris, GLTF_USHORT, "SCALAR", 6, NULL);
        gb_write(g, prt_test_tmp("range.gltf"),
                 "\"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 0}, \"indices\": 1}]}],"
                 "\"nodes\": [{\"mesh\": 0}], \"scenes\": [{\"nodes\": [0]}]",
                 NULL);
        free(g);
    }
    expect_error(prt_test_tmp("range.gltf"), "outside", "accessor out of buffer range");

    const uint16_t bad_idx[] = {0, 1, 2, 0, 2, 7};
    write_quad("index.gltf", NULL, NULL, NULL, bad_idx, NULL);
    expect_error(prt_test_tmp("index.gltf"), "index 7 out of range", "index out of range");

    write_quad("points.gltf", "{\"primitives\": [{\"attributes\": {\"POSITION\": 0}, \"mode\": 0}]}", NULL, NULL, NULL,
               NULL);
    expect_error(prt_test_tmp("points.gltf"), "no triangles", "points only");
    write_text("nomesh.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [{}], \"scenes\": [{\"nodes\": [0]}]}");
    expect_error(prt_test_tmp("nomesh.gltf"), "no triangles", "no meshes");

    const float nanpos[] = {0, 0, 0, 1, NAN, 0, 1, 1, 0, 0, 1, 0};
    write_quad("nan.gltf", NULL, NULL, nanpos, NULL, NULL);
    expect_error(prt_test_tmp("nan.gltf"), "NaN", "NaN position");

    write_quad("missingbuf.gltf", NULL, "missing_buffer.bin", NULL, NULL, NULL);
    expect_error(prt_test_tmp("missingbuf.gltf"), "missing_buffer.bin", "missing external buffer");

    write_quad("dangling.gltf", "{\"primitives\": [{\"attributes\": {\"POSITION\": 9}, \"indices\": 1}]}", NULL, NULL,
               NULL, NULL);
    expect_error(prt_test_tmp("dangling.gltf"), "does not exist", "accessor index out of range");
    write_quad("badmat.gltf", "{\"primitives\": [{\"attributes\": {\"POSITION\": 0}, \"material\": 3}]}", NULL, NULL,
               NULL, NULL);
    expect_error(prt_test_tmp("badmat.gltf"), "material 3 does not exist", "material index out of range");

    {
        gltf_builder *g = calloc(1, sizeof *g);
        gb_accessor(g, quad, sizeof quad, GLTF_FLOAT, "VEC3", 4, NULL);
        gb_write(g, prt_test_tmp("cycle.gltf"),
                 "\"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 0}}]}],"
                 "\"nodes\": [{\"mesh\": 0, \"children\": [1]}, {\"children\": [0]}], \"scenes\": [{\"nodes\": [0]}]",
                 NULL);
        gb_write(g, prt_test_tmp("badnode.gltf"),
                 "\"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 0}}]}],"
                 "\"nodes\": [{\"mesh\": 0, \"children\": [5]}], \"scenes\": [{\"nodes\": [0]}]",
                 NULL);
        gb_write(g, prt_test_tmp("badmatrix.gltf"),
                 "\"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 0}}]}],"
                 "\"nodes\": [{\"mesh\": 0, \"matrix\": [1, 0, 0]}], \"scenes\": [{\"nodes\": [0]}]",
                 NULL);
        free(g);
    }
    /* An image that declares 10000 x 10000 pixels (a PNG header only; stb
     * itself refuses images over 2^30 bytes, this one it would decode):
     * refused before decoding, not a 400 MB allocation. */
    {
        gltf_builder *g = calloc(1, sizeof *g);
        gb_accessor(g, quad, sizeof quad, GLTF_FLOAT, "VEC3", 4, NULL);
        static const unsigned char png[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R',
                                            0, 0, 0x27, 0x10, 0, 0, 0x27, 0x10, 8, 6, 0, 0, 0, 0, 0, 0, 0};
        char rest[1024];
        int n = snprintf(rest, sizeof rest, "%s",
                         "\"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 0}, \"material\": 0}]}],"
                         "\"materials\": [{\"pbrMetallicRoughness\": {\"baseColorTexture\": {\"index\": 0}}}],"
                         "\"textures\": [{\"source\": 0}], \"images\": [{\"uri\": \"data:image/png;base64,");
        FILE *mem = fmemopen(rest + n, sizeof rest - (size_t)n, "w");
        gb_base64(png, sizeof png, mem);
        fclose(mem);
        strncat(rest, "\"}], \"nodes\": [{\"mesh\": 0}], \"scenes\": [{\"nodes\": [0]}]", sizeof rest - strlen(rest) - 1);
        gb_write(g, prt_test_tmp("hugeimage.gltf"), rest, NULL);
        free(g);
    }
    expect_error(prt_test_tmp("hugeimage.gltf"), "10000x10000", "huge image");
    expect_error(prt_test_tmp("cycle.gltf"), "cycle", "node cycle");
    expect_error(prt_test_tmp("badnode.gltf"), "node 5 does not exist", "child index out of range");
    expect_error(prt_test_tmp("badmatrix.gltf"), "matrix", "matrix of 3 numbers");
    return prt_test_end("test_scene_errors");
}
