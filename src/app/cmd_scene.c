/* prt scene: writes the bundled default scene (src/scene/default_scene.c) as
 * glTF. data/default.glb is this command's output, committed so that the
 * README's commands work without running it:
 *     prt scene -o data/default.glb */
#include <stdio.h>

#include "app/cli.h"
#include "app/commands.h"
#include "scene/scene.h"

static const char usage[] =
    "usage: prt scene -o OUT.glb|OUT.gltf\n"
    "\n"
    "Writes the default scene: a studio backdrop (floor curving up into a wall\n"
    "behind, facing the default camera on +Z), a glossy red torus knot (dielectric,\n"
    "roughness 0.3) and a thin blue diffuse plate; about 7.8k vertices and 15k\n"
    "triangles, +Y up, in metres. .gltf embeds its buffer as a data URI.\n";

int prt_cmd_scene(int argc, char **argv)
{
    const char *out_path = NULL;
    prt_cli cli = prt_cli_begin("scene", argc, argv, usage);
    while (prt_cli_next(&cli)) {
        if (prt_cli_string(&cli, "-o", &out_path)) {
        } else
            prt_cli_unknown(&cli);
    }
    if (cli.status >= 0)
        return cli.status;
    if (!out_path)
        return prt_cli_usage_error(&cli, "-o OUT.glb is required");
    prt_scene scene;
    prt_error err;
    if (!prt_scene_build_default(&scene, &err))
        return prt_report(&err);
    bool ok = prt_scene_write_gltf(out_path, &scene, &err);
    if (ok)
        fprintf(stderr, "prt: wrote %s (%u vertices, %u triangles, %u materials)\n", out_path,
                scene.vertex_count, scene.triangle_count, scene.material_count);
    prt_scene_free(&scene);
    return ok ? 0 : prt_report(&err);
}
