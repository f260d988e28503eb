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

#include "app/app_util.h"
#include "app/bench/bench.h"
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
    "                        [--samples S] [--device N|NAME] [--quick] [--half]\n"
    "\n"
    "GPU milliseconds per frame (timestamp queries; medians of N frames, default 20),\n"
    "compute (relight) and raster separately, and the compute pass against its memory\n"
    "floor (transfer bytes read per frame / vkCmdCopyBuffer bandwidth, measured now).\n"
    "Without FILE.prt: bakes --model (default ../shared/assets/models/stanford-bunny/\n"
    "bunny.glb, relative to the working directory) at orders 3 and 5, diffuse and\n"
    "glossy (materials overridden: white dielectric, roughness 0.5), shadowed with\n"
    "S samples (default 64), and renders W x H = 512 x 512. --half: the bake's transfer\n"
    "rounded to float16, as `prt bake --half` stores it (the GPU then keeps float16).\n"
    "\n"
    "Beside the timestamps it prints this process's CPU time (all threads, lavapipe's\n"
    "included: the work done, whatever else shares the cores) and the best wall clock\n"
    "per pass; on lavapipe (Mesa 22.3) timestamps do not reliably bracket dispatches\n"
    "and copies, so the floor uses the copy's wall clock (minus an empty submit's).\n";

