/* prt bench render: GPU time per frame from timestamp queries, split into
 * the relight compute pass and the raster pass (background + mesh), with the
 * compute pass set against its memory floor: the bytes of transfer data it
 * must read per frame over the copy bandwidth vkCmdCopyBuffer reaches on a
 * buffer of the same size in the same run.
 *
 * Without FILE.prt it bakes the Stanford bunny in-process (shadowed, few
 * samples: speed does not depend on the bake's accuracy) at orders 3 and 5,
 * once as is (diffuse) and once with every material made glossy (white
 * dielectric, roughness 0.5: Phong s = 7.5), and renders 512 x 512 frames. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/bench.h"
#include "app/cli.h"
#include "bake/bake.h"
#include "core/rotation.h"
#include "core/timer.h"
#include "image/envmap.h"
#include "prtfile/prtfile.h"
#include "render/renderer.h"
#include "sh/sh.h"

static const char usage[] =
    "usage: prt bench render [FILE.prt] [--model GLTF] [--width W] [--height H] [--frames N]\n"
    "                        [--samples S] [--device N|NAME] [--quick]\n"
    "\n"
    "GPU milliseconds per frame (timestamp queries; medians of N frames, default 20),\n"
    "compute (relight) and raster separately, and the compute pass against its memory\n"
    "floor (transfer bytes read per frame / vkCmdCopyBuffer bandwidth, measured now).\n"
    "Without FILE.prt: bakes --model (default ../shared/assets/models/stanford-bunny/\n"
    "bunny.glb, relative to the working directory) at orders 3 and 5, diffuse and\n"
    "glossy (materials overridden: white dielectric, roughness 0.5), shadowed with\n"
    "S samples (default 64), and renders W x H = 512 x 512.\n";

typedef struct bench_opts {
    int width, height, frames, order_step;
    const char *device;
} bench_opts;

static void gradient_env(prt_image *env)
{
    prt_error err;
    if (!prt_image_create(env, 256, 128, 3, &err))
        return;
    for (int j = 0; j < 128; j++)
        for (int i = 0; i < 256; i++) {
            double d[3];
            prt_latlong_to_dir((i + 0.5) / 256, (j + 0.5) / 128, d);
            float *p = prt_image_pixel(env, i, j);
            p[0] = (float)(0.8 + 0.5 * d[1] + 0.3 * d[0]);
            p[1] = (float)(0.8 + 0.4 * d[1]);
            p[2] = (float)(0.9 + 0.3 * d[1] - 0.2 * d[2]);
        }
}

/* Median GPU milliseconds of a buffer-to-buffer copy of `bytes`. */
static bool copy_time(prt_gpu *gpu, VkDeviceSize bytes, int runs, double *ms, prt_error *err)
{
    prt_gpu_buffer a = {0}, b = {0};
    VkQueryPool pool = VK_NULL_HANDLE;
    double t[64];
    bool ok = prt_gpu_buffer_create(gpu, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, PRT_GPU_DEVICE, &a, err) &&
              prt_gpu_buffer_create(gpu, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, PRT_GPU_DEVICE, &b, err);
    VkQueryPoolCreateInfo qci = {.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO,
                                 .queryType = VK_QUERY_TYPE_TIMESTAMP, .queryCount = 2};
    ok = ok && VK_CHECK(vkCreateQueryPool(gpu->device, &qci, NULL, &pool));
    if (runs > 64)
        runs = 64;
    for (int k = 0; ok && k < runs; k++) {
        VkCommandBuffer cmd;
        if (!(ok = prt_gpu_cmd_begin(gpu, &cmd, err)))
            break;
        vkCmdResetQueryPool(cmd, pool, 0, 2);
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, pool, 0);
        VkBufferCopy region = {0, 0, bytes};
        vkCmdCopyBuffer(cmd, a.buffer, b.buffer, 1, &region);
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, pool, 1);
        uint64_t ts[2];
        ok = prt_gpu_cmd_submit_wait(gpu, cmd, err) &&
             VK_CHECK(vkGetQueryPoolResults(gpu->device, pool, 0, 2, sizeof ts, ts, sizeof ts[0],
                                            VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
        t[k] = (double)(ts[1] - ts[0]) * gpu->props.limits.timestampPeriod * 1e-6;
    }
    if (ok)
        *ms = prt_median(t, runs);
    if (pool)
        vkDestroyQueryPool(gpu->device, pool, NULL);
    prt_gpu_buffer_destroy(gpu, &a);
    prt_gpu_buffer_destroy(gpu, &b);
    return ok;
}

