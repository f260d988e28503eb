/* SH evaluation: the closed forms of bands 0..4 in our convention (no
 * Condon-Shortley phase, polar axis +z), an independent long-double reference
 * up to order 10, and orthonormality (Gram matrix) at order 10 and 16. */
#include "sh/sh.h"
#include "sh_reference.h"
#include "sh_util.h"
#include "test.h"

/* Bands 0..4 written out: Y_lm = sqrt(2) K_lm Re/Im (x + iy)^|m| d^|m| P_l / dz^|m|,
 * K_lm = sqrt((2l + 1) / (4 pi) (l - |m|)! / (l + |m|)!). The constants below
 * are those K's times the derivative's leading factor, kept as expressions
 * (they match Sloan's "Stupid SH tricks" table with its Condon-Shortley signs
 * removed: 0.373176, 0.457046, 1.445306, 2.890611, 0.590044, 0.105786,
 * 0.669047, 0.473087, 0.946175, 1.770131, 0.625836, 2.503343). */
static void closed_form(const double d[3], double *o)
{
    const double x = d[0], y = d[1], z = d[2], pi = M_PI, s2 = sqrt(2.0);
    const double k1 = sqrt(3 / (4 * pi)), k2 = sqrt(5 / (4 * pi)), k3 = sqrt(7 / (4 * pi)),
                 k4 = sqrt(9 / (4 * pi));
    o[0] = sqrt(1 / (4 * pi));
    o[1] = k1 * y;
    o[2] = k1 * z;
    o[3] = k1 * x;
    /* l = 2: P_2 = (3z^2 - 1) / 2, P_2' = 3z, P_2'' = 3 */
    o[4] = s2 * k2 / sqrt(24.0) * 3 * 2 * x * y;
    o[5] = s2 * k2 / sqrt(6.0) * 3 * y * z;
    o[6] = k2 * (3 * z * z - 1) / 2;
    o[7] = s2 * k2 / sqrt(6.0) * 3 * x * z;
    o[8] = s2 * k2 / sqrt(24.0) * 3 * (x * x - y * y);
    /* l = 3: P_3 = (5z^3 - 3z) / 2, P_3' = 3 (5z^2 - 1) / 2, P_3'' = 15 z, P_3''' = 15 */
    o[9] = s2 * k3 / sqrt(720.0) * 15 * (3 * x * x * y - y * y * y);
    o[10] = s2 * k3 / sqrt(120.0) * 15 * z * 2 * x * y;
    o[11] = s2 * k3 / sqrt(12.0) * 1.5 * y * (5 * z * z - 1);
    o[12] = k3 * (5 * z * z * z - 3 * z) / 2;
    o[13] = s2 * k3 / sqrt(12.0) * 1.5 * x * (5 * z * z - 1);
    o[14] = s2 * k3 / sqrt(120.0) * 15 * z * (x * x - y * y);
    o[15] = s2 * k3 / sqrt(720.0) * 15 * (x * x * x - 3 * x * y * y);
    /* l = 4: P_4 = (35z^4 - 30z^2 + 3) / 8, P_4' = 5z (7z^2 - 3) / 2,
     * P_4'' = 15 (7z^2 - 1) / 2, P_4''' = 105 z, P_4'''' = 105 */
    o[16] = s2 * k4 / sqrt(40320.0) * 105 * (4 * x * x * x * y - 4 * x * y * y * y);
    o[17] = s2 * k4 / sqrt(5040.0) * 105 * z * (3 * x * x * y - y * y * y);
    o[18] = s2 * k4 / sqrt(360.0) * 7.5 * (7 * z * z - 1) * 2 * x * y;
    o[19] = s2 * k4 / sqrt(20.0) * 2.5 * z * (7 * z * z - 3) * y;
    o[20] = k4 * (35 * z * z * z * z - 30 * z * z + 3) / 8;
    o[21] = s2 * k4 / sqrt(20.0) * 2.5 * z * (7 * z * z - 3) * x;
    o[22] = s2 * k4 / sqrt(360.0) * 7.5 * (7 * z * z - 1) * (x * x - y * y);
    o[23] = s2 * k4 / sqrt(5040.0) * 105 * z * (x * x * x - 3 * x * y * y);
    o[24] = s2 * k4 / sqrt(40320.0) * 105 * (x * x * x * x - 6 * x * x * y * y + y * y * y * y);
}

/* Max |G - I| of the Gram matrix over an n-node Gauss-Legendre (in cos theta)
 * x na-point uniform azimuth grid: exact for the products of two order-N
 * basis functions when n >= N and na > 2 (N - 1). */