typedef struct bench_opts {
    int width, height, frames, order_step;
    bool half;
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

typedef struct timing {
    double gpu_ms, cpu_ms, wall_ms; /* timestamps; process CPU time; wall clock */
} timing;

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double min_of(const double *v, int n)
{
    double m = v[0];
    for (int i = 1; i < n; i++)
        m = v[i] < m ? v[i] : m;
    return m;
}

/* A buffer-to-buffer copy of `bytes` (median of runs): GPU timestamps, and
 * the fastest wall-clock submit-to-completion minus an empty submission's. */
static bool copy_time(prt_gpu *gpu, VkDeviceSize bytes, int runs, timing *out, prt_error *err)
{
    prt_gpu_buffer a = {0}, b = {0};
    VkQueryPool pool = VK_NULL_HANDLE;
    double t[64], w[64], e[64];
    bool ok = prt_gpu_buffer_create(gpu, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, PRT_GPU_DEVICE, &a, err) &&
              prt_gpu_buffer_create(gpu, bytes, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, PRT_GPU_DEVICE, &b, err);
    VkQueryPoolCreateInfo qci = {.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO,
                                 .queryType = VK_QUERY_TYPE_TIMESTAMP, .queryCount = 2};
    ok = ok && VK_CHECK(vkCreateQueryPool(gpu->device, &qci, NULL, &pool));
    /* Touch both buffers first: untouched pages of a CPU device all map the
     * one zero page, and copying from it would measure the cache. */
    VkCommandBuffer fill;
    if (ok && (ok = prt_gpu_cmd_begin(gpu, &fill, err))) {
        vkCmdFillBuffer(fill, a.buffer, 0, VK_WHOLE_SIZE, 0x3f800000u);
        vkCmdFillBuffer(fill, b.buffer, 0, VK_WHOLE_SIZE, 0);
        ok = prt_gpu_cmd_submit_wait(gpu, fill, err);
    }
    if (runs > 64)
        runs = 64;
    for (int k = 0; ok && k < 2 * runs; k++) {
        bool empty = k % 2;
        VkCommandBuffer cmd;
        if (!(ok = prt_gpu_cmd_begin(gpu, &cmd, err)))
            break;
        vkCmdResetQueryPool(cmd, pool, 0, 2);
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, pool, 0);
        VkBufferCopy region = {0, 0, bytes};
        if (!empty)
            vkCmdCopyBuffer(cmd, a.buffer, b.buffer, 1, &region);
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, pool, 1);
        uint64_t ts[2];
        double t0 = prt_now_seconds();
        ok = prt_gpu_cmd_submit_wait(gpu, cmd, err) &&
             VK_CHECK(vkGetQueryPoolResults(gpu->device, pool, 0, 2, sizeof ts, ts, sizeof ts[0],
                                            VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
        double dt = 1e3 * (prt_now_seconds() - t0);
        if (empty)
            e[k / 2] = dt;
        else {
            w[k / 2] = dt;
            t[k / 2] = (double)(ts[1] - ts[0]) * gpu->props.limits.timestampPeriod * 1e-6;
        }
    }
    if (ok) {
        out->gpu_ms = prt_median(t, runs);
        out->wall_ms = min_of(w, runs) - min_of(e, runs);
        out->cpu_ms = 0;
    }
    if (pool)
        vkDestroyQueryPool(gpu->device, pool, NULL);
    prt_gpu_buffer_destroy(gpu, &a);
    prt_gpu_buffer_destroy(gpu, &b);
    return ok;
}

/* Submits one pass of a frame and measures it. */
static bool run_pass(prt_gpu *gpu, prt_renderer *r, prt_offscreen *off, prt_render_view *view, unsigned pass,
                     timing *t, prt_error *err)
{
    view->passes = pass;
    VkCommandBuffer cmd;
    double c0 = prt_cpu_seconds(), t0 = prt_now_seconds();
    bool ok = prt_gpu_cmd_begin(gpu, &cmd, err) && prt_renderer_record(r, cmd, &off->target, view, err) &&
              prt_gpu_cmd_submit_wait(gpu, cmd, err);
    t->wall_ms = 1e3 * (prt_now_seconds() - t0);
    t->cpu_ms = 1e3 * (prt_cpu_seconds() - c0);
    double comp, rast;
    ok = ok && prt_renderer_timings(r, &comp, &rast, err);
    t->gpu_ms = pass == PRT_RENDER_RELIGHT ? comp : rast;
    return ok;
}

static void summarize(const timing *t, int n, timing *out)
{
    double g[256], c[256], w[256];
    for (int i = 0; i < n; i++)
        g[i] = t[i].gpu_ms, c[i] = t[i].cpu_ms, w[i] = t[i].wall_ms;
    qsort(w, (size_t)n, sizeof w[0], cmp_double);
    out->gpu_ms = prt_median(g, n);
    out->cpu_ms = prt_median(c, n);
    out->wall_ms = w[0];
}

static bool bench_file(prt_gpu *gpu, const prt_file *file, const char *label, const bench_opts *o, prt_error *err)
{
    const prt_transfer *t = prt_most_complete_transfer(file);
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
    timing comp[256], rast[256], cs, rs, copy = {0};
    int frames = o->frames > 256 ? 256 : o->frames;
    if (ok) {
        prt_render_view_default(&r, o->width, o->height, &view);
        view.env_coeffs = coeffs;
        double axis[3] = {0, 1, 0};
        for (int k = -3; ok && k < frames; k++) { /* 3 warm-up frames */
            /* A turning environment: the CPU rotation is part of every frame. */
            prt_rot_axis_angle(axis, 5.0 * k, view.env_rotation);
            timing a, b;
            ok = run_pass(gpu, &r, &off, &view, PRT_RENDER_RELIGHT, &a, err) &&
                 run_pass(gpu, &r, &off, &view, PRT_RENDER_RASTER, &b, err);
            if (k >= 0)
                comp[k] = a, rast[k] = b;
        }
    }
    if (ok)
        ok = copy_time(gpu, r.transfer_bytes, 9, &copy, err);
    if (ok) {
        summarize(comp, frames, &cs);
        summarize(rast, frames, &rs);
        double mb = (double)r.transfer_bytes / 1e6;
        /* A copy reads and writes its bytes: bandwidth = 2 bytes / time. The
         * relight pass only needs to read its bytes once: floor = bytes / bw. */
        double bw = 2.0 * mb / copy.wall_ms; /* MB per ms = GB/s */
        double floor_ms = mb / bw;
        printf("%s, order %d %s, %u vertices, %u glossy, %.1f MB transfer read per frame\n", label, t->order,
               prt_policy_name(t->policy), r.vertex_count, r.glossy_count, mb);
        printf("  compute: timestamps %7.2f ms, CPU %7.2f ms, best wall %7.2f ms | floor %.2f ms "
               "(copy %.1f GB/s by wall clock; timestamps say %.3f ms) -> best wall / floor %.1f\n",
               cs.gpu_ms, cs.cpu_ms, cs.wall_ms, floor_ms, bw, copy.gpu_ms, cs.wall_ms / floor_ms);
        printf("  raster:  timestamps %7.2f ms, CPU %7.2f ms, best wall %7.2f ms\n", rs.gpu_ms, rs.cpu_ms,
               rs.wall_ms);
        printf("  frame:   timestamps %7.2f ms (%.1f fps), best wall %7.2f ms (%.1f fps), CPU %.2f ms\n",
               cs.gpu_ms + rs.gpu_ms, 1e3 / (cs.gpu_ms + rs.gpu_ms), cs.wall_ms + rs.wall_ms,
               1e3 / (cs.wall_ms + rs.wall_ms), cs.cpu_ms + rs.cpu_ms);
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
        } else if (prt_cli_flag(&cli, "--half")) {
            o.half = true;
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
                    if (o.half) { /* as a --half file reads back: the GPU keeps float16 */
                        prt_transfer_round_half(f.transfers);
                        f.stored_half = 1;
                    }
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

bool prt_bench_frame_times(prt_gpu *gpu, const prt_file *file, prt_policy policy, int width, int height, int frames,
                           double *relight_ms, double *frame_ms, prt_error *err)
{
    prt_renderer r = {0};
    prt_offscreen off = {0};
    prt_image env = {0};
    prt_render_params rp = {.policy = policy, .timestamps = true};
    gradient_env(&env);
    const prt_transfer *t = prt_file_find(file, policy);
    double coeffs[3 * PRT_GPU_MAX_COEFFS];
    bool ok = t && env.pixels && prt_renderer_create(&r, gpu, file, &rp, err) &&
              prt_renderer_set_env_map(&r, &env, err) &&
              prt_offscreen_create(&r, (uint32_t)width, (uint32_t)height, &off, err);
    timing comp[256], rast[256], cs, rs;
    if (frames > 256)
        frames = 256;
    if (ok) {
        prt_sh_project_latlong(&env, t->order, coeffs);
        prt_render_view view;
        prt_render_view_default(&r, width, height, &view);
        view.env_coeffs = coeffs;
        double axis[3] = {0, 1, 0};
        for (int k = -2; ok && k < frames; k++) {
            prt_rot_axis_angle(axis, 5.0 * k, view.env_rotation);
            timing a, b;
            ok = run_pass(gpu, &r, &off, &view, PRT_RENDER_RELIGHT, &a, err) &&
                 run_pass(gpu, &r, &off, &view, PRT_RENDER_RASTER, &b, err);
            if (k >= 0)
                comp[k] = a, rast[k] = b;
        }
    }
    if (ok) {
        summarize(comp, frames, &cs);
        summarize(rast, frames, &rs);
        *relight_ms = cs.wall_ms;
        *frame_ms = cs.wall_ms + rs.wall_ms;
    }
    prt_offscreen_destroy(&r, &off);
    prt_renderer_destroy(&r);
    prt_image_free(&env);
    return ok;
}