static bool bench_file(prt_gpu *gpu, const prt_file *file, const char *label, const bench_opts *o, prt_error *err)
{
    const prt_policy prefer[] = {PRT_POLICY_INTERREFLECTED, PRT_POLICY_SHADOWED, PRT_POLICY_UNSHADOWED};
    const prt_transfer *t = NULL;
    for (int i = 0; i < 3 && !t; i++)
        t = prt_file_find(file, prefer[i]);
    if (!t)
        return prt_fail(err, "%s: holds no transfer", label);
    prt_renderer r = {0};
    prt_offscreen off = {0};
    prt_image env = {0};
    prt_render_params rp = {.policy = t->policy, .timestamps = true};
    gradient_env(&env);
    double coeffs[3 * PRT_GPU_MAX_COEFFS];
    bool ok = env.pixels && prt_renderer_create(&r, gpu, file, &rp, err) && prt_renderer_set_env_map(&r, &env, err) &&
              prt_offscreen_create(&r, (uint32_t)o->width, (uint32_t)o->height, &off, err);
    if (ok)
        prt_sh_project_latlong(&env, t->order, coeffs);
    prt_render_view view;
    double comp[256], rast[256], wall[256];
    int frames = o->frames > 256 ? 256 : o->frames;
    if (ok) {
        prt_render_view_default(&r, o->width, o->height, &view);
        view.env_coeffs = coeffs;
        double axis[3] = {0, 1, 0};
        for (int k = -3; ok && k < frames; k++) { /* 3 warm-up frames */
            /* A turning environment: the CPU rotation is part of every frame. */
            prt_rot_axis_angle(axis, 5.0 * k, view.env_rotation);
            VkCommandBuffer cmd;
            double t0 = prt_now_seconds();
            ok = prt_gpu_cmd_begin(gpu, &cmd, err) && prt_renderer_record(&r, cmd, &off.target, &view, err) &&
                 prt_gpu_cmd_submit_wait(gpu, cmd, err);
            double t1 = prt_now_seconds();
            if (ok && k >= 0) {
                ok = prt_renderer_timings(&r, &comp[k], &rast[k], err);
                wall[k] = 1e3 * (t1 - t0);
            }
        }
    }
    double copy_ms = 0;
    if (ok)
        ok = copy_time(gpu, r.transfer_bytes, 9, &copy_ms, err);
    if (ok) {
        double c = prt_median(comp, frames), ra = prt_median(rast, frames), w = prt_median(wall, frames);
        double mb = (double)r.transfer_bytes / 1e6;
        /* A copy reads and writes its bytes: bandwidth = 2 bytes / time. The
         * relight pass only needs to read its bytes once: floor = bytes / bw. */
        double bw = 2.0 * mb / copy_ms; /* MB per ms = GB/s */
        double floor_ms = mb / bw;
        printf("%-24s order %d %-7s %6u verts %6u glossy | compute %7.2f ms  raster %7.2f ms  frame %7.2f ms "
               "(%5.1f fps; wall %6.2f ms) | transfer %7.1f MB, copy %.1f GB/s, floor %6.2f ms, compute/floor %.2f\n",
               label, t->order, prt_policy_name(t->policy), r.vertex_count, r.glossy_count, c, ra, c + ra,
               1e3 / (c + ra), w, mb, bw, floor_ms, c / floor_ms);
    }
    prt_offscreen_destroy(&r, &off);
    prt_renderer_destroy(&r);
    prt_image_free(&env);
    return ok;
}

