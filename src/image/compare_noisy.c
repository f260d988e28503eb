/* Noise-corrected relative RMSE against a Monte Carlo reference: the
 * estimator and its variance are derived in compare_noisy.h. */
#include "image/compare_noisy.h"

#include <math.h>
#include <stddef.h>

#include "image/compare.h"

bool prt_image_compare_noisy(const prt_image *a, const prt_image *ref, const prt_image *ref_var, int samples,
                             prt_noisy_compare *res, prt_error *err)
{
    *res = (prt_noisy_compare){0};
    prt_compare_result plain;
    if (!prt_image_compare(a, ref, "image", "reference", &plain, err))
        return false;
    if (ref_var->width != ref->width || ref_var->height != ref->height || ref_var->channels < 3)
        return prt_fail(err, "reference variance: %dx%d with %d channels, but the reference is %dx%d",
                        ref_var->width, ref_var->height, ref_var->channels, ref->width, ref->height);
    if (samples < 2)
        return prt_fail(err, "reference variance: from %d samples per pixel; need 2 or more", samples);
    double b2 = 0, t2 = 0, d2 = 0, var_cross = 0, var_sq = 0, v_sum = 0;
    long n = 0;
    for (int i = 0; i < a->width * a->height; i++) {
        const float *pa = a->pixels + (size_t)a->channels * i, *pr = ref->pixels + (size_t)ref->channels * i;
        const float *pv = ref_var->pixels + (size_t)ref_var->channels * i;
        float alpha_a = a->channels >= 4 ? pa[3] : 1.0f, alpha_r = ref->channels >= 4 ? pr[3] : 1.0f;
        if (alpha_a <= PRT_COMPARE_COVERED || alpha_r <= PRT_COMPARE_COVERED)
            continue;
        n++;
        for (int c = 0; c < 3; c++) {
            double d = (double)pa[c] - pr[c], v = pv[c];
            if (!(v >= 0) || !isfinite(v))
                return prt_fail(err, "reference variance: pixel %d channel %c is %g", i, "RGB"[c], v);
            b2 += d * d - v;
            t2 += (double)pr[c] * pr[c] - v;
            d2 += d * d;
            v_sum += v;
            var_cross += 4 * (d * d - v) * v;  /* 4 b^2 v, b^2 by its unbiased estimate */
            var_sq += v * v * (2 + 2.0 / (samples - 1));
        }
    }
    if (!(t2 > 0))
        return prt_fail(err, "reference: no signal above its noise over the %ld compared pixels", n);
    double var_b2 = fmax(var_cross, 0) + var_sq, sd = sqrt(var_b2);
    res->compared = n;
    res->sum_b2 = b2;
    res->sd_b2 = sd;
    res->sum_t2 = t2;
    res->rel = copysign(sqrt(fabs(b2) / t2), b2);
    res->rel_upper = sqrt(fmax(b2 + 2 * sd, 0) / t2);
    res->resolution = sqrt(2 * sd / t2);
    res->rel_raw = sqrt(d2 / (t2 + v_sum));
    res->rel_noise = sqrt(v_sum / t2);
    return true;
}
