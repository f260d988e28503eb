/* The relight compute shader's per-vertex output equals a CPU evaluation of
 * the same formulas: diffuse sum_i T_ci L_ci and glossy c_j = sum_k M_cjk L_ck,
 * orders 2 to 6, one and three transfer channels, with the transfer split
 * into many storage-binding chunks by an artificially small limit, and
 * float16 files (kept as packed halves on the GPU: the values are those
 * halves, so the same bound holds).
 *
 * Metric: |gpu - cpu| <= 1e-5 * sum_k |T_k L_k| per output (the error scale of
 * a float dot product: relative to the magnitudes summed, so cancellation
 * does not make the bound meaningless); random T, M, L in [-1, 1]. */
#include "gpu/gpu_test.h"

/* What a float16 file holds when read: every value a half. */
static void make_half(prt_file *f)
{
    prt_transfer_round_half(&f->transfers[0]);
    f->stored_half = 1;
}

static void check_config(prt_gpu *gpu, int order, int channels, uint64_t limit, bool half)
{
    prt_error err;
    prt_file f;
    prt_test_sphere_params sp = {.order = order, .channels = channels, .nlat = 9, .nlon = 14,
                                 .glossy = PRT_TEST_GLOSSY_RANDOM, .rho_d = 0.5f, .k_s = 0.5f,
                                 .phong_s = 10, .random_diffuse = true};
    prt_test_sphere(&f, &sp);
    if (half)
        make_half(&f);
    const prt_transfer *t = &f.transfers[0];
    prt_renderer r;
    prt_render_params rp = {.policy = PRT_POLICY_UNSHADOWED, .max_binding_bytes = limit};
    char what[128];
    snprintf(what, sizeof what, "order %d, %d channel(s), binding limit %llu%s", order, channels,
             (unsigned long long)limit, half ? ", float16" : "");
    if (!prt_renderer_create(&r, gpu, &f, &rp, &err)) {
        CHECK(false, "%s: create: %s", what, err.message);
        prt_test_file_free(&f);
        return;
    }
    int nc8 = (order * order + 7) / 8 * 8, nc4 = (order * order + 3) / 4 * 4;
    uint64_t expect = (uint64_t)(half ? 2 * nc8 : 4 * nc4) * channels *
                      ((uint64_t)t->vertex_count + (uint64_t)t->glossy_count * order * order);
    CHECK(r.half == half && (limit || r.transfer_bytes == expect), "%s: %llu transfer bytes on the GPU, expected %llu",
          what, (unsigned long long)r.transfer_bytes, (unsigned long long)expect);
    if (limit)
        CHECK((limit > 8192 || r.diffuse_chunk_count > 1) && r.glossy_chunk_count > 1,
              "%s: expected several chunks, got %u diffuse, %u glossy", what, r.diffuse_chunk_count,
              r.glossy_chunk_count);
    int nc = order * order;
    double light[3 * PRT_SH_MAX_COEFFS];
    uint32_t state = 99u + (uint32_t)order;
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
    double worst = 0;
    for (uint32_t v = 0; ok && v < t->vertex_count; v++)
        for (int c = 0; c < 3; c++) {
            int tc = channels == 1 ? 0 : c;
            double sum = 0, mag = 0;
            for (int k = 0; k < nc; k++) {
                double term = (double)t->diffuse[((size_t)v * channels + tc) * nc + k] * light[3 * k + c];
                sum += term;
                mag += fabs(term);
            }
            double e = fabs(dif[4 * v + c] - sum) / mag;
            worst = e > worst ? e : worst;
        }
    CHECK(worst <= 1e-5, "%s: diffuse relative error %.3g > 1e-5", what, worst);
    double gworst = 0;
    for (uint32_t g = 0; ok && g < t->glossy_count; g++)
        for (int j = 0; j < nc; j++)
            for (int c = 0; c < 3; c++) {
                int tc = channels == 1 ? 0 : c;
                const float *row = t->glossy + (((size_t)g * channels + tc) * nc + j) * nc;
                double sum = 0, mag = 0;
                for (int k = 0; k < nc; k++) {
                    sum += (double)row[k] * light[3 * k + c];
                    mag += fabs((double)row[k] * light[3 * k + c]);
                }
                double e = fabs(glo[((size_t)g * nc + j) * 3 + c] - sum) / mag;
                gworst = e > gworst ? e : gworst;
            }
    CHECK(gworst <= 1e-5, "%s: glossy relative error %.3g > 1e-5", what, gworst);
    printf("%s: %u vertices (%u chunks), %u glossy (%u chunks): max relative error diffuse %.2g, glossy %.2g\n",
           what, t->vertex_count, r.diffuse_chunk_count, t->glossy_count, r.glossy_chunk_count, worst, gworst);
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
    for (int order = 2; order <= 6; order++)
        for (int ch = 1; ch <= 3; ch += 2)
            for (int half = 0; half < 2; half++)
                check_config(&gpu, order, ch, 0, half);
    /* Small bindings: a few KiB, so both transfers split into many chunks
     * (the last one partial) and misplaced offsets or strides would show. */
    check_config(&gpu, 3, 1, 4096, false);
    check_config(&gpu, 5, 3, 64 * 1024, false);
    check_config(&gpu, 5, 3, 64 * 1024, true);
    /* A limit below one vertex's data is an error, not a truncation. */
    {
        prt_error err;
        prt_file f;
        prt_test_sphere_params sp = {.order = 4, .channels = 1, .nlat = 4, .nlon = 6,
                                     .glossy = PRT_TEST_GLOSSY_RANDOM, .k_s = 1};
        prt_test_sphere(&f, &sp);
        prt_renderer r;
        prt_render_params rp = {.max_binding_bytes = 512};
        CHECK(!prt_renderer_create(&r, &gpu, &f, &rp, &err), "a 1 KiB glossy matrix cannot fit in 512 bytes");
        CHECK(err.code == PRT_ERROR_LIMIT && strstr(err.message, "storage binding limit") != NULL,
              "code %d, message: %s", (int)err.code, err.message);
        prt_test_file_free(&f);
    }
    prt_test_gpu_close(&gpu);
    return prt_test_end("test_relight");
}
