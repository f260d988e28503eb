/* prt bench compress: clustered-PCA compression against the uncompressed
 * transfer of the same bake, in one run: transfer bytes, the image error it
 * adds (relative RMSE over the object's pixels against the uncompressed
 * render, two environment maps), the relight and whole-frame wall-clock
 * times side by side, and the compression's time and the process's peak
 * memory beside the bake's. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/bench/bench.h"
#include "app/cli.h"
#include "bake/bake.h"
#include "bake/bake_fit.h"
#include "compress/compress.h"
#include "core/rotation.h"
#include "core/timer.h"
#include "image/envmap.h"
#include "render/renderer.h"
#include "sh/sh.h"

static const char usage[] =
    "usage: prt bench compress [--model GLTF[,GLTF...]] [--orders N[,N...]] [--clusters K[,K...]]\n"
    "                          [--pca P[,P...]]\n"
    "                          [--policy P] [--samples S] [--subdivide L] [--env A,B] [--frames N]\n"
    "                          [--glossy] [--diffuse [--diffuse-error E] | --joint] [--save OUT.prt]\n"
    "                          [--save-dense DENSE.prt] [--fit least-squares|vertex] [--device N|NAME]\n"
    "\n"
    "For each model and order: bakes (shadowed by default; S = 256 samples and the\n"
    "least-squares fit, prt bake's defaults; --fit vertex bakes the vertices alone,\n"
    "about a quarter of the rays: c/bake is against the bake this run made),\n"
    "compresses the glossy matrices (K = 64, P = 8 by default; lists sweep every\n"
    "K x P: speed against error to pick from), and prints side by side:\n"
    "transfer bytes, the transfer's relative Frobenius error, the image error\n"
    "compression adds (relative RMSE over the object's pixels, compressed against\n"
    "uncompressed render, 256 x 256, under each of two maps), the relight and frame\n"
    "wall-clock times at 512 x 512 (best of N frames, default 10), bake and\n"
    "compression wall-clock and CPU seconds (all threads) and their ratio, and the\n"
    "process's peak resident memory after each. Defaults: ../shared/assets/models/\n"
    "newell-teapot/teapot.glb and data/default.glb, orders 3 and 5, maps data/sky.exr\n"
    "and ../shared/assets/env/debevec/grace_latlong.hdr (paths relative to the working\n"
    "directory). --glossy makes every material a white dielectric of roughness 0.4;\n"
    "--diffuse compresses the diffuse vectors too (same K and P; with --diffuse-error E\n"
    "the smallest P at K meeting relative error E instead); --joint fits each vertex's\n"
    "diffuse vector and glossy matrix as one item (prt compress --joint; P 16 unless\n"
    "--pca); --save writes the last row's compressed file (scene and transfer) to OUT.prt,\n"
    "--save-dense the bake's uncompressed one (both for `prt bench render FILE`).\n";

static bool render_image(prt_gpu *gpu, const prt_file *f, prt_policy policy, const prt_image *env, int order,
                         prt_image *img, prt_error *err)
{
    prt_renderer r;
    prt_offscreen off = {0};
    double coeffs[3 * PRT_GPU_MAX_COEFFS];
    prt_sh_project_latlong(env, order, coeffs);
    prt_render_params rp = {.policy = policy};
    if (!prt_renderer_create(&r, gpu, f, &rp, err))
        return false;
    bool ok = prt_renderer_set_env_map(&r, env, err) && prt_offscreen_create(&r, 256, 256, &off, err);
    if (ok) {
        prt_render_view view;
        prt_render_view_default(&r, 256, 256, &view);
        view.env_coeffs = coeffs;
        ok = prt_offscreen_render(&r, &off, &view, img, err);
    }
    prt_offscreen_destroy(&r, &off);
    prt_renderer_destroy(&r);
    return ok;
}

static double relative_rmse(const prt_image *a, const prt_image *b)
{
    double num = 0, den = 0;
    for (long p = 0; p < (long)a->width * a->height; p++) {
        const float *x = a->pixels + 4 * p, *y = b->pixels + 4 * p;
        if (x[3] != 1.0f || y[3] != 1.0f)
            continue;
        for (int k = 0; k < 3; k++) {
            num += ((double)x[k] - y[k]) * ((double)x[k] - y[k]);
            den += (double)y[k] * y[k];
        }
    }
    return den > 0 ? sqrt(num / den) : NAN;
}

/* What the file stores per transfer, float32 values (prtfile.h): the
 * compressed form's ids, weights and bases (and glossy slots unless every
 * vertex is glossy) against the dense arrays and slots. */
