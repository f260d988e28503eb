/* `prt scene` through the executable: writes .glb and .gltf that load back as
 * the default scene; refuses a missing -o (usage, 2) and a bad extension
 * (runtime error, 1) without leaving a file behind. */
#include <stdio.h>
#include <sys/wait.h>

#include "core/fileio.h"
#include "scene/scene.h"
#include "test.h"

static int run(const char *cmd)
{
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int main(void)
{
    const char *exe = getenv("PRT_EXE");
    if (!exe) {
        printf("SKIP: PRT_EXE not set\n");
        return 77;
    }
    prt_scene ref, s;
    prt_error err;
    CHECK(prt_scene_build_default(&ref, &err), "build");
    const char *outs[] = {prt_test_tmp("cli_scene.glb"), prt_test_tmp("cli_scene.gltf")};
    char cmd[8192];
    for (int k = 0; k < 2; k++) {
        remove(outs[k]);
        snprintf(cmd, sizeof cmd, "'%s' scene -o '%s' 2>/dev/null", exe, outs[k]);
        CHECK(run(cmd) == 0, "prt scene -o %s", outs[k]);
        CHECK(prt_scene_load_gltf(outs[k], &s, &err), "reload: %s", err.message);
        CHECK(s.vertex_count == ref.vertex_count && s.triangle_count == ref.triangle_count &&
                  s.material_count == ref.material_count,
              "%s: counts %u/%u/%u", outs[k], s.vertex_count, s.triangle_count, s.material_count);
        CHECK(!memcmp(s.bounds_min, ref.bounds_min, 12) && !memcmp(s.bounds_max, ref.bounds_max, 12), "bounds");
        for (uint32_t m = 0; m < s.material_count && m < ref.material_count; m++)
            CHECK(!strcmp(s.materials[m].name, ref.materials[m].name) &&
                      s.materials[m].specular == ref.materials[m].specular &&
                      s.materials[m].roughness == ref.materials[m].roughness,
                  "material %u", m);
        prt_scene_free(&s);
    }
    snprintf(cmd, sizeof cmd, "'%s' scene 2>/dev/null", exe);
    CHECK(run(cmd) == 2, "missing -o is a usage error");
    const char *bad = prt_test_tmp("cli_scene.obj");
    remove(bad);
    snprintf(cmd, sizeof cmd, "'%s' scene -o '%s' 2>/dev/null", exe, bad);
    CHECK(run(cmd) == 1, "bad extension is an error");
    CHECK(!prt_file_exists(bad), "no file written");
    prt_scene_free(&ref);
    return prt_test_end("test_cli_scene");
}
