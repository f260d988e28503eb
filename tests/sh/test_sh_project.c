/* Projection of lat-long maps: the fast separable sum equals the per-pixel
 * definition; a constant map; a round trip of a band-limited function. */
#include "core/rotation.h"
#include "image/envmap.h"
#include "image/image.h"
#include "sh/sh.h"
#include "sh_util.h"
#include "test.h"

/* The definition of sh.h, one basis evaluation per pixel centre. */
static void project_naive(const prt_image *img, int order, double *coeffs)
{
    const int n = order * order;
    for (int i = 0; i < 3 * n; i++)
        coeffs[i] = 0;
    for (int j = 0; j < img->height; j++) {
        double dw = prt_latlong_pixel_solid_angle(j, img->width, img->height);
        for (int i = 0; i < img->width; i++) {
            double d[3], y[PRT_SH_MAX_COEFFS];
            prt_latlong_to_dir((i + 0.5) / img->width, (j + 0.5) / img->height, d);
            prt_sh_eval_d(order, d, y);
            const float *p = prt_image_pixel(img, i, j);
            for (int k = 0; k < n; k++)
                for (int c = 0; c < 3; c++)
                    coeffs[3 * k + c] += p[c] * y[k] * dw;
        }
    }
}

/* Paints an order-8 RGB expansion c into img. q = 0: the value at each pixel
 * centre; q > 0: the pixel's average over its solid angle by q x q
 * Gauss-Legendre in (u, cos theta) inside the pixel. */
static void paint(prt_image *img, const double *c, int q)
{
    double gx[8], gw[8];
    if (q > 0)
        sh_gauss_legendre(q, gx, gw);
    for (int j = 0; j < img->height; j++)
        for (int i = 0; i < img->width; i++) {
            double acc[3] = {0, 0, 0}, wsum = 0;
            double y0 = cos(M_PI * j / img->height), y1 = cos(M_PI * (j + 1) / img->height);
            for (int b = 0; b < (q ? q : 1); b++)
                for (int a = 0; a < (q ? q : 1); a++) {
                    double u = (i + 0.5 + (q ? 0.5 * gx[a] : 0)) / img->width, v, d[3], y[64];
                    v = q ? acos(0.5 * (y0 + y1) + 0.5 * (y1 - y0) * gx[b]) / M_PI
                          : (j + 0.5) / img->height;
                    double w = q ? gw[a] * gw[b] : 1;
                    prt_latlong_to_dir(u, v, d);
                    prt_sh_eval_d(8, d, y);
                    for (int k = 0; k < 64; k++)
                        for (int ch = 0; ch < 3; ch++)
                            acc[ch] += w * c[3 * k + ch] * y[k];
                    wsum += w;
                }
            float *p = prt_image_pixel(img, i, j);
            for (int ch = 0; ch < 3; ch++)
                p[ch] = (float)(acc[ch] / wsum);
        }
}

/* Max |error| per band of the projection of the painted map. */
static void round_trip(int width, const double *c, int q, double *band_err)
{
    prt_image img;
    prt_error err;
    double co[3 * 64];
    if (!prt_image_create(&img, width, width / 2, 3, &err))
        abort();
    paint(&img, c, q);
    prt_sh_project_latlong(&img, 8, co);
    prt_image_free(&img);
    for (int l = 0; l < 8; l++) {
        band_err[l] = 0;
        for (int k = l * l; k < (l + 1) * (l + 1); k++)
            for (int ch = 0; ch < 3; ch++)
                band_err[l] = fmax(band_err[l], fabs(co[3 * k + ch] - c[3 * k + ch]));
    }
}