static uint64_t dense_bytes(const prt_transfer *t)
{
    prt_transfer dense = {.order = t->order, .channels = t->channels, .vertex_count = t->vertex_count,
                          .glossy_count = t->glossy_count, .glossy_slot = t->glossy_slot};
    return prt_file_transfer_bytes(&dense, 4);
}

static uint64_t packed_bytes(const prt_transfer *t)
{
    return prt_file_transfer_bytes(t, 4);
}

#define MAX_SWEEP 8

typedef struct bench_opts {
    uint32_t clusters[MAX_SWEEP];
    int pca[MAX_SWEEP], n_clusters, n_pca, samples, subdivide, frames, fit;
    prt_policy policy;
    bool glossy, diffuse;
    double diffuse_error;
    bool joint;
    const char *save, *save_dense; /* --save: the last row's compressed file; --save-dense: the bake's */
    prt_image env[2];
    const char *env_name[2];
} bench_opts;

static bool bench_one(prt_gpu *gpu, const char *model, int order, const bench_opts *o, prt_error *err)
{
    prt_file f = {0};
    if (!prt_scene_load_gltf(model, &f.scene, err) || !prt_scene_subdivide(&f.scene, o->subdivide, err)) {
        prt_file_free(&f);
        return false;
    }
    for (uint32_t m = 0; o->glossy && m < f.scene.material_count; m++) {
        prt_material *mat = &f.scene.materials[m];
        for (int c = 0; c < 3; c++)
            mat->base_color[c] = 0.8f;
        mat->metallic = 0;
        mat->roughness = 0.4f;
        mat->specular = 1;
        prt_material_derive(mat);
    }
    prt_bake_params bp = {.policies = PRT_BAKE_POLICY_BIT(o->policy), .order = order, .samples = o->samples,
                          .seed = 1, .bounces = o->policy == PRT_POLICY_INTERREFLECTED ? 2 : 0};
    f.transfer_count = 1;
    f.transfers = calloc(1, sizeof *f.transfers);
    prt_bake_stats bs;
    prt_bake_fit_params fp = {.fit = o->fit};
    double t0 = prt_now_seconds(), c0 = prt_cpu_seconds();
    bool ok = f.transfers && prt_bake_fitted(&f.scene, &bp, &fp, f.transfers, &bs, NULL, err);
    double bake_s = prt_now_seconds() - t0, bake_cpu = prt_cpu_seconds() - c0, bake_mib = prt_peak_mib();
    prt_transfer *t = f.transfers;
    if (ok && !t->glossy_count) {
        prt_file_free(&f);
        return prt_fail(err, "%s: no glossy vertices to compress (try --glossy)", model);
    }
    if (ok && o->save_dense)
        ok = prt_file_write(o->save_dense, &f, NULL, err);
    prt_image dense[2] = {{0}}, packed[2] = {{0}};
    double dense_relight = 0, dense_frame = 0, packed_relight = 0, packed_frame = 0;
    for (int e = 0; ok && e < 2; e++)
        ok = render_image(gpu, &f, o->policy, &o->env[e], order, &dense[e], err);
    ok = ok && prt_bench_frame_times(gpu, &f, o->policy, 512, 512, o->frames, &dense_relight, &dense_frame, err);
    /* One row per (K, P); the dense arrays stay for the next fit (the
     * renderer takes the compressed form when there is one). */
    for (int ki = 0; ok && ki < o->n_clusters; ki++)
        for (int pi = 0; ok && pi < o->n_pca; pi++) {
            prt_compress_params cp = {.clusters = o->clusters[ki], .pca = o->pca[pi], .diffuse = o->diffuse,
                                      .diffuse_target_error = o->diffuse_error};
            if (o->joint) {
                prt_compress_joint_params(&f.scene, t, &cp);
                /* One fit (the last row): the dense glossy matrices, whose
                 * images are made, need not stay beside the joint items. */
                cp.release_dense = ki == o->n_clusters - 1 && pi == o->n_pca - 1;
            }
            prt_compress_stats cs;
            double cc0 = prt_cpu_seconds();
            ok = prt_compress_transfer(t, &cp, &cs, err);
            double compress_cpu = prt_cpu_seconds() - cc0;
            double compress_mib = prt_peak_mib();
            for (int e = 0; ok && e < 2; e++) {
                prt_image_free(&packed[e]);
                ok = render_image(gpu, &f, o->policy, &o->env[e], order, &packed[e], err);
            }
            ok = ok &&
                 prt_bench_frame_times(gpu, &f, o->policy, 512, 512, o->frames, &packed_relight, &packed_frame, err);
            if (!ok)
                break;
            const prt_cpca *c = t->glossy_cpca;
            const char *slash = strrchr(model, '/');
            printf("%-14s %d %7u %7u  %8.2f %7.2f %6.1fx  K %3u P %2u %7.4f  %7.4f%% %7.4f%%  %8.2f %7.2f %5.1fx  "
                   "%8.2f %7.2f %5.1fx  %7.2f %7.2f %7.2f %7.2f %5.2fx  %6.0f %6.0f\n",
                   slash ? slash + 1 : model, order, f.scene.vertex_count, t->glossy_count, dense_bytes(t) / 1e6,
                   packed_bytes(t) / 1e6, (double)dense_bytes(t) / packed_bytes(t), c->clusters, c->pca,
                   c->rel_error, 100 * relative_rmse(&packed[0], &dense[0]), 100 * relative_rmse(&packed[1], &dense[1]),
                   dense_relight, packed_relight, dense_relight / packed_relight, dense_frame, packed_frame,
                   dense_frame / packed_frame, bake_s, cs.seconds, bake_cpu, compress_cpu, compress_cpu / bake_cpu,
                   bake_mib, compress_mib);
            if (t->cpca_joint)
                printf("%-14s   joint items (diffuse weight %g, float16 weights, %u-byte ids): diffuse T err %.4f, "
                       "%.1f B/vertex of %.1f dense\n",
                       "", t->cpca_joint_weight, c->clusters <= 256 ? 1u : c->clusters <= 65536 ? 2u : 4u,
                       t->diffuse_cpca->rel_error, (double)packed_bytes(t) / t->vertex_count,
                       (double)dense_bytes(t) / t->vertex_count);
            else if (t->diffuse_cpca)
                printf("%-14s   diffuse compressed too: K %u P %u, T err %.4f (%.0f B/vertex of %.0f dense)\n", "",
                       t->diffuse_cpca->clusters, t->diffuse_cpca->pca, t->diffuse_cpca->rel_error,
                       (double)prt_cpca_bytes(t->diffuse_cpca, 4) / t->vertex_count,
                       4.0 * t->channels * t->order * t->order);
            fflush(stdout);
        }
    if (ok && o->save)
        ok = prt_file_write(o->save, &f, NULL, err);
    for (int e = 0; e < 2; e++) {
        prt_image_free(&dense[e]);
        prt_image_free(&packed[e]);
    }
    prt_file_free(&f);
    return ok;
}

