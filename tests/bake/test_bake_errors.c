/* Bad scenes and parameters fail with one clear line and leave the outputs
 * zeroed (nothing leaks: this also runs under ASan). */
#include "test.h"
#include "test_meshes.h"

static void expect_fail(prt_scene *s, const prt_bake_params *p, const char *needle)
{
    prt_transfer t[3];
    memset(t, 0x5a, sizeof t);
    prt_error err = {0};
    CHECK(!prt_bake(s, p, t, NULL, &err), "bake must fail (%s)", needle);
    CHECK(strncmp(err.message, "bake: ", 6) == 0 && strstr(err.message, needle), "message '%s' lacks '%s'",
          err.message, needle);
    CHECK(t[0].diffuse == NULL && t[0].glossy == NULL && t[0].glossy_slot == NULL, "outputs zeroed");
}

int main(void)
{
    prt_scene s;
    tm_begin(&s, 1);
    double o[3] = {0, 0, 0}, u[3] = {1, 0, 0}, v[3] = {0, 1, 0};
    tm_quad(&s, o, u, v, 2, 0);
    tm_bounds(&s);
    prt_bake_params p = {.samples = 8, .threads = 1};

    prt_bake_params q = p;
    q.order = 9;
    expect_fail(&s, &q, "order 9");
    q = p;
    q.samples = -3;
    expect_fail(&s, &q, "samples");
    q = p;
    q.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_INTERREFLECTED);
    q.bounces = -1;
    expect_fail(&s, &q, "bounces");
    q = p;
    q.policies = PRT_BAKE_POLICY_MASK + 1; /* the first unknown bit */
    expect_fail(&s, &q, "policy");

    s.indices[4] = 1000;
    expect_fail(&s, &p, "out of range");
    s.indices[4] = 1;
    s.vertex_material[3] = 7;
    expect_fail(&s, &p, "material 7");
    s.vertex_material[3] = 0;
    s.positions[5] = NAN;
    expect_fail(&s, &p, "non-finite");
    s.positions[5] = 0;
    s.materials[0].texture = 2;
    expect_fail(&s, &p, "texture");
    s.materials[0].texture = -1;
    uint32_t tc = s.triangle_count;
    s.triangle_count = 0;
    expect_fail(&s, &p, "no triangles");
    s.triangle_count = tc;

    /* All vertices in one point: zero extent. */
    prt_scene z;
    tm_begin(&z, 1);
    double n[3] = {0, 0, 1};
    for (int k = 0; k < 3; k++)
        tm_vertex(&z, o, n, 0);
    tm_tri(&z, 0, 1, 2);
    expect_fail(&z, &p, "zero extent");
    tm_free(&z);

    /* A zero normal falls back to the face's; the bake still works. */
    s.normals[0] = s.normals[1] = s.normals[2] = 0;
    prt_transfer t;
    prt_error err;
    CHECK(prt_bake(&s, &p, &t, NULL, &err), "zero normal: %s", err.message);
    CHECK_NEAR(t.diffuse[0], 0.28209479, 1e-6, "zero normal replaced by the face normal");
    prt_transfer_free(&t);
    tm_free(&s);
    return prt_test_end("test_bake_errors");
}
