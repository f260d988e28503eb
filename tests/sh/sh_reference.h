/* An independent reference for the SH basis: the explicit polynomial of
 * d^m/dz^m P_l(z) from P_l(z) = 2^-l sum_k (-1)^k C(l, k) C(2l - 2k, l) z^(l - 2k),
 * the azimuth as Re/Im (x + iy)^m, all in long double; no recurrence shared
 * with sh_eval.c. Good to ~1e-13 for l <= 10 (the alternating sum cancels by
 * at most ~1e6 against long double's 1e-19). */
#ifndef PRT_TESTS_SH_REFERENCE_H
#define PRT_TESTS_SH_REFERENCE_H

#include <math.h>

static inline long double sh_ref_factorial(int n)
{
    long double f = 1;
    for (int k = 2; k <= n; k++)
        f *= k;
    return f;
}

static inline long double sh_ref_binomial(int n, int k)
{
    return sh_ref_factorial(n) / (sh_ref_factorial(k) * sh_ref_factorial(n - k));
}

/* Y_lm at a unit direction (double in, long double out). */
static inline long double sh_ref_y(int l, int m, const double d[3])
{
    int am = m < 0 ? -m : m;
    long double x = d[0], y = d[1], z = d[2];
    /* d^m/dz^m P_l(z) */
    long double dp = 0;
    for (int k = 0; 2 * k <= l; k++) {
        int p = l - 2 * k;
        if (p < am)
            continue;
        long double c = ((k % 2) ? -1.0L : 1.0L) * sh_ref_binomial(l, k) * sh_ref_binomial(2 * l - 2 * k, l);
        c *= sh_ref_factorial(p) / sh_ref_factorial(p - am);
        dp += c * powl(z, p - am);
    }
    dp /= powl(2.0L, l);
    long double re = 1, im = 0;
    for (int k = 0; k < am; k++) {
        long double r2 = re * x - im * y;
        im = re * y + im * x;
        re = r2;
    }
    const long double pi = 3.141592653589793238462643383279502884L;
    long double k_lm = sqrtl((2 * l + 1) / (4 * pi) * sh_ref_factorial(l - am) / sh_ref_factorial(l + am));
    if (m == 0)
        return k_lm * dp;
    return sqrtl(2.0L) * k_lm * dp * (m > 0 ? re : im);
}

#endif
