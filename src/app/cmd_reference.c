/* prt reference: Monte Carlo ground truth for a glTF scene under an
 * environment map, with the shading model of CONVENTIONS.md and no SH
 * (reference/reference.h), aligned pixel for pixel with `prt render`. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app/app_util.h"
#include "app/cli.h"
#include "app/commands.h"
#include "core/camera.h"
#include "core/rotation.h"
#include "core/timer.h"
#include "image/envmap.h"
#include "image/image.h"
#include "reference/reference.h"
#include "scene/scene.h"
#include "sh/sh.h"

static const char usage[] =
    "usage: prt reference SCENE.gltf|.glb --env ENV -o OUT.exr [--spp N]\n"
    "         [--policy unshadowed|shadowed|interreflected|glossy-interreflected]\n"
    "         [--bounces B]\n"
    "         [--width W --height H] [--camera-pos X,Y,Z --camera-target X,Y,Z --fov DEG]\n"
    "         [--rotate-env AX,AY,AZ,DEG] [--rotate-object AX,AY,AZ,DEG]\n"
    "         [--env-order N] [--pixel-centers] [--seed X] [--threads T]\n"
    "         [--sampling mis|env|lobe] [--indirect-texture exact|average]\n"
    "         [--control-variate N]\n"
    "\n"
    "Path-traces the scene with the shading model of `prt render` (diffuse + normalised\n"
    "Phong about the reflection vector, no Fresnel) and the same transfer policy, but\n"
    "lit by the full-resolution map (nearest texel) instead of its SH projection.\n"
    "Writes a linear RGBA float EXR: RGB radiance (the map itself where primary rays\n"
    "miss), alpha = the fraction of the pixel's samples that hit geometry.\n"
    "\n"
    "  --spp N          samples per pixel (default 64); OUT is rewritten about every\n"
    "                   10 s with the samples so far (progressive)\n"
    "  --policy P       default shadowed; --bounces B for the interreflected policies\n"
    "                   (default 2); interreflected gathers the diffuse light leaving\n"
    "                   hit points, glossy-interreflected their whole exit radiance\n"
    "  --width/--height image size (default 512 x 512)\n"
    "  camera flags     as `prt render`; default: frame the bounding box from +Z\n"
    "  --rotate-env R   L'(w) = L(R^-1 w); --rotate-object R turns the geometry by R\n"
    "                   about its bounding-box centre (camera and map stay)\n"
    "  --env-order N    light with the order-N SH reconstruction of the map and the\n"
    "                   order-N zonal expansion of the glossy lobe: what an order-N\n"
    "                   bake renders, up to its noise and vertex interpolation\n"
    "  --pixel-centers  every primary ray through the pixel centre, as a rasteriser\n"
    "                   without multisampling (default: jittered, antialiased)\n"
    "  --seed X         the image depends only on the seed (not on --threads)\n"
    "  --threads T      worker threads (default: all cores)\n"
    "  --sampling S     environment light estimator: mis (default), env or lobe only\n"
    "  --indirect-texture average: interreflected light leaves textured surfaces with\n"
    "                   the texture's average colour, as the bake does (default exact)\n"
    "  --control-variate N  subtract the order-N SH projection of the (clamped) map\n"
    "                   and add its exact integral: 20-30% less noise for open scenes\n"
    "                   under skies, more in enclosed ones (default 0: off)\n";

typedef struct progress_state {
    double t0, last_draw, last_write;
    bool tty;
    const char *out_path;
    bool write_failed;
    prt_error write_err;
} progress_state;

static void on_progress(void *user, double fraction)
{
    progress_state *ps = user;
    if (!ps->tty)
        return;
    double now = prt_now_seconds();
    if (now - ps->last_draw < 0.2 && fraction < 1)
        return;
    ps->last_draw = now;
    double el = now - ps->t0;
    int filled = (int)(fraction * 30);
    char bar[31];
    for (int i = 0; i < 30; i++)
        bar[i] = i < filled ? '#' : '.';
    bar[30] = 0;
    if (fraction > 0 && fraction < 1)
        fprintf(stderr, "\rprt: reference: [%s] %3.0f%%  %.1f s, %.1f s left ", bar,
                100 * fraction, el, el * (1 - fraction) / fraction);
    else
        fprintf(stderr, "\rprt: reference: [%s] %3.0f%%  %.1f s            ", bar,
                100 * fraction, el);
}

static bool on_pass(void *user, const prt_image *img, int spp_done)
{
    (void)spp_done;
    progress_state *ps = user;
    double now = prt_now_seconds();
    if (now - ps->last_write >= 10 && !ps->write_failed) {
        if (!prt_image_write(ps->out_path, img, &ps->write_err)) {
            ps->write_failed = true;
            return false; /* no point rendering what cannot be written */
        }
        ps->last_write = now;
    }
    return true;
}

