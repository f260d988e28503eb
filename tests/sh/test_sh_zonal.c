/* Zonal kernels and windows: clamped-cosine factors against their closed form
 * and a delta light's irradiance against max(n.w, 0); Phong-lobe factors for
 * s = 0 .. 10^4 against numerical integration; windows reduce ringing. */
#include "image/envmap.h"
#include "image/image.h"
#include "sh/sh.h"
#include "sh_util.h"
#include "test.h"

/* Legendre P_0 .. P_(n-1) at t (Bonnet). */
static void legendre(int n, double t, double *p)
{
    p[0] = 1;
    if (n > 1)
        p[1] = t;
    for (int l = 2; l < n; l++)
        p[l] = ((2 * l - 1) * t * p[l - 1] - (l - 1) * p[l - 2]) / l;
}

/* Closed form of the clamped-cosine factor 2 pi int_0^1 P_l(t) t dt:
 * pi, 2 pi / 3, 0 for odd l > 1, and for even l
 * 2 pi (-1)^(l/2 - 1) / ((l + 2)(l - 1)) * l! / (2^l ((l/2)!)^2) (lgamma, so
 * it holds for any l). */
static double clamped_cosine_closed(int l)
{
    if (l == 0)
        return M_PI;
    if (l == 1)
        return 2 * M_PI / 3;
    if (l % 2)
        return 0;
    double c = exp(lgamma(l + 1.0) - l * log(2.0) - 2 * lgamma(l / 2 + 1.0));
    return 2 * M_PI * ((l / 2) % 2 ? 1 : -1) * c / ((l + 2.0) * (l - 1.0));
}

/* (s + 1) int_0^1 P_l(t) t^s dt for l < n, by composite Gauss-Legendre in theta
 * on [0, pi / 2] (400 panels x 20 nodes: the lobe of s = 10^4, width ~0.01 rad,
 * spans 3 panels, each resolving it to machine precision). */
static void phong_numeric(int n, double s, double *out)
{
    double gx[20], gw[20], p[PRT_SH_MAX_ORDER];
    sh_gauss_legendre(20, gx, gw);
    for (int l = 0; l < n; l++)
        out[l] = 0;
    const int panels = 400;
    const double h = M_PI / 2 / panels;
    for (int k = 0; k < panels; k++)
        for (int q = 0; q < 20; q++) {
            double th = h * (k + 0.5 + 0.5 * gx[q]), t = cos(th);
            double w = 0.5 * h * gw[q] * sin(th) * pow(t, s) * (s + 1);
            legendre(n, t, p);
            for (int l = 0; l < n; l++)
                out[l] += w * p[l];
        }
}

/* Min and max over directions of sum_l w_l f_l (2l + 1) / (4 pi) P_l(t), the
 * windowed order-N projection of a unit delta at angle acos(t) from it. */
static void delta_range(prt_sh_window win, int order, double *lo, double *hi)
{
    double p[PRT_SH_MAX_ORDER];
    *lo = INFINITY;
    *hi = -INFINITY;
    for (int k = 0; k <= 20000; k++) {
        double t = -1 + k / 10000.0, f = 0;
        legendre(order, t, p);
        for (int l = 0; l < order; l++)
            f += prt_sh_window_weight(win, l, order) * (2 * l + 1) / (4 * M_PI) * p[l];
        *lo = fmin(*lo, f);
        *hi = fmax(*hi, f);
    }
}

