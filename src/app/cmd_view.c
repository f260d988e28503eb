/* prt view: the windowed demo (src/view/viewer.h does the work). Parses the
 * flags of prt render plus the demo's own, and expands directories given as
 * environments into their maps. */
#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "app/app_util.h"
#include "app/cli.h"
#include "app/commands.h"
#include "prtfile/transfer.h"
#include "core/camera.h"
#include "core/rotation.h"
#include "view/controls.h"
#include "view/ui_script.h"
#include "view/viewer.h"

#define MAX_ENV_ARGS 256
#define MAX_ENVS 4096

static const char usage[] =
    "usage: prt view FILE.prt --env ENV [ENV ...] [options]\n"
    "\n"
    "Opens a window showing FILE.prt lit by the environment maps (lat-long\n"
    ".hdr/.exr/.pfm; a directory means every such map in it, sorted by name), with\n"
    "the shading of prt render. The first map is loaded before the first frame, the\n"
    "others in the background. A control panel (Tab or F1 shows and hides it) holds\n"
    "every setting below, the maps, the light as the renderer sees it (the map\n"
    "beside its SH reconstruction at the file's order), frame timings and what the\n"
    "file holds; frame time, SH order, policy, environment and vsync are also in\n"
    "the window title.\n"
    "\n"
    "options:\n"
    "  --width W, --height H        window size (default 960 x 720)\n"
    "  --camera-pos X,Y,Z           eye (default: frames the scene's box from +Z)\n"
    "  --camera-target X,Y,Z        look-at point (default: the box centre)\n"
    "  --fov DEG                    vertical field of view (default 40)\n"
    "  --rotate-env AX,AY,AZ,DEG    initial environment rotation: L'(w) = L(R^-1 w)\n"
    "  --rotate-object AX,AY,AZ,DEG initial object rotation about its box centre\n"
    "  --policy P                   unshadowed|shadowed|interreflected|glossy-interreflected\n"
    "                               to start with\n"
    "                               (default: the file's most complete)\n"
    "  --frames N                   render N frames, then exit (scripted runs)\n"
    "  --screenshot OUT.exr         with --frames: write the last frame as a linear\n"
    "                               float EXR, exactly what prt render writes for\n"
    "                               the same view (exposure is not applied)\n"
    "  --keys K1,K2,...             scripted keys, one a frame from the first: the\n"
    "                               names below (LEFT, RIGHT, UP, DOWN, N, B, 1, 2, 3,\n"
    "                               G, D, L, E, W, V, P, R, TAB, F1, Q, ESCAPE),\n"
    "                               shift+KEY, WAIT\n"
    "  --no-vsync                   start with vsync off (MAILBOX or IMMEDIATE)\n"
    "  --ui                         show the panel from the start in a --frames run\n"
    "                               (interactive runs always start with it shown)\n"
    "  --no-ui                      no panel at all (keys only)\n"
    "  --ui-script A1,A2,...        scripted clicks on the panel, from the first frame\n"
    "                               it is shown: click:LABEL, set:LABEL=VALUE (a\n"
    "                               slider), wait; LABEL as shown, any case; a click\n"
    "                               takes three frames\n"
    "  --ui-scale S                 panel size factor (default: the window's content\n"
    "                               scale, glfwGetWindowContentScale)\n"
    "  --window-png OUT.png         with --frames: write the last frame as the window\n"
    "                               shows it (panel, exposure, sRGB), 8-bit\n"
    "  --device N|NAME              Vulkan device index or name substring (or env PRT_DEVICE)\n"
    "\n"
    "controls:\n"
    "  left drag                    orbit the camera around the target\n"
    "  right drag, shift+left drag  rotate the object\n"
    "  scroll                       zoom\n"
    "  Left / Right                 rotate the environment about +Y (15 degrees a press)\n"
    "  Up / Down                    tilt the environment about +X (15 degrees a press)\n"
    "  N / B                        next / previous environment map\n"
    "  1 2 3 4                      policy: unshadowed, shadowed, interreflected,\n"
    "                               glossy-interreflected (if stored)\n"
    "  G                            glossy term on / off\n"
    "  D / Shift+D                  diffuse weight -/+ 0.1\n"
    "  L / Shift+L                  glossy weight -/+ 0.1\n"
    "  E / Shift+E                  exposure -/+ 0.5 EV (display only)\n"
    "  W                            SH window of the light: none, Hann, Lanczos\n"
    "  V                            vsync on / off\n"
    "  P                            save a screenshot (EXR) as prt-view-NNN.exr\n"
    "  R                            reset camera, object and environment rotation\n"
    "  Tab / F1                     show / hide the panel\n"
    "  Escape / Q                   quit\n";

