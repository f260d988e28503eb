/* prt render: one offscreen PRT frame of a .prt file under an environment
 * map, written as a linear float EXR (RGBA, alpha = coverage). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "app/app_util.h"
#include "app/cli.h"
#include "app/commands.h"
#include "core/rotation.h"
#include "image/envmap.h"
#include "image/image.h"
#include "prtfile/prtfile.h"
#include "render/renderer.h"
#include "sh/sh.h"

static const char usage[] =
    "usage: prt render FILE.prt --env ENV -o OUT.exr [options]\n"
    "\n"
    "Renders FILE.prt lit by the environment map ENV (lat-long .hdr/.exr/.pfm) on the\n"
    "GPU and writes a linear float EXR: RGB radiance (no tone mapping), alpha 1 where\n"
    "the mesh covers the pixel centre, 0 where the background (the environment\n"
    "itself) shows. The map is projected to SH at the file's order.\n"
    "\n"
    "options:\n"
    "  --width W, --height H        image size (default 512 x 512)\n"
    "  --camera-pos X,Y,Z           eye (default: frames the scene's box from +Z)\n"
    "  --camera-target X,Y,Z        look-at point (default: the box centre)\n"
    "  --fov DEG                    vertical field of view (default 40)\n"
    "  --rotate-env AX,AY,AZ,DEG    rotate the environment: L'(w) = L(R^-1 w)\n"
    "  --rotate-object AX,AY,AZ,DEG rotate the object about its box centre\n"
    "                               (lighting as if the environment turned by R^-1)\n"
    "  --policy P                   unshadowed|shadowed|interreflected|glossy-interreflected\n"
    "                               (default: the file's most complete: glossy-interreflected,\n"
    "                               interreflected, shadowed, unshadowed)\n"
    "  --png PREVIEW.png            also write an sRGB 8-bit preview\n"
    "  --exposure EV                preview exposure in stops (default 0)\n"
    "  --device N|NAME              Vulkan device index or name substring (or env PRT_DEVICE)\n";

static float srgb_encode(float x)
{
    if (!(x > 0))
        return 0;
    if (x >= 1)
        return 1;
    return x <= 0.0031308f ? 12.92f * x : 1.055f * powf(x, 1 / 2.4f) - 0.055f;
}

static bool write_preview(const char *path, const prt_image *img, double ev, prt_error *err)
{
    prt_image out;
    if (!prt_image_create(&out, img->width, img->height, 3, err))
        return false;
    float scale = (float)pow(2.0, ev);
    for (long p = 0; p < (long)img->width * img->height; p++)
        for (int c = 0; c < 3; c++)
            out.pixels[3 * p + c] = srgb_encode(img->pixels[4 * p + c] * scale);
    bool ok = prt_image_write(path, &out, err);
    prt_image_free(&out);
    return ok;
}

int prt_cmd_render(int argc, char **argv)
{
    const char *in_path = NULL, *env_path = NULL, *out_path = NULL, *png_path = NULL;
    const char *rot_env = NULL, *rot_obj = NULL, *policy_name = NULL, *device = NULL;
    int width = 512, height = 512;
    double pos[3], target[3], fov = PRT_CAMERA_DEFAULT_FOV, ev = 0;
    bool have_pos = false, have_target = false;
    prt_cli cli = prt_cli_begin("render", argc, argv, usage);
    while (prt_cli_next(&cli)) {
        if (prt_cli_string(&cli, "--env", &env_path)) {
        } else if (prt_cli_string(&cli, "-o", &out_path)) {
        } else if (prt_cli_int(&cli, "--width", 1, 16384, &width)) {
        } else if (prt_cli_int(&cli, "--height", 1, 16384, &height)) {
        } else if (prt_cli_vec3(&cli, "--camera-pos", pos)) {
            have_pos = true;
        } else if (prt_cli_vec3(&cli, "--camera-target", target)) {
            have_target = true;
        } else if (prt_cli_double(&cli, "--fov", 0.01, 179, &fov)) {
        } else if (prt_cli_string(&cli, "--rotate-env", &rot_env)) {
        } else if (prt_cli_string(&cli, "--rotate-object", &rot_obj)) {
        } else if (prt_cli_string(&cli, "--policy", &policy_name)) {
        } else if (prt_cli_string(&cli, "--png", &png_path)) {
        } else if (prt_cli_double(&cli, "--exposure", -64, 64, &ev)) {
        } else if (prt_cli_string(&cli, "--device", &device)) {
        } else if (prt_cli_positional(&cli, &in_path)) {
        } else
            prt_cli_unknown(&cli);
    }
    if (cli.status >= 0)
        return cli.status;
    if (!in_path)
        return prt_cli_usage_error(&cli, "FILE.prt is required");
    if (!env_path)
        return prt_cli_usage_error(&cli, "--env ENV is required");
    if (!out_path)
        return prt_cli_usage_error(&cli, "-o OUT.exr is required");
    int policy = -1;
    if (policy_name && (policy = prt_policy_parse(policy_name)) < 0)
        return prt_cli_usage_error(&cli, "--policy: unknown policy '%s' (unshadowed, shadowed, interreflected, "
                                   "glossy-interreflected)",
                                   policy_name);
    prt_error err;
    double r_env[9], r_obj[9];
    prt_rot_identity(r_env);
    prt_rot_identity(r_obj);
    if ((rot_env && !prt_rot_parse(rot_env, "--rotate-env", r_env, &err)) ||
        (rot_obj && !prt_rot_parse(rot_obj, "--rotate-object", r_obj, &err)))
        return prt_cli_usage_error(&cli, "%s", err.message);

    prt_file file = {0};
    prt_image env = {0}, img = {0};
    prt_gpu gpu = {0};
    prt_renderer r = {0};
    prt_offscreen off = {0};
    int status = 1;
    if (!prt_file_read(in_path, &file, &err))
        goto done;
    if (policy < 0) {
        const prt_transfer *best = prt_most_complete_transfer(&file);
        if (!best) {
            prt_fail(&err, "%s: holds no transfer", in_path);
            goto done;
        }
        policy = (int)best->policy;
    } else if (!prt_file_find(&file, (prt_policy)policy)) {
        prt_fail(&err, "%s: has no %s transfer (bake it with --policy %s)", in_path,
                 prt_policy_name((prt_policy)policy), prt_policy_name((prt_policy)policy));
        goto done;
    }
    int order = prt_file_find(&file, (prt_policy)policy)->order;
    if (!prt_envmap_load(env_path, &env, &err))
        goto done;
    double coeffs[3 * PRT_GPU_MAX_COEFFS];
    if (order > PRT_GPU_MAX_ORDER) {
        prt_fail(&err, "%s: order %d; the renderer supports orders up to %d", in_path, order, PRT_GPU_MAX_ORDER);
        goto done;
    }
    prt_sh_project_latlong(&env, order, coeffs);

    prt_gpu_params gp = {.device = device};
    if (!prt_gpu_create(&gpu, &gp, &err))
        goto done;
    prt_render_params rp = {.policy = (prt_policy)policy};
    if (!prt_renderer_create(&r, &gpu, &file, &rp, &err)) {
        prt_fail_in(&err, in_path);
        goto done;
    }
    if (!prt_renderer_set_env_map(&r, &env, &err) ||
        !prt_offscreen_create(&r, (uint32_t)width, (uint32_t)height, &off, &err))
        goto done;
    prt_render_view view;
    prt_render_view_default(&r, width, height, &view);
    if (!prt_camera_from_flags(&view.camera, width, height, fov, have_pos ? pos : NULL,
                               have_target ? target : NULL, r.bounds_min, r.bounds_max, &err))
        goto done;
    memcpy(view.env_rotation, r_env, sizeof r_env);
    memcpy(view.object_rotation, r_obj, sizeof r_obj);
    view.env_coeffs = coeffs;
    if (!prt_offscreen_render(&r, &off, &view, &img, &err) || !prt_image_write(out_path, &img, &err) ||
        (png_path && !write_preview(png_path, &img, ev, &err)))
        goto done;
    status = 0;
done:
    if (status)
        prt_report(&err);
    prt_image_free(&img);
    prt_offscreen_destroy(&r, &off);
    prt_renderer_destroy(&r);
    prt_gpu_destroy(&gpu);
    prt_image_free(&env);
    prt_file_free(&file);
    return status;
}
