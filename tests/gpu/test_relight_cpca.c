/* The two-stage relight of compressed transfer (relight.comp over the
 * clusters' basis, then relight_combine.comp per item) against a CPU
 * evaluation of the same reconstruction: diffuse sum_k x~_ck L_ck and glossy
 * c_j = sum_k M~_cjk L_ck, x~ = mean + sum_p w_p b_p summed in double.
 * Orders 3 and 5, one and three channels, float16, bindings small enough
 * that both stages split into many chunks, and joint fits (one cluster id
 * and weights per vertex for both arrays, float16 weights): with every
 * vertex glossy, slot v for vertex v, both arrays in one dispatch per
 * cluster; with every other vertex glossy, one per array.
 *
 * Metric: |gpu - cpu| <= 1e-5 * S per output, S the sum of the magnitudes
 * the two float stages add up: sum_k |b_0k L_k| + sum_p |w_p| sum_k |b_pk L_k|
 * (each stage a float dot product, relative error a few N^2 u = 6e-8 N^2
 * <= 1.5e-6 at N^2 = 25 of the magnitudes summed; 1e-5 as in test_relight).
 * A wrong cluster, weight, stride or chunk offset gives errors of order S. */
#include "gpu/gpu_test.h"

#include "compress/compress.h"

/* sum_k x~_k L_k and its magnitude S for item i's row (offset `row` values
 * into the item) of compressed array c, light colour plane col. */
static void reconstructed_dot(const prt_cpca *c, uint32_t i, size_t row, int nc, const double *light, int col,
                              double *sum, double *mag)
{
    const float *b = c->basis + (size_t)c->cluster[i] * (c->pca + 1) * c->dim;
    const float *w = c->weights + (size_t)i * c->pca;
    *sum = *mag = 0;
    for (uint32_t q = 0; q <= c->pca; q++) {
        double wq = q ? w[q - 1] : 1.0, s = 0, m = 0;
        for (int k = 0; k < nc; k++) {
            double term = (double)b[(size_t)q * c->dim + row + k] * light[3 * k + col];
            s += term;
            m += fabs(term);
        }
        *sum += wq * s;
        *mag += fabs(wq) * m;
    }
}

typedef struct relight_config {
    int order, channels;
    uint64_t limit;        /* max_binding_bytes, 0 for the device's */
    bool half;             /* float16 file */
    bool joint, all_glossy;
} relight_config;