int main(void)
{
    uint64_t rng = 99;
    double f[PRT_SH_MAX_ORDER], p[PRT_SH_MAX_ORDER];

    /* Clamped cosine against the closed form (relative 1e-13). */
    prt_sh_kernel_clamped_cosine(PRT_SH_MAX_ORDER, f);
    for (int l = 0; l < PRT_SH_MAX_ORDER; l++)
        CHECK_NEAR(f[l], clamped_cosine_closed(l), 1e-13 * M_PI, "clamped cosine factor");
    CHECK_NEAR(f[0], M_PI, 1e-15, "A_0 = pi");
    CHECK_NEAR(f[2], M_PI / 4, 1e-15, "A_2 = pi / 4");
    CHECK_NEAR(f[4], -M_PI / 24, 1e-15, "A_4 = -pi / 24");

    /* Irradiance of a unit delta light from w0: L_i = Y_i(w0), E_N(n) =
     * sum_i A_l L_i Y_i(n). (a) Pointwise, by the addition theorem, it is
     * sum_l A_l (2l + 1) / (4 pi) P_l(n.w0) (1e-12). (b) Its L2 distance to the
     * closed form E(n) = max(n.w0, 0) is exactly the truncated tail:
     * ||E - E_N||^2 = sum_(l >= N) (2l + 1) / (4 pi) A_l^2 (tail from the closed
     * form up to l = 2 10^5; the rest is < 1e-12). The sphere integral is done in
     * w0's frame with Gauss-Legendre on each hemisphere separately, so the kink
     * at n.w0 = 0 sits on a panel edge and the quadrature is exact. Relative
     * 1e-8. */
    for (int t = 0; t < 3; t++) {
        int order = t == 0 ? 3 : t == 1 ? 8 : 16;
        double w0[3], r[9], c[PRT_SH_MAX_COEFFS];
        sh_rand_rotation(&rng, r);
        double zaxis[3] = {0, 0, 1};
        prt_rot_apply(r, zaxis, w0);
        prt_sh_eval_d(order, w0, c);
        prt_sh_kernel_clamped_cosine(order, f);
        prt_sh_scale_bands(order, f, c, 1);
        for (int k = 0; k < 50; k++) {
            double n[3];
            sh_rand_dir(&rng, n);
            double cosang = n[0] * w0[0] + n[1] * w0[1] + n[2] * w0[2], e = 0;
            legendre(order, cosang, p);
            for (int l = 0; l < order; l++)
                e += f[l] * (2 * l + 1) / (4 * M_PI) * p[l];
            CHECK_NEAR(sh_expand(order, c, 1, 0, n), e, 1e-12, "delta irradiance vs addition theorem");
        }
        double gx[40], gw[40], err2 = 0;
        sh_gauss_legendre(40, gx, gw);
        for (int hemi = 0; hemi < 2; hemi++)
            for (int a = 0; a < 40; a++)
                for (int b = 0; b < 64; b++) {
                    double z = hemi ? 0.5 + 0.5 * gx[a] : -0.5 + 0.5 * gx[a], s = sqrt(1 - z * z);
                    double ph = 2 * M_PI * (b + 0.5) / 64;
                    double local[3] = {s * cos(ph), s * sin(ph), z}, n[3];
                    prt_rot_apply(r, local, n);
                    double d = sh_expand(order, c, 1, 0, n) - fmax(z, 0);
                    err2 += 0.5 * gw[a] * (2 * M_PI / 64) * d * d;
                }
        double tail = 0;
        for (int l = order; l < 200000; l++) {
            double al = clamped_cosine_closed(l);
            tail += (2 * l + 1) / (4 * M_PI) * al * al;
        }
        printf("order %d: L2 error of the delta irradiance %.6g (tail %.6g)\n", order, sqrt(err2), sqrt(tail));
        CHECK_NEAR(err2, tail, 1e-8 * tail, "delta irradiance L2 error = truncated tail");
    }

    /* Phong lobe: factors[0] = 1, numerical integration for l < 16 (absolute
     * 1e-12; the factors are <= 1). s = 2.5 has a t^2.5 endpoint singularity
     * the panels resolve only to ~1e-9, so 1e-8 there. */
    const double ss[] = {0, 1, 10, 100, 1000, 10000, 2.5};
    for (unsigned k = 0; k < sizeof ss / sizeof ss[0]; k++) {
        double num[PRT_SH_MAX_ORDER];
        prt_sh_kernel_phong(PRT_SH_MAX_ORDER, ss[k], f);
        phong_numeric(PRT_SH_MAX_ORDER, ss[k], num);
        CHECK(f[0] == 1, "Phong s = %g: factors[0] = %.17g", ss[k], f[0]);
        for (int l = 0; l < PRT_SH_MAX_ORDER; l++)
            CHECK(fabs(f[l] - num[l]) <= (ss[k] == 2.5 ? 1e-8 : 1e-12),
                  "Phong s = %g, l = %d: %.17g vs numerical %.17g", ss[k], l, f[l], num[l]);
    }
    /* s = 1 is the clamped cosine divided by pi (both normalised lobes). */
    {
        double c1[PRT_SH_MAX_ORDER];
        prt_sh_kernel_phong(PRT_SH_MAX_ORDER, 1, f);
        prt_sh_kernel_clamped_cosine(PRT_SH_MAX_ORDER, c1);
        for (int l = 0; l < PRT_SH_MAX_ORDER; l++)
            CHECK_NEAR(f[l], c1[l] / M_PI, 1e-15, "Phong s = 1 vs clamped cosine / pi");
    }
    /* Very large s: finite, positive, decreasing, close to the Gaussian limit
     * exp(-l(l+1) / (2 s)), whose error is of order l^4 / s^2 (2.5 / s^2 at l = 1; 3e-12 l^4 here). */
    {
        prt_sh_kernel_phong(PRT_SH_MAX_ORDER, 1e6, f);
        for (int l = 1; l < PRT_SH_MAX_ORDER; l++) {
            CHECK(isfinite(f[l]) && f[l] > 0 && f[l] < f[l - 1], "s = 1e6, l = %d: %.17g", l, f[l]);
            CHECK_NEAR(f[l], exp(-l * (l + 1) / 2e6), 3e-12 * l * l * l * l + 1e-14, "s = 1e6 Gaussian limit");
        }
    }

    /* Windows: weights and names. */
    CHECK(prt_sh_window_weight(PRT_SH_WINDOW_HANN, 0, 8) == 1, "Hann w_0");
    CHECK_NEAR(prt_sh_window_weight(PRT_SH_WINDOW_HANN, 4, 8), 0.5, 1e-15, "Hann w_(N/2)");
    CHECK_NEAR(prt_sh_window_weight(PRT_SH_WINDOW_LANCZOS, 4, 8), 2 / M_PI, 1e-15, "Lanczos w_(N/2)");
    CHECK(prt_sh_window_weight(PRT_SH_WINDOW_NONE, 5, 8) == 1, "none");
    CHECK(prt_sh_window_parse("none") == PRT_SH_WINDOW_NONE, "parse none");
    CHECK(prt_sh_window_parse("hann") == PRT_SH_WINDOW_HANN, "parse hann");
    CHECK(prt_sh_window_parse("lanczos") == PRT_SH_WINDOW_LANCZOS, "parse lanczos");
    CHECK(prt_sh_window_parse("Hann") == -1 && prt_sh_window_parse("") == -1 && prt_sh_window_parse(NULL) == -1,
          "parse rejects unknown names");
    for (int w = 0; w < 3; w++)
        CHECK(prt_sh_window_parse(prt_sh_window_name((prt_sh_window)w)) == w, "name round trip");

    /* Windows reduce the ringing of a projected delta: the most negative value
     * relative to the peak. */
    for (int order = 3; order <= 10; order++) {
        double lo[3], hi[3];
        for (int w = 0; w < 3; w++)
            delta_range((prt_sh_window)w, order, &lo[w], &hi[w]);
        CHECK(lo[0] < 0, "order %d: an unwindowed delta rings (min %.3g)", order, lo[0]);
        for (int w = 1; w < 3; w++)
            CHECK(-lo[w] / hi[w] < -lo[0] / hi[0], "order %d, %s: ringing %.3g not below %.3g", order,
                  prt_sh_window_name((prt_sh_window)w), -lo[w] / hi[w], -lo[0] / hi[0]);
    }

    /* And of a projected sun in a lat-long map (a 3-degree disk of radiance 1000
     * over a sky of 1), through the same path as `prt project --window`: the
     * minimum of the reconstruction over the map's pixel centres. */
    {
        prt_image img;
        prt_error err;
        CHECK(prt_image_create(&img, 256, 128, 3, &err), "%s", err.message);
        double sun[3] = {0.3, 0.8, -0.52}, len = sqrt(0.09 + 0.64 + 0.52 * 0.52);
        for (int k = 0; k < 3; k++)
            sun[k] /= len;
        for (int j = 0; j < 128; j++)
            for (int i = 0; i < 256; i++) {
                double d[3];
                prt_latlong_to_dir((i + 0.5) / 256, (j + 0.5) / 128, d);
                float v = d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2] > cos(3 * M_PI / 180) ? 1000 : 1;
                float *px = prt_image_pixel(&img, i, j);
                px[0] = px[1] = px[2] = v;
            }
        double base[300], mins[3];
        prt_sh_project_latlong(&img, 8, base);
        prt_image_free(&img);
        for (int w = 0; w < 3; w++) {
            double c[300];
            memcpy(c, base, sizeof c);
            prt_sh_apply_window((prt_sh_window)w, 8, c, 3);
            mins[w] = INFINITY;
            for (int j = 0; j < 128; j++)
                for (int i = 0; i < 256; i++) {
                    double d[3];
                    prt_latlong_to_dir((i + 0.5) / 256, (j + 0.5) / 128, d);
                    mins[w] = fmin(mins[w], sh_expand(8, c, 3, 1, d));
                }
        }
        printf("sun at order 8: min radiance none %.4g, hann %.4g, lanczos %.4g\n", mins[0], mins[1], mins[2]);
        CHECK(mins[0] < 0, "the unwindowed sun should ring below 0 (min %.3g)", mins[0]);
        CHECK(mins[1] > mins[0] && mins[2] > mins[0], "windows should raise the ringing minimum");
    }
    return prt_test_end("test_sh_zonal");
}