static double gram_error_d(int order, int n, int na)
{
    static double g[PRT_SH_MAX_COEFFS * PRT_SH_MAX_COEFFS];
    double gx[64], gw[64], y[PRT_SH_MAX_COEFFS];
    const int nc = order * order;
    memset(g, 0, sizeof g);
    sh_gauss_legendre(n, gx, gw);
    for (int a = 0; a < n; a++)
        for (int b = 0; b < na; b++) {
            double z = gx[a], s = sqrt(1 - z * z), p = 2 * M_PI * (b + 0.5) / na;
            double d[3] = {s * cos(p), s * sin(p), z}, w = gw[a] * 2 * M_PI / na;
            prt_sh_eval_d(order, d, y);
            for (int i = 0; i < nc; i++)
                for (int j = 0; j < nc; j++)
                    g[i * nc + j] += w * y[i] * y[j];
        }
    double worst = 0;
    for (int i = 0; i < nc; i++)
        for (int j = 0; j < nc; j++)
            worst = fmax(worst, fabs(g[i * nc + j] - (i == j)));
    return worst;
}

static double gram_error_f(int order, int n, int na)
{
    static double g[100 * 100];
    memset(g, 0, sizeof g);
    double gx[64], gw[64];
    float y[100];
    const int nc = order * order;
    sh_gauss_legendre(n, gx, gw);
    for (int a = 0; a < n; a++)
        for (int b = 0; b < na; b++) {
            double z = gx[a], s = sqrt(1 - z * z), p = 2 * M_PI * (b + 0.5) / na;
            float d[3] = {(float)(s * cos(p)), (float)(s * sin(p)), (float)z};
            double w = gw[a] * 2 * M_PI / na;
            prt_sh_eval_f(order, d, y);
            for (int i = 0; i < nc; i++)
                for (int j = 0; j < nc; j++)
                    g[i * nc + j] += w * y[i] * y[j];
        }
    double worst = 0;
    for (int i = 0; i < nc; i++)
        for (int j = 0; j < nc; j++)
            worst = fmax(worst, fabs(g[i * nc + j] - (i == j)));
    return worst;
}

int main(void)
{
    uint64_t rng = 42;
    for (int k = 0; k < 500; k++) {
        double d[3];
        sh_rand_dir(&rng, d);
        double ref[25], out[PRT_SH_MAX_COEFFS];
        float outf[PRT_SH_MAX_COEFFS], df[3] = {(float)d[0], (float)d[1], (float)d[2]};
        closed_form(d, ref);
        prt_sh_eval_d(5, d, out);
        prt_sh_eval_f(5, df, outf);
        /* Double: roundoff of a few operations on values <= 1 (1e-14). Float: the
         * direction is rounded to float (6e-8 relative) and the recurrence runs
         * in float; |dY/dw| <= ~3 for l <= 4, so 2e-6. */
        for (int i = 0; i < 25; i++) {
            CHECK_NEAR(out[i], ref[i], 1e-14, "double closed form");
            CHECK_NEAR(outf[i], ref[i], 2e-6, "float closed form");
        }
        /* Orders 1..10 against the long-double reference: every order gives the
         * same leading values (a prefix of the higher order). 1e-13 double,
         * 1e-5 float (|Y| grows to ~1.2 at l = 9 and the recurrence adds ~l
         * float roundoffs per step). */
        for (int order = 1; order <= 10; order++) {
            prt_sh_eval_d(order, d, out);
            prt_sh_eval_f(order, df, outf);
            for (int l = 0; l < order; l++)
                for (int m = -l; m <= l; m++) {
                    long double r = sh_ref_y(l, m, d);
                    CHECK_NEAR(out[prt_sh_index(l, m)], (double)r, 1e-13, "double vs reference");
                    CHECK_NEAR(outf[prt_sh_index(l, m)], (double)r, 1e-5, "float vs reference");
                }
        }
    }

    /* Orthonormality. Double: 1e-12 at order 10 (and 16: nodes exact, error is
     * summation roundoff over ~10^3 nodes). Float: 2e-6 (float basis values). */
    double e10 = gram_error_d(10, 12, 24), e16 = gram_error_d(16, 18, 36), ef = gram_error_f(10, 12, 24);
    printf("Gram |G - I|: double order 10 %.3g, order 16 %.3g; float order 10 %.3g\n", e10, e16, ef);
    CHECK(e10 <= 1e-12, "Gram matrix at order 10: %.3g", e10);
    CHECK(e16 <= 1e-12, "Gram matrix at order 16: %.3g", e16);
    CHECK(ef <= 2e-6, "float Gram matrix at order 10: %.3g", ef);
    /* The grid really resolves the test: too few azimuth points must fail
     * (aliasing of cos 9 phi against cos 9 phi with 16 points is not exact). */
    CHECK(gram_error_d(10, 12, 16) > 1e-3, "under-resolved Gram grid should not look orthonormal");
    return prt_test_end("test_sh_eval");
}
