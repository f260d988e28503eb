/* Compressed against uncompressed renders of the same bake: the image error
 * that clustered PCA adds. Relative RMSE over the pixels the object covers
 * in both, sqrt(sum (a - b)^2 / sum b^2) over RGB, a = compressed, b =
 * uncompressed, 128 x 128:
 *   - default scene (data/ only: the glossy knot over a Lambertian plate),
 *     order 3, shadowed, K 64 P 8: <= 5e-3, the target for the
 *     error compression may add (0.5%);
 *   - the teapot made glossy (shared asset), order 5, shadowed, K 64 P 8:
 *     <= 5e-3, the same target;
 *   - the default scene with one cluster per glossy vertex (K = V, P = 0:
 *     every matrix is its cluster's mean, exactly): <= 1e-5, float
 *     rounding only (the two-stage relight's outputs are within 1e-5 of the
 *     magnitudes they sum, gpu_relight_cpca, and pixels are sums of them
 *     with positive factors);
 * and, compressed jointly (prt compress --joint: one item per vertex for the
 * diffuse vector and the glossy matrix, float16 weights, written to a file
 * and read back, so the 'JCPC' section is what the renderer gets):
 *   - the teapot made glossy, order 5, K 64 P 24: <= 5e-3, the same target
 *     (P 16, the default, gives 5.2e-3 here: this 64-sample bake's noise
 *     is in the diffuse vectors; on the 256-sample bunny of the 50x
 *     case P 16 gives 1.7e-3 / 3.5e-3, README);
 *   - the default scene, order 3, K 64 P 16 (glossy and Lambertian vertices:
 *     explicit glossy slots): <= 5e-3;
 *   - the default scene with one cluster per vertex (K = V, 2-byte ids,
 *     P = 0): <= 1e-5, float rounding only as above;
 * and the compressed image must differ from the uncompressed one at all in
 * the first two (K < V is lossy on these bakes), so a renderer that ignored
 * the compressed data could not pass. */
#include "bake/bake.h"
#include "compress/compress.h"
#include "core/rotation.h"
#include "gpu/gpu_test.h"
#include "image/envmap.h"

#define SIZE 128

typedef struct cpca_case {
    const char *name, *model, *env;
    int order, samples, glossy;
    uint32_t clusters;   /* 0: one per glossy vertex */
    int pca;
    double limit;
    int joint;           /* prt compress --joint, through the file */
} cpca_case;

static const cpca_case cases[] = {
    {"default_order3", "data/default.glb", "data/sky.exr", 3, 64, 0, 64, 8, 5e-3, 0},
    {"teapot_glossy_order5", "models/newell-teapot/teapot.glb", "env/debevec/grace_latlong.hdr", 5, 64, 1, 64, 8,
     5e-3, 0},
    {"default_exact", "data/default.glb", "data/sky.exr", 3, 64, 0, 0, 0, 1e-5, 0},
    {"teapot_glossy_order5_joint", "models/newell-teapot/teapot.glb", "env/debevec/grace_latlong.hdr", 5, 64, 1, 64,
     24, 5e-3, 1},
    {"default_order3_joint", "data/default.glb", "data/sky.exr", 3, 64, 0, 64, 16, 5e-3, 1},
    {"default_joint_exact", "data/default.glb", "data/sky.exr", 3, 64, 0, 0, 0, 1e-5, 1},
};

static bool render(prt_gpu *gpu, const prt_file *f, const prt_image *env, int order, prt_image *img, prt_error *err)
{
    prt_renderer r;
    prt_offscreen off = {0};
    double coeffs[3 * PRT_GPU_MAX_COEFFS];
    prt_sh_project_latlong(env, order, coeffs);
    prt_render_params rp = {.policy = PRT_POLICY_SHADOWED};
    bool ok = prt_renderer_create(&r, gpu, f, &rp, err);
    if (!ok)
        return false;
    ok = prt_renderer_set_env_map(&r, env, err) && prt_offscreen_create(&r, SIZE, SIZE, &off, err);
    if (ok) {
        prt_render_view view;
        prt_render_view_default(&r, SIZE, SIZE, &view);
        view.env_coeffs = coeffs;
        prt_rot_parse("0,1,0,30", "env", view.env_rotation, err);
        ok = prt_offscreen_render(&r, &off, &view, img, err);
    }
    prt_offscreen_destroy(&r, &off);
    prt_renderer_destroy(&r);
    return ok;
}