static bool is_map_name(const char *name)
{
    return name[0] != '.' && (prt_has_suffix_nocase(name, ".hdr") || prt_has_suffix_nocase(name, ".exr") ||
                              prt_has_suffix_nocase(name, ".pfm"));
}

static int compare_names(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

/* Appends path, or the sorted maps of the directory path, to out (malloc'd
 * strings; *count of them). */
static bool expand_env(const char *path, char **out, int *count, prt_error *err)
{
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISDIR(st.st_mode)) {
        if (*count >= MAX_ENVS)
            return prt_fail(err, "--env: more than %d maps", MAX_ENVS);
        if (!(out[(*count)++] = strdup(path)))
            return prt_fail(err, "out of memory");
        return true; /* a missing file is reported by the loader, with its name */
    }
    DIR *dir = opendir(path);
    if (!dir)
        return prt_fail(err, "%s: cannot list the directory", path);
    int first = *count;
    struct dirent *e;
    bool ok = true;
    while (ok && (e = readdir(dir))) {
        if (!is_map_name(e->d_name))
            continue;
        size_t n = strlen(path) + strlen(e->d_name) + 2;
        char *full = malloc(n);
        if (!full || *count >= MAX_ENVS) {
            free(full);
            ok = prt_fail(err, *count >= MAX_ENVS ? "--env: more than %d maps" : "out of memory", MAX_ENVS);
            break;
        }
        snprintf(full, n, "%s/%s", path, e->d_name);
        out[(*count)++] = full;
    }
    closedir(dir);
    if (ok && *count == first)
        ok = prt_fail(err, "%s: no .hdr, .exr or .pfm maps in this directory", path);
    if (ok)
        qsort(out + first, (size_t)(*count - first), sizeof *out, compare_names);
    return ok;
}

