/* Image metrics (image/compare.h) on pairs with known answers:
 * a = k b gives relative RMSE |1 - k| exactly and PSNR 20 log10(peak / RMSE)
 * with RMSE = |1 - k| sqrt(sum b^2 / 3n); the coverage mask leaves pixels
 * with alpha <= 0.999 in either image out; a single spike is the maximum
 * error at its place; bad inputs are clear errors. */
#include "image/compare.h"
#include "test.h"

static prt_image ramp(int w, int h, int channels)
{
    prt_image img;
    prt_image_create(&img, w, h, channels, NULL);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            float *p = prt_image_pixel(&img, x, y);
            p[0] = 0.1f + 0.05f * x;
            p[1] = 0.2f + 0.03f * y;
            p[2] = 0.5f + 0.01f * (float)(x * y);
            if (channels > 3)
                p[3] = 1;
        }
    return img;
}

int main(void)
{
    prt_error err;
    prt_compare_result r;
    prt_image b = ramp(12, 8, 4), a = ramp(12, 8, 4);
    const double k = 0.9;
    double sbb = 0, peak = 0;
    for (long i = 0; i < 12 * 8; i++)
        for (int c = 0; c < 3; c++) {
            a.pixels[4 * i + c] = (float)(k * b.pixels[4 * i + c]);
            sbb += (double)b.pixels[4 * i + c] * b.pixels[4 * i + c];
            peak = fmax(peak, b.pixels[4 * i + c]);
        }
    CHECK(prt_image_compare(&a, &b, "a", "b", &r, &err), "compare: %s", err.message);
    /* float rounding of k b: relative 1e-7 of each value */
    CHECK_NEAR(r.rel_rmse, 1 - k, 1e-6, "relative RMSE of k b vs b");
    double rmse = (1 - k) * sqrt(sbb / (3.0 * 96));
    CHECK_NEAR(r.rmse, rmse, 1e-6 * rmse, "RMSE");
    CHECK_NEAR(r.psnr, 20 * log10(peak / rmse), 1e-4, "PSNR");
    CHECK_NEAR(r.peak, peak, 0, "peak = max of B");
    CHECK(r.compared == 96 && r.total == 96, "all pixels compared");

    /* Identical images: zero error, infinite PSNR. */
    CHECK(prt_image_compare(&b, &b, "b", "b", &r, &err), "self: %s", err.message);
    CHECK(r.rel_rmse == 0 && r.max_error == 0 && isinf(r.psnr), "self comparison");

    /* A spike in a covered pixel is the maximum; one in a half-covered pixel
     * (alpha 0.5 in A only) is ignored, as is a whole uncovered row in B. */
    prt_image c = ramp(12, 8, 4);
    prt_image_pixel(&c, 7, 3)[1] += 2.5f;
    prt_image_pixel(&c, 2, 5)[0] += 100.0f;
    prt_image_pixel(&c, 2, 5)[3] = 0.5f;
    prt_image d = ramp(12, 8, 4);
    for (int x = 0; x < 12; x++) {
        prt_image_pixel(&d, x, 0)[3] = 0;
        prt_image_pixel(&d, x, 0)[2] = -50;
    }
    CHECK(prt_image_compare(&c, &d, "c", "d", &r, &err), "masked: %s", err.message);
    CHECK(r.max_x == 7 && r.max_y == 3 && r.max_channel == 1, "max at (%d, %d, %d)", r.max_x,
          r.max_y, r.max_channel);
    CHECK_NEAR(r.max_error, 2.5, 1e-6, "max error");
    CHECK(r.compared == 96 - 12 - 1, "compared %ld pixels", r.compared);

    /* Missing alpha counts as covered. */
    prt_image rgb = ramp(12, 8, 3);
    CHECK(prt_image_compare(&rgb, &b, "rgb", "b", &r, &err) && r.compared == 96, "RGB input");

    /* Errors. */
    prt_image small = ramp(11, 8, 4);
    CHECK(!prt_image_compare(&small, &b, "small.exr", "b.exr", &r, &err) &&
              strstr(err.message, "small.exr: 11x8, but b.exr is 12x8"),
          "size mismatch message: %s", err.message);
    prt_image nan = ramp(12, 8, 4);
    prt_image_pixel(&nan, 4, 6)[2] = NAN;
    CHECK(!prt_image_compare(&b, &nan, "b.exr", "nan.exr", &r, &err) &&
              strstr(err.message, "nan.exr: pixel (4, 6) channel B is NaN"),
          "NaN message: %s", err.message);
    prt_image empty = ramp(12, 8, 4);
    for (long i = 0; i < 96; i++)
        empty.pixels[4 * i + 3] = 0;
    CHECK(!prt_image_compare(&empty, &b, "e", "b", &r, &err) && strstr(err.message, "no pixel"),
          "nothing covered: %s", err.message);

    /* Difference images: the worst pixel is white, uncovered ones grey. */
    prt_image fc, ab;
    CHECK(prt_image_diff_false_colour(&c, &d, 0, &fc, &err), "false colour: %s", err.message);
    float *w = prt_image_pixel(&fc, 7, 3), *g = prt_image_pixel(&fc, 4, 0);
    CHECK(w[0] == 1 && w[1] == 1 && w[2] == 1, "worst pixel white");
    CHECK(g[0] == 0.5f && g[1] == 0.5f && g[2] == 0.5f, "uncovered grey");
    CHECK(prt_image_pixel(&fc, 0, 1)[0] == 0, "equal pixel black");
    CHECK(prt_image_diff_abs(&c, &d, &ab, &err), "abs diff: %s", err.message);
    CHECK_NEAR(prt_image_pixel(&ab, 7, 3)[1], 2.5, 1e-6, "abs diff value");
    CHECK(prt_image_pixel(&ab, 2, 5)[3] == 0 && prt_image_pixel(&ab, 7, 3)[3] == 1, "abs mask");

    prt_image *all[] = {&a, &b, &c, &d, &rgb, &small, &nan, &empty, &fc, &ab};
    for (size_t i = 0; i < sizeof all / sizeof all[0]; i++)
        prt_image_free(all[i]);
    return prt_test_end("image_compare");
}
