/* Zonal-harmonic kernels and band windows (see sh.h). */
#include "sh/sh.h"

#include <math.h>
#include <string.h>

/* factors[l] = scale * I_l(s), I_l = int_0^1 P_l(t) t^s dt by the ratio
 * recurrence I_l = (s - l + 2) / (s + l + 1) I_(l-2) (from Bonnet's recurrence
 * and integration by parts). Every factor is a ratio of O(s) numbers, so
 * nothing overflows or cancels even for s = 10^4 and beyond. */
static void legendre_moments(int order, double s, double scale, double *factors)
{
    if (order > 0)
        factors[0] = scale / (s + 1);
    if (order > 1)
        factors[1] = scale / (s + 2);
    for (int l = 2; l < order; l++)
        factors[l] = factors[l - 2] * (s - l + 2) / (s + l + 1);
}

void prt_sh_kernel_clamped_cosine(int order, double *factors)
{
    /* 2 pi int_0^1 P_l(t) t dt: the factor of sqrt(4 pi / (2l + 1)) k_l with
     * k_l = 2 pi K_l0 int_0^1 P_l(t) t dt and K_l0 = sqrt((2l + 1) / (4 pi)). */
    legendre_moments(order, 1.0, 2.0 * M_PI, factors);
}

void prt_sh_kernel_phong(int order, double s, double *factors)
{
    /* (s + 1) / (2 pi) * 2 pi int_0^1 P_l(t) t^s dt; factors[0] = (s + 1) / (s + 1)
     * is exactly 1. */
    legendre_moments(order, s, s + 1, factors);
}

double prt_sh_window_weight(prt_sh_window window, int l, int order)
{
    if (l <= 0 || order <= 0)
        return 1;
    double x = M_PI * l / order;
    switch (window) {
    case PRT_SH_WINDOW_HANN:
        return 0.5 * (1 + cos(x));
    case PRT_SH_WINDOW_LANCZOS:
        return sin(x) / x;
    case PRT_SH_WINDOW_NONE:
    default:
        return 1;
    }
}

int prt_sh_window_parse(const char *name)
{
    if (!name)
        return -1;
    if (strcmp(name, "none") == 0)
        return PRT_SH_WINDOW_NONE;
    if (strcmp(name, "hann") == 0)
        return PRT_SH_WINDOW_HANN;
    if (strcmp(name, "lanczos") == 0)
        return PRT_SH_WINDOW_LANCZOS;
    return -1;
}

const char *prt_sh_window_name(prt_sh_window window)
{
    switch (window) {
    case PRT_SH_WINDOW_HANN:
        return "hann";
    case PRT_SH_WINDOW_LANCZOS:
        return "lanczos";
    case PRT_SH_WINDOW_NONE:
    default:
        return "none";
    }
}

void prt_sh_scale_bands(int order, const double *factors, double *coeffs, int channels)
{
    for (int l = 0; l < order; l++)
        for (int i = l * l; i < (l + 1) * (l + 1); i++)
            for (int c = 0; c < channels; c++)
                coeffs[channels * i + c] *= factors[l];
}

void prt_sh_apply_window(prt_sh_window window, int order, double *coeffs, int channels)
{
    double w[PRT_SH_MAX_ORDER];
    for (int l = 0; l < order; l++)
        w[l] = prt_sh_window_weight(window, l, order);
    prt_sh_scale_bands(order, w, coeffs, channels);
}
