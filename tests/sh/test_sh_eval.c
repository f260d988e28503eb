/* SH evaluation against the closed forms of CONVENTIONS.md (bands 0..2). */
#include "sh/sh.h"
#include "test.h"

int main(void)
{
    for (int k = 0; k < 200; k++) {
        double t = acos(1 - 2 * (k + 0.5) / 200), p = k * 2.399963;
        double d[3] = {sin(t) * cos(p), sin(t) * sin(p), cos(t)};
        double x = d[0], y = d[1], z = d[2];
        double ref[9] = {0.28209479177387814, 0.4886025119029199 * y, 0.4886025119029199 * z,
                         0.4886025119029199 * x, 1.0925484305920792 * x * y,
                         1.0925484305920792 * y * z, 0.31539156525252005 * (3 * z * z - 1),
                         1.0925484305920792 * x * z, 0.5462742152960396 * (x * x - y * y)};
        double out[9];
        float outf[9], df[3] = {(float)x, (float)y, (float)z};
        prt_sh_eval_d(3, d, out);
        prt_sh_eval_f(3, df, outf);
        for (int i = 0; i < 9; i++) {
            CHECK_NEAR(out[i], ref[i], 1e-14, "double closed form");
            CHECK_NEAR(outf[i], ref[i], 2e-6, "float closed form");
        }
    }
    return prt_test_end("test_sh_eval");
}