int main(void)
{
    uint64_t rng = 12345;
    prt_image img;
    prt_error err;

    /* Fast = naive, on a random map with an odd width (3 column chunks, the last
     * partial) and every order. Metric:
     * max |difference| over coefficients relative to the sum of |L| dw (a bound
     * on every coefficient times 1/Ymax); 1e-13: roundoff of ~10^4 terms. */
    CHECK(prt_image_create(&img, 301, 40, 3, &err), "%s", err.message);
    double total = 0;
    for (int k = 0; k < 301 * 40 * 3; k++) {
        img.pixels[k] = (float)sh_rand(&rng);
        total += img.pixels[k] * (4 * M_PI / (301 * 40));
    }
    for (int order = 1; order <= PRT_SH_MAX_ORDER; order++) {
        double fast[3 * PRT_SH_MAX_COEFFS], slow[3 * PRT_SH_MAX_COEFFS], worst = 0;
        prt_sh_project_latlong(&img, order, fast);
        project_naive(&img, order, slow);
        for (int k = 0; k < 3 * order * order; k++)
            worst = fmax(worst, fabs(fast[k] - slow[k]));
        CHECK(worst <= 1e-13 * total, "order %d: separable projection differs from per-pixel sum by %.3g",
              order, worst / total);
    }
    prt_image_free(&img);

    /* A constant map c: L_00 = 2 sqrt(pi) c exactly (the solid angles sum to
     * 4 pi), m != 0 about the map's axis vanishes by discrete orthogonality,
     * and the zonal terms about +y are the midpoint-rule error of
     * int P_l(cos theta) sin theta d theta = 0: |L_i| <= (pi/H)^2 l(l+1) c / 4
     * (a bound on that O(h^2) error; about 1.7e-4 c for l = 9 at H = 256). */
    CHECK(prt_image_create(&img, 512, 256, 3, &err), "%s", err.message);
    const float cval[3] = {0.25f, 1.0f, 3.0f};
    for (int k = 0; k < 512 * 256; k++)
        for (int ch = 0; ch < 3; ch++)
            img.pixels[3 * k + ch] = cval[ch];
    {
        double co[300];
        prt_sh_project_latlong(&img, 10, co);
        for (int ch = 0; ch < 3; ch++)
            CHECK_NEAR(co[ch], 2 * sqrt(M_PI) * cval[ch], 1e-12 * cval[ch], "constant map L_00");
        double h = M_PI / 256;
        for (int l = 1; l < 10; l++)
            for (int i = l * l; i < (l + 1) * (l + 1); i++)
                for (int ch = 0; ch < 3; ch++)
                    CHECK_NEAR(co[3 * i + ch], 0, h * h * l * (l + 1) * cval[ch] / 4, "constant map L_i");
    }

    prt_image_free(&img);

    /* Round trip of random coefficients up to order 8 (|c| <= 1), h = pi / 256.
     * (a) Painted with centre values at 512 x 256: the azimuth sums are exact
     *     (W > 2 * 7), the error is the midpoint rule in theta, O(h^2) with the
     *     function's own band limit: bound h^2 / 24 (7 * 8 + 1) = 3.6e-4;
     *     measured 0.15 to 0.38 of it over 12 random draws (1.3e-4 here).
     * (b) Painted with pixel averages (the box-filtered map a renderer writes):
     *     a pixel's average differs from its centre value by about
     *     h^2 / 24 times the Laplacian, and Y_lm's Laplacian is -l(l+1) Y_lm, so
     *     band l's error is about h^2 / 24 (l(l+1) + 1) (measured 0.88 to 1.05
     *     times that over 8 draws; 3.0e-4 at l = 7). Threshold: 1.5 times it.
     *     At half the resolution the error must grow by 4 (3.9 to 4.1; measured
     *     4.00): O(h^2), no bias that would hide a wrong weight. */
    {
        double c[3 * 64], e_centre[8], e_avg[8], e_avg_half[8];
        uint64_t seed = 2024; /* its own seed: the draw does not depend on the code above */
        for (int k = 0; k < 3 * 64; k++)
            c[k] = sh_rand_signed(&seed);
        round_trip(512, c, 0, e_centre);
        round_trip(512, c, 4, e_avg);
        round_trip(256, c, 4, e_avg_half);
        double h = M_PI / 256;
        for (int l = 0; l < 8; l++) {
            printf("band %d: centre-painted %.3g, averaged %.3g, averaged at half size %.3g\n", l,
                   e_centre[l], e_avg[l], e_avg_half[l]);
            CHECK(e_centre[l] <= h * h / 24 * 57, "band %d: round trip (centre values) error %.3g", l,
                  e_centre[l]);
            double bound = 1.5 * h * h / 24 * (l * (l + 1) + 1);
            CHECK(e_avg[l] <= bound, "band %d: round trip (pixel averages) error %.3g > %.3g", l, e_avg[l],
                  bound);
            if (l >= 2)
                CHECK(e_avg_half[l] >= 3.9 * e_avg[l] && e_avg_half[l] <= 4.1 * e_avg[l],
                      "band %d: error ratio at half resolution %.3g, expected about 4", l,
                      e_avg_half[l] / e_avg[l]);
        }
    }

    /* Rotating coefficients equals projecting the rotated function: paint f and
     * f(R^-1 w) (centre values, 512 x 256), project both, rotate the first.
     * Each projection is within the centre-value bound 3.6e-4 of the exact
     * coefficients (above), so they agree to twice that. */
    {
        uint64_t seed = 7;
        double c[3 * 64], cr[3 * 64], pf[3 * 64], pg[3 * 64], rot[3 * 64], r[9];
        static double blocks[PRT_SH_ROTATION_MAX_SIZE];
        for (int k = 0; k < 3 * 64; k++)
            c[k] = sh_rand_signed(&seed);
        sh_rand_rotation(&seed, r);
        prt_sh_rotation_build(8, r, blocks);
        /* The exact coefficients of f(R^-1 w) are blocks * c; painting those is
         * painting the rotated function (checked pointwise in test_sh_rotate). */
        prt_sh_rotate(8, blocks, c, cr, 3);
        prt_image a, b;
        CHECK(prt_image_create(&a, 512, 256, 3, &err) && prt_image_create(&b, 512, 256, 3, &err), "%s",
              err.message);
        for (int j = 0; j < 256; j++)
            for (int i = 0; i < 512; i++) {
                double d[3], rt[9], q[3];
                prt_latlong_to_dir((i + 0.5) / 512, (j + 0.5) / 256, d);
                prt_rot_transpose(r, rt);
                prt_rot_apply(rt, d, q);
                for (int ch = 0; ch < 3; ch++) {
                    prt_image_pixel(&a, i, j)[ch] = (float)sh_expand(8, c, 3, ch, d);
                    prt_image_pixel(&b, i, j)[ch] = (float)sh_expand(8, c, 3, ch, q);
                }
            }
        prt_sh_project_latlong(&a, 8, pf);
        prt_sh_project_latlong(&b, 8, pg);
        prt_image_free(&a);
        prt_image_free(&b);
        prt_sh_rotate(8, blocks, pf, rot, 3);
        double worst = 0, worst_exact = 0;
        for (int k = 0; k < 3 * 64; k++) {
            worst = fmax(worst, fabs(rot[k] - pg[k]));
            worst_exact = fmax(worst_exact, fabs(pg[k] - cr[k]));
        }
        printf("rotate(project(f)) vs project(f o R^-1): %.3g; vs exact %.3g\n", worst, worst_exact);
        double h = M_PI / 256, bound = h * h / 24 * 57;
        CHECK(worst <= 2 * bound, "rotated projection differs from projection of the rotated map by %.3g", worst);
        CHECK(worst_exact <= bound, "projection of the rotated map is off by %.3g", worst_exact);
    }
    return prt_test_end("test_sh_project");
}