int prt_cmd_view(int argc, char **argv)
{
    const char *env_args[MAX_ENV_ARGS];
    int env_arg_count = 0;
    const char *rot_env = NULL, *rot_obj = NULL, *policy_name = NULL;
    prt_viewer_params vp = {.width = 960, .height = 720, .fov = PRT_CAMERA_DEFAULT_FOV, .policy = -1};
    bool in_env = false; /* positionals after --env are more maps (but not X.prt) */
    prt_cli cli = prt_cli_begin("view", argc, argv, usage);
    while (prt_cli_next(&cli)) {
        const char *env = NULL;
        if (prt_cli_string(&cli, "--env", &env)) {
            if (env_arg_count < MAX_ENV_ARGS)
                env_args[env_arg_count++] = env;
            in_env = true;
            continue;
        }
        if (prt_cli_int(&cli, "--width", 1, 16384, &vp.width)) {
        } else if (prt_cli_int(&cli, "--height", 1, 16384, &vp.height)) {
        } else if (prt_cli_vec3(&cli, "--camera-pos", vp.pos)) {
            vp.have_pos = true;
        } else if (prt_cli_vec3(&cli, "--camera-target", vp.target)) {
            vp.have_target = true;
        } else if (prt_cli_double(&cli, "--fov", 0.01, 179, &vp.fov)) {
        } else if (prt_cli_string(&cli, "--rotate-env", &rot_env)) {
        } else if (prt_cli_string(&cli, "--rotate-object", &rot_obj)) {
        } else if (prt_cli_string(&cli, "--policy", &policy_name)) {
        } else if (prt_cli_int(&cli, "--frames", 1, 1 << 30, &vp.frames)) {
        } else if (prt_cli_string(&cli, "--screenshot", &vp.screenshot)) {
        } else if (prt_cli_string(&cli, "--keys", &vp.keys)) {
        } else if (prt_cli_flag(&cli, "--no-vsync")) {
            vp.no_vsync = true;
        } else if (prt_cli_flag(&cli, "--ui")) {
            vp.ui_shown = true;
        } else if (prt_cli_flag(&cli, "--no-ui")) {
            vp.no_ui = true;
        } else if (prt_cli_string(&cli, "--ui-script", &vp.ui_script)) {
        } else if (prt_cli_double(&cli, "--ui-scale", 0.25, 8, &vp.ui_scale)) {
        } else if (prt_cli_string(&cli, "--window-png", &vp.window_png)) {
        } else if (prt_cli_string(&cli, "--device", &vp.device)) {
        } else if (in_env && !prt_has_suffix_nocase(cli.argv[cli.index], ".prt") &&
                   prt_cli_positional_list(&cli, env_args, &env_arg_count, MAX_ENV_ARGS)) {
            continue;
        } else if (prt_cli_positional(&cli, &vp.prt_path)) {
        } else
            prt_cli_unknown(&cli);
        in_env = false;
    }
    if (cli.status >= 0)
        return cli.status;
    if (!vp.prt_path)
        return prt_cli_usage_error(&cli, "FILE.prt is required");
    if (env_arg_count == 0)
        return prt_cli_usage_error(&cli, "--env ENV is required");
    if (env_arg_count >= MAX_ENV_ARGS)
        return prt_cli_usage_error(&cli, "--env: at most %d arguments", MAX_ENV_ARGS - 1);
    if (vp.screenshot && !vp.frames)
        return prt_cli_usage_error(&cli, "--screenshot needs --frames N (it saves the last frame; press P "
                                         "for screenshots in an interactive run)");
    if (vp.no_ui && (vp.ui_shown || vp.ui_script || vp.ui_scale > 0))
        return prt_cli_usage_error(&cli, "--no-ui cannot go with --ui, --ui-script or --ui-scale");
    if (vp.window_png && !vp.frames)
        return prt_cli_usage_error(&cli, "--window-png needs --frames N (it saves the last frame)");
    if (vp.window_png && !prt_has_suffix_nocase(vp.window_png, ".png"))
        return prt_cli_usage_error(&cli, "--window-png: '%s' does not end in .png", vp.window_png);
    if (vp.ui_script) {
        static prt_ui_script script;
        prt_error serr;
        if (!prt_ui_script_parse(vp.ui_script, &script, &serr))
            return prt_cli_usage_error(&cli, "%s", serr.message);
        if (vp.frames && prt_ui_script_frames(&script) > vp.frames)
            return prt_cli_usage_error(&cli, "--ui-script takes at least %d frames but --frames is %d",
                                       prt_ui_script_frames(&script), vp.frames);
    }
    if (vp.keys) { /* usage errors before any window opens */
        static prt_key keys[PRT_VIEW_MAX_KEYS];
        static bool shifts[PRT_VIEW_MAX_KEYS];
        int n = 0;
        prt_error kerr;
        if (!prt_view_parse_keys(vp.keys, keys, shifts, PRT_VIEW_MAX_KEYS, &n, &kerr))
            return prt_cli_usage_error(&cli, "%s", kerr.message);
        if (vp.frames && n > vp.frames)
            return prt_cli_usage_error(&cli, "--keys has %d keys but --frames is %d (one key a frame)", n,
                                       vp.frames);
    }
    if (policy_name && (vp.policy = prt_policy_parse(policy_name)) < 0)
        return prt_cli_usage_error(&cli, "--policy: unknown policy '%s' (unshadowed, shadowed, interreflected, "
                                         "glossy-interreflected)",
                                   policy_name);
    prt_error err;
    prt_rot_identity(vp.env_rotation);
    prt_rot_identity(vp.object_rotation);
    if ((rot_env && !prt_rot_parse(rot_env, "--rotate-env", vp.env_rotation, &err)) ||
        (rot_obj && !prt_rot_parse(rot_obj, "--rotate-object", vp.object_rotation, &err)))
        return prt_cli_usage_error(&cli, "%s", err.message);

    char **envs = calloc(MAX_ENVS, sizeof *envs);
    int env_count = 0, status = 1;
    if (!envs) {
        prt_fail(&err, "out of memory");
        return prt_report(&err);
    }
    bool ok = true;
    for (int i = 0; i < env_arg_count && ok; i++)
        ok = expand_env(env_args[i], envs, &env_count, &err);
    if (ok) {
        vp.env_paths = (const char *const *)envs;
        vp.env_count = env_count;
        ok = prt_viewer_run(&vp, &err);
    }
    if (ok)
        status = 0;
    else
        prt_report(&err);
    for (int i = 0; i < env_count; i++)
        free(envs[i]);
    free(envs);
    return status;
}