/* Every material a white dielectric: specular 1 (glossy, roughness 0.5:
 * Phong s = 7.5) or specular 0 (pure Lambertian, no glossy transfer). */
static void set_materials(prt_scene *s, bool glossy)
{
    for (uint32_t m = 0; m < s->material_count; m++) {
        prt_material *mat = &s->materials[m];
        for (int c = 0; c < 3; c++)
            mat->base_color[c] = 0.8f;
        mat->metallic = 0;
        mat->roughness = 0.5f;
        mat->specular = glossy ? 1.0f : 0.0f;
        prt_material_derive(mat);
    }
}

int prt_bench_render(int argc, char **argv)
{
    const char *path = NULL, *model = "../shared/assets/models/stanford-bunny/bunny.glb";
    bench_opts o = {.width = 512, .height = 512, .frames = 20, .order_step = 2};
    int samples = 64;
    prt_cli cli = prt_cli_begin("bench render", argc, argv, usage);
    while (prt_cli_next(&cli)) {
        if (prt_cli_int(&cli, "--width", 1, 8192, &o.width)) {
        } else if (prt_cli_int(&cli, "--height", 1, 8192, &o.height)) {
        } else if (prt_cli_int(&cli, "--frames", 1, 256, &o.frames)) {
        } else if (prt_cli_int(&cli, "--samples", 1, 1 << 16, &samples)) {
        } else if (prt_cli_string(&cli, "--model", &model)) {
        } else if (prt_cli_string(&cli, "--device", &o.device)) {
        } else if (prt_cli_flag(&cli, "--quick")) {
            o.order_step = 99; /* order 3 only */
        } else if (prt_cli_positional(&cli, &path)) {
        } else
            prt_cli_unknown(&cli);
    }
    if (cli.status >= 0)
        return cli.status;
    prt_error err;
    prt_gpu gpu;
    prt_gpu_params gp = {.device = o.device};
    if (!prt_gpu_create(&gpu, &gp, &err))
        return prt_report(&err);
    printf("device: %s, %d x %d, median of %d frames\n", gpu.props.deviceName, o.width, o.height, o.frames);
    bool ok = true;
    if (path) {
        prt_file f;
        ok = prt_file_read(path, &f, &err) && bench_file(&gpu, &f, path, &o, &err);
        prt_file_free(&f);
    } else {
        prt_scene scene;
        ok = prt_scene_load_gltf(model, &scene, &err);
        for (int glossy = 0; ok && glossy < 2; glossy++) {
            set_materials(&scene, glossy);
            for (int order = 3; ok && order <= 5; order += o.order_step) {
                prt_bake_params bp = {.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED), .order = order,
                                      .samples = samples, .seed = 1};
                prt_file f = {0};
                f.transfer_count = 1;
                f.transfers = calloc(1, sizeof *f.transfers);
                prt_bake_stats st;
                double t0 = prt_now_seconds();
                ok = f.transfers && prt_bake(&scene, &bp, f.transfers, &st, &err);
                if (ok) {
                    fprintf(stderr, "(baked order %d %s in %.1f s)\n", order, glossy ? "glossy" : "diffuse",
                            prt_now_seconds() - t0);
                    f.scene = scene; /* borrowed: not freed with f */
                    ok = bench_file(&gpu, &f, glossy ? "bunny glossy" : "bunny diffuse", &o, &err);
                }
                if (f.transfers)
                    prt_transfer_free(f.transfers);
                free(f.transfers);
            }
        }
        prt_scene_free(&scene);
    }
    prt_gpu_destroy(&gpu);
    if (!ok)
        return prt_report(&err);
    return 0;
}
