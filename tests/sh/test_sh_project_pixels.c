/* Projection hard cases: every single-pixel map (pole rows, the seam column,
 * odd sizes) gives exactly L Y_i(pixel centre) dw; degenerate sizes (1 x 1,
 * 3 x 1, 1 x 5) and texels at float's maximum stay finite and exact. */
#include "image/envmap.h"
#include "image/image.h"
#include "sh/sh.h"
#include "test.h"

/* Metric: |coefficient - L Y_i(c) dw| relative to L max|Y| dw; 1e-12 covers
 * the map-frame rotation's roundoff at order 16. */
static void check_pixel(int width, int height, int i, int j, float value, int order)
{
    prt_image img;
    prt_error err;
    if (!prt_image_create(&img, width, height, 3, &err)) {
        CHECK(false, "%s", err.message);
        return;
    }
    float *p = prt_image_pixel(&img, i, j);
    p[0] = value;
    p[1] = value * 0.5f;
    p[2] = 0;
    double c[3 * PRT_SH_MAX_COEFFS], d[3], y[PRT_SH_MAX_COEFFS];
    prt_sh_project_latlong(&img, order, c);
    prt_image_free(&img);
    prt_latlong_to_dir((i + 0.5) / width, (j + 0.5) / height, d);
    prt_sh_eval_d(order, d, y);
    double dw = prt_latlong_pixel_solid_angle(j, width, height);
    double scale = (double)value * dw * sqrt((2 * order - 1) / (4 * M_PI));
    double worst = 0;
    for (int k = 0; k < order * order; k++) {
        CHECK(isfinite(c[3 * k]) && isfinite(c[3 * k + 1]) && c[3 * k + 2] == 0, "%dx%d pixel (%d, %d): %g",
              width, height, i, j, c[3 * k]);
        worst = fmax(worst, fabs(c[3 * k] - value * y[k] * dw));
        worst = fmax(worst, fabs(c[3 * k + 1] - 0.5 * value * y[k] * dw));
    }
    CHECK(worst <= 1e-12 * scale, "%dx%d pixel (%d, %d) order %d: off by %.3g of %.3g", width, height, i, j,
          order, worst, scale);
}

int main(void)
{
    /* Every pixel of a 16 x 8 map and of a 15 x 7 one (no centre row, odd
     * column count), at order 10 and 16. */
    for (int s = 0; s < 2; s++) {
        int w = s ? 15 : 16, h = s ? 7 : 8;
        for (int j = 0; j < h; j++)
            for (int i = 0; i < w; i++) {
                check_pixel(w, h, i, j, 1.0f, 10);
                check_pixel(w, h, i, j, 1.0f, 16);
            }
    }
    /* Pole rows and the seam (u = 0 and 1, direction -X) of a 2048-wide map,
     * several column chunks (the height only sets the rows' solid angles). */
    const int cols[] = {0, 1, 127, 128, 1023, 1024, 2047};
    for (unsigned k = 0; k < sizeof cols / sizeof cols[0]; k++) {
        check_pixel(2048, 16, cols[k], 0, 1.0f, 10);
        check_pixel(2048, 16, cols[k], 15, 1.0f, 10);
    }
    /* Degenerate sizes and the largest float (sums are in double). */
    check_pixel(1, 1, 0, 0, 3.0e38f, 10);
    check_pixel(3, 1, 2, 0, 1.0f, 16);
    check_pixel(1, 5, 0, 2, 1.0f, 16);
    check_pixel(1, 5, 0, 0, 3.4e38f, 4);
    return prt_test_end("test_sh_project_pixels");
}
