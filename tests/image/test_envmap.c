/* Lat-long mapping and environment-map checks (CONVENTIONS.md "Environment maps"). */
#include "image/envmap.h"
#include "image/image.h"
#include "test.h"

int main(void)
{
    /* Orientation: u = 0.5 is +X, u = 0.75 is +Z, the top row is +Y. */
    double d[3];
    prt_latlong_to_dir(0.5, 0.5, d);
    CHECK_NEAR(d[0], 1, 1e-12, "u=0.5 is +X");
    prt_latlong_to_dir(0.75, 0.5, d);
    CHECK_NEAR(d[2], 1, 1e-12, "u=0.75 is +Z");
    prt_latlong_to_dir(0.3, 0.0, d);
    CHECK_NEAR(d[1], 1, 1e-12, "v=0 is +Y");

    /* Round trip direction -> (u, v) -> direction. */
    for (int k = 0; k < 1000; k++) {
        double u0 = (k * 0.618034) - (int)(k * 0.618034), v0 = (k + 0.5) / 1000.0;
        double u, v, e[3];
        prt_latlong_to_dir(u0, v0, e);
        prt_dir_to_latlong(e, &u, &v);
        CHECK_NEAR(u, u0, 1e-12, "u round trip");
        CHECK_NEAR(v, v0, 1e-12, "v round trip");
    }

    /* Exact per-pixel solid angles sum to 4 pi at any size, 2:1 or not. */
    int sizes[][2] = {{2, 1}, {7, 3}, {512, 256}, {1024, 512}};
    for (int s = 0; s < 4; s++) {
        double total = 0;
        for (int j = 0; j < sizes[s][1]; j++)
            total += sizes[s][0] * prt_latlong_pixel_solid_angle(j, sizes[s][0], sizes[s][1]);
        CHECK_NEAR(total, 4 * M_PI, 1e-12, "solid angles sum to 4 pi");
    }

    /* NaN texels are an error naming the file; negative texels are clamped. */
    prt_error err;
    prt_image img;
    prt_set_quiet(true);
    CHECK(prt_image_create(&img, 8, 4, 3, &err), "create");
    img.pixels[5] = NAN;
    const char *nan_path = prt_test_tmp("nan_env.exr");
    CHECK(prt_image_write(nan_path, &img, &err), "write: %s", err.message);
    prt_image_free(&img);
    CHECK(!prt_envmap_load(nan_path, &img, &err), "NaN map must be rejected");
    CHECK(strstr(err.message, "nan_env.exr") && strstr(err.message, "NaN"), "message: %s", err.message);

    CHECK(prt_image_create(&img, 8, 4, 3, &err), "create");
    img.pixels[0] = -1;
    img.pixels[1] = 2;
    const char *neg_path = prt_test_tmp("neg_env.exr");
    CHECK(prt_image_write(neg_path, &img, &err), "write: %s", err.message);
    prt_image_free(&img);
    CHECK(prt_envmap_load(neg_path, &img, &err), "negative texels load: %s", err.message);
    CHECK(img.pixels[0] == 0 && img.pixels[1] == 2, "negative clamped to 0, others kept");
    prt_image_free(&img);

    /* Regression (fuzz_image, out of memory): a 60-byte .hdr whose header
     * claims 5555555 x 2 pixels must be refused before anything is allocated
     * for it, not decoded into hundreds of megabytes. */
    const char *huge = prt_test_tmp("huge_header.hdr");
    FILE *hf = fopen(huge, "wb");
    CHECK(hf != NULL, "create %s", huge);
    if (hf) {
        fputs("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 5555555\n", hf);
        fwrite("\x80\x81\x80\x80\x80\x80\x80\x80", 1, 8, hf);
        fclose(hf);
    }
    CHECK(!prt_envmap_load(huge, &img, &err), "huge header claim rejected");
    CHECK(strstr(err.message, "huge_header.hdr") && strstr(err.message, "5555555x2"), "message: %s", err.message);

    CHECK(!prt_envmap_load(prt_test_tmp("does_not_exist.hdr"), &img, &err), "missing file");
    CHECK(strstr(err.message, "does_not_exist.hdr") != NULL, "message: %s", err.message);
    return prt_test_end("test_envmap");
}