static void check_config(prt_gpu *gpu, relight_config cfg)
{
    prt_error err;
    prt_file f;
    const int order = cfg.order, channels = cfg.channels;
    const uint64_t limit = cfg.limit;
    const bool half = cfg.half;
    prt_test_sphere_params sp = {.order = order, .channels = channels, .nlat = 9, .nlon = 14,
                                 .glossy = cfg.all_glossy ? PRT_TEST_GLOSSY_RANDOM_ALL : PRT_TEST_GLOSSY_RANDOM,
                                 .rho_d = 0.5f, .k_s = 0.5f,
                                 .phong_s = 10, .random_diffuse = true};
    prt_test_sphere(&f, &sp);
    prt_transfer *t = &f.transfers[0];
    if (half) {
        prt_transfer_round_half(t);
        f.stored_half = 1;
    }
    char what[128];
    snprintf(what, sizeof what, "order %d, %d channel(s), binding limit %llu%s%s%s", order, channels,
             (unsigned long long)limit, half ? ", float16" : "", cfg.joint ? ", joint" : "",
             cfg.all_glossy ? ", all glossy" : "");
    prt_compress_params cp = {.clusters = 5, .pca = 3, .diffuse = true, .half = half, .threads = 2,
                              .joint = cfg.joint, .joint_weight = 4};
    if (!prt_compress_transfer(t, &cp, NULL, &err)) {
        CHECK(false, "%s: compress: %s", what, err.message);
        prt_test_file_free(&f);
        return;
    }
    prt_renderer r;
    prt_render_params rp = {.policy = PRT_POLICY_UNSHADOWED, .max_binding_bytes = limit};
    if (!prt_renderer_create(&r, gpu, &f, &rp, &err)) {
        CHECK(false, "%s: create: %s", what, err.message);
        prt_test_file_free(&f);
        return;
    }
    /* One dispatch per (chunk, cluster) holding items, per array; a joint
     * fit over slots v = vertices v runs both arrays in the same ones. */
    const uint32_t K = t->glossy_cpca->clusters;
    if (cfg.joint && cfg.all_glossy && !limit)
        CHECK(r.combine_chunk_count >= 1 && r.combine_chunk_count <= K,
              "%s: %u second-stage dispatches, expected one per cluster (%u) for both arrays", what,
              r.combine_chunk_count, K);
    else
        CHECK(r.combine_chunk_count >= 2, "%s: %u second-stage dispatches (one per array at least)", what,
              r.combine_chunk_count);
    if (limit)
        CHECK(r.combine_chunk_count > 2 && r.glossy_chunk_count > 1, "%s: expected several chunks, got %u glossy, "
              "%u second stage", what, r.glossy_chunk_count, r.combine_chunk_count);
    int nc = order * order;
    double light[3 * PRT_SH_MAX_COEFFS];
    uint32_t state = 7u + (uint32_t)order;
    for (int i = 0; i < 3 * nc; i++)
        light[i] = prt_test_randf(&state);
    prt_render_view view;
    prt_render_view_default(&r, 16, 16, &view);
    view.env_coeffs = light;
    prt_offscreen off;
    prt_image img = {0};
    bool ok = prt_offscreen_create(&r, 16, 16, &off, &err) && prt_offscreen_render(&r, &off, &view, &img, &err);
    CHECK(ok, "%s: render: %s", what, err.message);
    float *dif = malloc(16 * (size_t)t->vertex_count);
    float *glo = malloc(12 * (size_t)nc * (t->glossy_count + 1));
    CHECK(prt_renderer_read_relight(&r, dif, glo, &err), "%s: read back: %s", what, err.message);
    double worst = 0, gworst = 0;
    const prt_cpca *dc = t->diffuse_cpca, *gc = t->glossy_cpca;
    for (uint32_t v = 0; ok && v < t->vertex_count; v++)
        for (int c = 0; c < 3; c++) {
            double sum, mag;
            reconstructed_dot(dc, v, (size_t)(channels == 1 ? 0 : c) * nc, nc, light, c, &sum, &mag);
            double e = fabs(dif[4 * v + c] - sum) / mag;
            worst = e > worst ? e : worst;
        }
    for (uint32_t g = 0; ok && g < t->glossy_count; g++)
        for (int j = 0; j < nc; j++)
            for (int c = 0; c < 3; c++) {
                double sum, mag;
                reconstructed_dot(gc, g, ((size_t)(channels == 1 ? 0 : c) * nc + j) * nc, nc, light, c, &sum, &mag);
                double e = fabs(glo[((size_t)g * nc + j) * 3 + c] - sum) / mag;
                gworst = e > gworst ? e : gworst;
            }
    CHECK(worst <= 1e-5, "%s: diffuse relative error %.3g > 1e-5", what, worst);
    CHECK(gworst <= 1e-5, "%s: glossy relative error %.3g > 1e-5", what, gworst);
    printf("%s: %u vertices, %u glossy; K %u P %u; chunks %u + %u first stage, %u second: max relative error "
           "diffuse %.2g, glossy %.2g\n",
           what, t->vertex_count, t->glossy_count, gc->clusters, gc->pca, r.diffuse_chunk_count, r.glossy_chunk_count,
           r.combine_chunk_count, worst, gworst);
    free(dif);
    free(glo);
    prt_image_free(&img);
    prt_offscreen_destroy(&r, &off);
    prt_renderer_destroy(&r);
    prt_test_file_free(&f);
}

int main(void)
{
    prt_gpu gpu;
    prt_test_gpu_open(&gpu);
    printf("device: %s\n", gpu.props.deviceName);
    check_config(&gpu, (relight_config){.order = 3, .channels = 1});
    check_config(&gpu, (relight_config){.order = 3, .channels = 3, .half = true});
    check_config(&gpu, (relight_config){.order = 5, .channels = 3});
    check_config(&gpu, (relight_config){.order = 5, .channels = 1, .half = true});
    /* 1 KiB bindings: the records (16 B each, 1 KiB = 64 items) and the
     * glossy basis items (order 3, one channel: 432 B each) split into
     * chunks, the last ones partial. */
    check_config(&gpu, (relight_config){.order = 3, .channels = 1, .limit = 1024});
    check_config(&gpu, (relight_config){.order = 5, .channels = 1, .joint = true, .all_glossy = true});
    check_config(&gpu, (relight_config){.order = 5, .channels = 3, .joint = true, .all_glossy = true});
    check_config(&gpu, (relight_config){.order = 3, .channels = 1, .joint = true, .all_glossy = true,
                                        .limit = 1024});
    check_config(&gpu, (relight_config){.order = 3, .channels = 1, .joint = true});
    prt_test_gpu_close(&gpu);
    return prt_test_end("test_relight_cpca");
}
