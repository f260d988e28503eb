/* Evaluation of the real SH basis (see sh.h).
 *
 * N_lm = K_lm P_lm(z) / sin^m(theta) is a polynomial in z, built by the fully
 * normalised recurrence
 *   N_00 = 1 / sqrt(4 pi),  N_mm = N_(m-1)(m-1) sqrt((2m + 1) / (2m)),
 *   N_(m+1)m = sqrt(2m + 3) z N_mm,
 *   N_lm = a_lm (z N_(l-1)m - b_lm N_(l-2)m),
 *   a_lm = sqrt((4l^2 - 1) / (l^2 - m^2)), b_lm = sqrt(((l-1)^2 - m^2) / (4 (l-1)^2 - 1)).
 * The azimuthal factor sin^m(theta) (cos m phi, sin m phi) is Re/Im (x + iy)^m.
 * Then Y_l0 = N_l0, Y_lm = sqrt(2) N_lm Re(.), Y_l-m = sqrt(2) N_lm Im(.). */
#include "sh/sh.h"

#include <math.h>

#define PRT_SH_EVAL_BODY(T, SQRT)                                                  \
    const T x = dir[0], y = dir[1], z = dir[2];                                    \
    T c = 1, s = 0;             /* Re, Im of (x + iy)^m */                          \
    T nmm = (T)0.28209479177387814; /* N_mm, starting at N_00 */                    \
    for (int m = 0; m < order; m++) {                                              \
        if (m > 0) {                                                               \
            T c2 = c * x - s * y;                                                  \
            s = c * y + s * x;                                                     \
            c = c2;                                                                \
            nmm *= SQRT((T)(2 * m + 1) / (T)(2 * m));                              \
        }                                                                          \
        T scale_c = m ? (T)1.4142135623730951 * c : (T)1;                          \
        T scale_s = (T)1.4142135623730951 * s;                                     \
        T prev2 = 0, prev1 = nmm;                                                  \
        for (int l = m; l < order; l++) {                                          \
            T n;                                                                   \
            if (l == m) {                                                          \
                n = nmm;                                                           \
            } else if (l == m + 1) {                                               \
                n = SQRT((T)(2 * m + 3)) * z * nmm;                                \
            } else {                                                               \
                T a = SQRT((T)(4 * l * l - 1) / (T)(l * l - m * m));               \
                T b = SQRT((T)((l - 1) * (l - 1) - m * m) /                        \
                           (T)(4 * (l - 1) * (l - 1) - 1));                        \
                n = a * (z * prev1 - b * prev2);                                   \
            }                                                                      \
            if (l > m) {                                                           \
                prev2 = prev1;                                                     \
                prev1 = n;                                                         \
            }                                                                      \
            out[l * (l + 1) + m] = n * scale_c;                                    \
            if (m > 0)                                                             \
                out[l * (l + 1) - m] = n * scale_s;                                \
        }                                                                          \
    }

void prt_sh_eval_d(int order, const double dir[3], double *out)
{
    PRT_SH_EVAL_BODY(double, sqrt)
}

void prt_sh_eval_f(int order, const float dir[3], float *out)
{
    PRT_SH_EVAL_BODY(float, sqrtf)
}