static void run_case(prt_gpu *gpu, const cpca_case *c)
{
    const char *model = prt_test_case_file(c->model), *env_path = prt_test_case_file(c->env);
    prt_error err;
    prt_file f = {0};
    prt_image env = {0}, plain = {0}, packed = {0};
    bool ok = prt_scene_load_gltf(model, &f.scene, &err) && prt_envmap_load(env_path, &env, &err);
    CHECK(ok, "%s: %s", c->name, err.message);
    if (!ok)
        return;
    for (uint32_t m = 0; c->glossy && m < f.scene.material_count; m++) {
        prt_material *mat = &f.scene.materials[m];
        mat->metallic = 0;
        mat->roughness = 0.4f;
        mat->specular = 1;
        prt_material_derive(mat);
    }
    prt_bake_params bp = {.policies = PRT_BAKE_POLICY_BIT(PRT_POLICY_SHADOWED), .order = c->order,
                          .samples = c->samples, .seed = 7};
    f.transfer_count = 1;
    f.transfers = calloc(1, sizeof *f.transfers);
    ok = prt_bake(&f.scene, &bp, f.transfers, NULL, &err) && render(gpu, &f, &env, c->order, &plain, &err);
    CHECK(ok, "%s: bake / render: %s", c->name, err.message);
    prt_transfer *t = &f.transfers[0];
    CHECK(!ok || t->glossy_count > 0, "%s: the bake has glossy vertices", c->name);
    prt_compress_params cp = {.clusters = c->clusters ? c->clusters : c->joint ? t->vertex_count : t->glossy_count,
                              .pca = c->pca};
    if (c->joint)
        prt_compress_joint_params(&f.scene, t, &cp);
    prt_compress_stats st;
    ok = ok && prt_compress_transfer(t, &cp, &st, &err);
    CHECK(ok, "%s: compress: %s", c->name, err.message);
    CHECK(!ok || t->cpca_joint == (c->joint != 0), "%s: joint form as asked", c->name);
    if (ok && c->joint) { /* what the file holds is what gets rendered */
        const char *path = prt_test_tmp(c->name);
        prt_file g;
        ok = prt_file_write(path, &f, NULL, &err) && prt_file_read(path, &g, &err);
        CHECK(ok, "%s: write / read: %s", c->name, err.message);
        if (ok) {
            CHECK(g.transfers[0].cpca_joint && !g.transfers[0].glossy, "%s: read back joint, glossy compressed",
                  c->name);
            printf("%s: diffuse error %.3g, %.1f B/vertex in the file (dense %.1f)\n", c->name,
                   g.transfers[0].diffuse_cpca->rel_error,
                   (double)prt_file_transfer_bytes(&g.transfers[0], 4) / t->vertex_count,
                   4.0 * t->channels * t->order * t->order * (1 + (double)t->order * t->order * t->glossy_count /
                                                                      t->vertex_count));
            prt_file_free(&f);
            f = g;
            t = &f.transfers[0];
        }
    }
    if (ok) {
        /* The renderer must use the compressed form: drop the dense one. */
        free(t->glossy);
        t->glossy = NULL;
        ok = render(gpu, &f, &env, c->order, &packed, &err);
        CHECK(ok, "%s: compressed render: %s", c->name, err.message);
    }
    if (ok) {
        double num = 0, den = 0;
        long covered = 0, n = (long)SIZE * SIZE;
        for (long p = 0; p < n; p++) {
            const float *a = packed.pixels + 4 * p, *b = plain.pixels + 4 * p;
            if (a[3] != 1.0f || b[3] != 1.0f)
                continue;
            covered++;
            for (int k = 0; k < 3; k++) {
                num += ((double)a[k] - b[k]) * ((double)a[k] - b[k]);
                den += (double)b[k] * b[k];
            }
        }
        double rrmse = den > 0 ? sqrt(num / den) : INFINITY;
        printf("%s: %u glossy vertices, K %u, P %u, transfer error %.3g (worst vertex %.3g), %.2f s: image relative "
               "RMSE %.3g over %ld pixels (limit %.3g)\n",
               c->name, t->glossy_count, t->glossy_cpca->clusters, t->glossy_cpca->pca, t->glossy_cpca->rel_error,
               t->glossy_cpca->worst_error, st.seconds, rrmse, covered, c->limit);
        CHECK(covered > n / 20, "%s: the object is in view (%ld pixels)", c->name, covered);
        CHECK(rrmse <= c->limit, "%s: relative RMSE %.3g > %.3g", c->name, rrmse, c->limit);
        if (c->clusters)
            CHECK(rrmse > 0, "%s: lossy compression left the image unchanged: is the compressed data used?", c->name);
    }
    prt_image_free(&plain);
    prt_image_free(&packed);
    prt_image_free(&env);
    prt_file_free(&f);
}

int main(int argc, char **argv)
{
    const cpca_case *c = NULL;
    for (size_t i = 0; argc == 2 && i < sizeof cases / sizeof cases[0]; i++)
        if (strcmp(cases[i].name, argv[1]) == 0)
            c = &cases[i];
    if (!c) {
        fprintf(stderr, "usage: test_render_cpca CASE\n");
        return 1;
    }
    prt_test_case_file(c->model); /* assets before the first check */
    prt_test_case_file(c->env);
    prt_gpu gpu;
    prt_test_gpu_open(&gpu);
    run_case(&gpu, c);
    prt_test_gpu_close(&gpu);
    return prt_test_end("test_render_cpca");
}