int prt_cmd_reference(int argc, char **argv)
{
    const char *scene_path = NULL, *env_path = NULL, *out_path = NULL;
    const char *policy_name = "shadowed", *rot_env_text = NULL, *rot_obj_text = NULL;
    const char *sampling_name = "mis", *indirect_tex = "exact";
    int cv_order = 0;
    int spp = 64, bounces = -1, width = 512, height = 512, threads = 0, env_order = 0;
    const char *seed_text = NULL;
    unsigned long long seed = 0;
    double fov = PRT_CAMERA_DEFAULT_FOV;
    double cam_pos[3], cam_target[3];
    bool has_pos = false, has_target = false, pixel_centers = false;
    prt_cli cli = prt_cli_begin("reference", argc, argv, usage);
    while (prt_cli_next(&cli)) {
        if (prt_cli_string(&cli, "--env", &env_path)) {
        } else if (prt_cli_string(&cli, "-o", &out_path)) {
        } else if (prt_cli_int(&cli, "--spp", 1, 1 << 24, &spp)) {
        } else if (prt_cli_int(&cli, "--bounces", 0, 1000, &bounces)) {
        } else if (prt_cli_string(&cli, "--policy", &policy_name)) {
        } else if (prt_cli_int(&cli, "--width", 1, 16384, &width)) {
        } else if (prt_cli_int(&cli, "--height", 1, 16384, &height)) {
        } else if (prt_cli_vec3(&cli, "--camera-pos", cam_pos)) {
            has_pos = true;
        } else if (prt_cli_vec3(&cli, "--camera-target", cam_target)) {
            has_target = true;
        } else if (prt_cli_double(&cli, "--fov", 0.01, 179.0, &fov)) {
        } else if (prt_cli_string(&cli, "--rotate-env", &rot_env_text)) {
        } else if (prt_cli_string(&cli, "--rotate-object", &rot_obj_text)) {
        } else if (prt_cli_string(&cli, "--seed", &seed_text)) {
        } else if (prt_cli_int(&cli, "--threads", 1, 256, &threads)) {
        } else if (prt_cli_int(&cli, "--env-order", 1, PRT_SH_MAX_ORDER, &env_order)) {
        } else if (prt_cli_flag(&cli, "--pixel-centers")) {
            pixel_centers = true;
        } else if (prt_cli_string(&cli, "--sampling", &sampling_name)) {
        } else if (prt_cli_string(&cli, "--indirect-texture", &indirect_tex)) {
        } else if (prt_cli_int(&cli, "--control-variate", 0, PRT_SH_MAX_ORDER, &cv_order)) {
        } else if (prt_cli_positional(&cli, &scene_path)) {
        } else
            prt_cli_unknown(&cli);
    }
    if (cli.status >= 0)
        return cli.status;
    if (!scene_path)
        return prt_cli_usage_error(&cli, "a SCENE.gltf or .glb is required");
    if (!env_path)
        return prt_cli_usage_error(&cli, "--env ENV is required");
    if (!out_path)
        return prt_cli_usage_error(&cli, "-o OUT.exr is required");
    if (!prt_has_suffix(out_path, ".exr") && !prt_has_suffix(out_path, ".EXR"))
        return prt_cli_usage_error(&cli, "-o must name an .exr file (linear float output)");
    if (seed_text) {
        char *end;
        errno = 0;
        seed = strtoull(seed_text, &end, 0);
        if (end == seed_text || *end || errno || seed_text[0] == '-')
            return prt_cli_usage_error(&cli, "--seed expects an unsigned integer, got '%s'", seed_text);
    }
    int policy = prt_policy_parse(policy_name);
    if (policy < 0)
        return prt_cli_usage_error(&cli, "unknown --policy '%s' (unshadowed, shadowed, interreflected, "
                                         "glossy-interreflected)",
                                   policy_name);
    if (bounces >= 0 && !prt_policy_interreflects((prt_policy)policy))
        return prt_cli_usage_error(&cli, "--bounces needs --policy interreflected or glossy-interreflected");
    if (bounces < 0)
        bounces = 2; /* the bake's default */
    prt_reference_sampling sampling;
    if (strcmp(sampling_name, "mis") == 0)
        sampling = PRT_REFERENCE_SAMPLE_MIS;
    else if (strcmp(sampling_name, "env") == 0)
        sampling = PRT_REFERENCE_SAMPLE_ENV;
    else if (strcmp(sampling_name, "lobe") == 0)
        sampling = PRT_REFERENCE_SAMPLE_LOBE;
    else
        return prt_cli_usage_error(&cli, "unknown --sampling '%s' (mis, env, lobe)", sampling_name);
    if (cv_order > 0 && (env_order > 0 || sampling != PRT_REFERENCE_SAMPLE_MIS))
        return prt_cli_usage_error(&cli, "--control-variate needs the full map with MIS sampling");
    if (sampling != PRT_REFERENCE_SAMPLE_MIS && env_order > 0)
        return prt_cli_usage_error(&cli, "--sampling applies to the full map, not --env-order");
    if (strcmp(indirect_tex, "exact") != 0 && strcmp(indirect_tex, "average") != 0)
        return prt_cli_usage_error(&cli, "unknown --indirect-texture '%s' (exact, average)",
                                   indirect_tex);
    prt_error err;
    double rot_env[9], rot_obj[9];
    if (rot_env_text && !prt_rot_parse(rot_env_text, "--rotate-env", rot_env, &err))
        return prt_cli_usage_error(&cli, "%s", err.message);
    if (rot_obj_text && !prt_rot_parse(rot_obj_text, "--rotate-object", rot_obj, &err))
        return prt_cli_usage_error(&cli, "%s", err.message);

    prt_scene scene = {0};
    prt_image env = {0}, img = {0};
    prt_reference *ref = NULL;
    int status = 0;
    if (!prt_scene_load_gltf(scene_path, &scene, &err) || !prt_envmap_load(env_path, &env, &err)) {
        status = prt_report(&err);
        goto done;
    }
    prt_reference_params params = {
        .policy = (prt_policy)policy,
        .bounces = prt_policy_interreflects((prt_policy)policy) ? bounces : 0,
        .env_order = env_order,
        .rotate_env = rot_env_text ? rot_env : NULL,
        .rotate_object = rot_obj_text ? rot_obj : NULL,
        .sampling = sampling,
        .indirect_texture_average = strcmp(indirect_tex, "average") == 0,
        .control_variate_order = cv_order,
        .build_threads = threads,
    };
    if (!prt_reference_create(&ref, &scene, &env, &params, &err)) {
        status = prt_report(&err);
        goto done;
    }

    /* The camera frames the unrotated bounds, as `prt render` does. */
    prt_camera cam;
    prt_scene_update_bounds(&scene);
    if (!prt_camera_from_flags(&cam, width, height, fov, has_pos ? cam_pos : NULL,
                               has_target ? cam_target : NULL, scene.bounds_min, scene.bounds_max, &err)) {
        status = prt_cli_usage_error(&cli, "%s", err.message);
        goto done;
    }

    progress_state ps = {.t0 = prt_now_seconds(), .tty = isatty(2), .out_path = out_path};
    ps.last_write = ps.t0;
    prt_reference_render_params rp = {
        .spp = spp, .threads = threads, .seed = (uint64_t)seed, .pixel_centers = pixel_centers,
        .on_pass = on_pass, .on_progress = on_progress, .user = &ps,
    };
    if (!prt_reference_render(ref, &cam, &rp, &img, &err)) {
        status = prt_report(&err);
        goto done;
    }
    if (ps.tty)
        fputc('\n', stderr);
    if (ps.write_failed || !prt_image_write(out_path, &img, &err)) {
        status = prt_report(ps.write_failed ? &ps.write_err : &err);
        goto done;
    }
    double secs = prt_now_seconds() - ps.t0;
    double samples = (double)width * height * spp;
    char pol[64];
    if (prt_policy_interreflects((prt_policy)policy))
        snprintf(pol, sizeof pol, "%s, %d bounce%s", prt_policy_name((prt_policy)policy), bounces,
                 bounces == 1 ? "" : "s");
    else
        snprintf(pol, sizeof pol, "%s", prt_policy_name((prt_policy)policy));
    fprintf(stderr, "prt: reference: %s: %dx%d, %d spp, %s, %.2f s, %.3g samples/s\n", out_path,
            width, height, spp, pol, secs, secs > 0 ? samples / secs : 0.0);
done:
    prt_image_free(&img);
    prt_reference_destroy(&ref);
    prt_image_free(&env);
    prt_scene_free(&scene);
    return status;
}