int prt_bench_compress(int argc, char **argv)
{
    const char *models = "../shared/assets/models/newell-teapot/teapot.glb,data/default.glb", *orders = "3,5";
    const char *envs = "data/sky.exr,../shared/assets/env/debevec/grace_latlong.hdr", *policy = "shadowed";
    const char *device = NULL;
    const char *clusters = "64", *pcas = NULL;
    const char *fit = "least-squares";
    bench_opts o = {.samples = PRT_BAKE_DEFAULT_SAMPLES, .frames = 10};
    prt_cli cli = prt_cli_begin("bench compress", argc, argv, usage);
    while (prt_cli_next(&cli)) {
        if (prt_cli_string(&cli, "--model", &models)) {
        } else if (prt_cli_string(&cli, "--orders", &orders)) {
        } else if (prt_cli_string(&cli, "--clusters", &clusters)) {
        } else if (prt_cli_string(&cli, "--pca", &pcas)) {
        } else if (prt_cli_string(&cli, "--policy", &policy)) {
        } else if (prt_cli_int(&cli, "--samples", 1, 1 << 16, &o.samples)) {
        } else if (prt_cli_int(&cli, "--subdivide", 0, 4, &o.subdivide)) {
        } else if (prt_cli_int(&cli, "--frames", 1, 256, &o.frames)) {
        } else if (prt_cli_string(&cli, "--fit", &fit)) {
        } else if (prt_cli_string(&cli, "--env", &envs)) {
        } else if (prt_cli_string(&cli, "--device", &device)) {
        } else if (prt_cli_flag(&cli, "--glossy")) {
            o.glossy = true;
        } else if (prt_cli_flag(&cli, "--diffuse")) {
            o.diffuse = true;
        } else if (prt_cli_double(&cli, "--diffuse-error", 1e-9, 1, &o.diffuse_error)) {
        } else if (prt_cli_flag(&cli, "--joint")) {
            o.joint = true;
        } else if (prt_cli_string(&cli, "--save", &o.save)) {
        } else if (prt_cli_string(&cli, "--save-dense", &o.save_dense)) {
        } else
            prt_cli_unknown(&cli);
    }
    if (cli.status >= 0)
        return cli.status;
    int pol = prt_policy_parse(policy);
    if (pol < 0)
        return prt_cli_usage_error(&cli, "--policy: unknown policy '%s'", policy);
    o.policy = (prt_policy)pol;
    o.fit = prt_fit_parse(fit);
    if (o.fit < 0)
        return prt_cli_usage_error(&cli, "--fit: unknown fit '%s' (vertex, least-squares)", fit);
    char lb[256];
    snprintf(lb, sizeof lb, "%s", clusters);
    char *sv = NULL;
    for (char *k = strtok_r(lb, ",", &sv); k && o.n_clusters < MAX_SWEEP; k = strtok_r(NULL, ",", &sv))
        if (atoi(k) >= 1)
            o.clusters[o.n_clusters++] = (uint32_t)atoi(k);
    if (!pcas)
        pcas = o.joint ? "16" : "8";
    snprintf(lb, sizeof lb, "%s", pcas);
    for (char *k = strtok_r(lb, ",", &sv); k && o.n_pca < MAX_SWEEP; k = strtok_r(NULL, ",", &sv))
        if (atoi(k) >= 0 && atoi(k) <= PRT_CPCA_MAX_PCA)
            o.pca[o.n_pca++] = atoi(k);
    if (!o.n_clusters || !o.n_pca)
        return prt_cli_usage_error(&cli, "--clusters / --pca: comma lists of K >= 1 and P in 0..%d",
                                   PRT_CPCA_MAX_PCA);
    char envbuf[2048];
    snprintf(envbuf, sizeof envbuf, "%s", envs);
    char *comma = strchr(envbuf, ',');
    if (!comma)
        return prt_cli_usage_error(&cli, "--env: two maps, A,B");
    *comma = 0;
    o.env_name[0] = envbuf;
    o.env_name[1] = comma + 1;
    prt_error err;
    for (int e = 0; e < 2; e++)
        if (!prt_envmap_load(o.env_name[e], &o.env[e], &err))
            return prt_report(&err);
    prt_gpu gpu;
    prt_gpu_params gp = {.device = device};
    if (!prt_gpu_create(&gpu, &gp, &err))
        return prt_report(&err);
    printf("device: %s; %s, %d samples, %s fit (c/bake: compression CPU s / this bake's); image error under %s and %s (256 x 256); times: best wall clock of %d "
           "frames at 512 x 512\n",
           gpu.props.deviceName, policy, o.samples, prt_fit_name(o.fit), o.env_name[0], o.env_name[1], o.frames);
    printf("%-14s %s %7s %7s  %8s %7s %7s  %-8s %7s  %8s %8s  %8s %7s %6s  %8s %7s %6s  %7s %7s %7s %7s %6s  %6s "
           "%6s\n",
           "model", "N", "verts", "glossy", "MB dense", "MB cpca", "ratio", "K, P", "T err", "img err1", "img err2",
           "relight", "cpca", "ms", "frame", "cpca", "ms", "bake s", "cpca s", "bake c", "cpca c", "c/bake",
           "MiB bk", "MiB cp");
    bool ok = true;
    char mbuf[4096];
    snprintf(mbuf, sizeof mbuf, "%s", models);
    char *save = NULL;
    for (char *m = strtok_r(mbuf, ",", &save); ok && m; m = strtok_r(NULL, ",", &save)) {
        char obuf[256];
        snprintf(obuf, sizeof obuf, "%s", orders);
        char *save2 = NULL;
        for (char *n = strtok_r(obuf, ",", &save2); ok && n; n = strtok_r(NULL, ",", &save2))
            ok = bench_one(&gpu, m, atoi(n), &o, &err);
    }
    for (int e = 0; e < 2; e++)
        prt_image_free(&o.env[e]);
    prt_gpu_destroy(&gpu);
    return ok ? 0 : prt_report(&err);
}
