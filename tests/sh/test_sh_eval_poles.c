/* SH evaluation at and near the poles (+-z, the basis's polar axis), double
 * and float, orders 1..10 and 16: exact pole values, relative accuracy of the
 * tiny m != 0 values (Y_lm ~ sin^|m| theta), no NaN anywhere. */
#include "sh/sh.h"
#include "sh_reference.h"
#include "test.h"

int main(void)
{
    /* Exactly at the poles: Y_l0 = (+-1)^l sqrt((2l + 1) / (4 pi)), the rest 0
     * exactly ((x + iy)^m = 0). Relative 1e-14 / 1e-6. */
    for (int sgn = -1; sgn <= 1; sgn += 2) {
        double d[3] = {0, 0, sgn}, out[PRT_SH_MAX_COEFFS];
        float df[3] = {0, 0, (float)sgn}, outf[PRT_SH_MAX_COEFFS];
        for (int order = 1; order <= PRT_SH_MAX_ORDER; order++) {
            prt_sh_eval_d(order, d, out);
            prt_sh_eval_f(order, df, outf);
            for (int l = 0; l < order; l++)
                for (int m = -l; m <= l; m++) {
                    int i = prt_sh_index(l, m);
                    double want = m ? 0 : ((l % 2 && sgn < 0) ? -1 : 1) * sqrt((2 * l + 1) / (4 * M_PI));
                    CHECK_NEAR(out[i], want, 1e-14 * fabs(want), "double at a pole");
                    CHECK_NEAR(outf[i], want, 1e-6 * fabs(want), "float at a pole");
                }
        }
    }

    /* Near the poles: sin theta = eps from 0.1 down to 1e-20, at several
     * azimuths, against the long-double reference. Metric: relative error,
     * since the m != 0 values are ~eps^|m| and an absolute test would pass
     * zeros. Double 1e-11 (the reference's own ~1e-13 plus the recurrence's
     * l roundoffs); float 2e-5 where eps^|m| stays a normal float (eps >= 1e-4),
     * else absolute 1e-6 (values below float's range flush to 0). */
    const double eps[] = {1e-1, 1e-3, 1e-4, 1e-6, 1e-9, 1e-12, 1e-20};
    for (int sgn = -1; sgn <= 1; sgn += 2)
        for (unsigned e = 0; e < sizeof eps / sizeof eps[0]; e++)
            for (int a = 0; a < 5; a++) {
                double phi = 0.3 + 1.1 * a;
                double d[3] = {eps[e] * cos(phi), eps[e] * sin(phi), sgn * sqrt(1 - eps[e] * eps[e])};
                float df[3] = {(float)d[0], (float)d[1], (float)d[2]};
                double out[PRT_SH_MAX_COEFFS];
                float outf[PRT_SH_MAX_COEFFS];
                double df_d[3] = {df[0], df[1], df[2]};
                for (int order = 1; order <= 10; order++) {
                    prt_sh_eval_d(order, d, out);
                    prt_sh_eval_f(order, df, outf);
                    for (int l = 0; l < order; l++)
                        for (int m = -l; m <= l; m++) {
                            int i = prt_sh_index(l, m);
                            double r = (double)sh_ref_y(l, m, d);
                            double rf = (double)sh_ref_y(l, m, df_d);
                            CHECK(isfinite(out[i]) && isfinite(outf[i]), "non-finite value");
                            CHECK(fabs(out[i] - r) <= 1e-11 * fabs(r) + 1e-300,
                                  "double (%d, %d) at sin theta %g: %.17g vs %.17g", l, m, eps[e], out[i], r);
                            double tol = eps[e] >= 1e-4 ? 2e-5 * fabs(rf) + 1e-37 : 1e-6;
                            CHECK(fabs(outf[i] - rf) <= tol, "float (%d, %d) at sin theta %g: %.9g vs %.9g",
                                  l, m, eps[e], outf[i], rf);
                        }
                }
            }
    return prt_test_end("test_sh_eval_poles");
}
