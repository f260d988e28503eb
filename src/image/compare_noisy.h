/* The relative RMSE of an image against a Monte Carlo reference whose own
 * noise is known per pixel (prt_reference_render_params.variance_out), with
 * that noise taken out and the result's uncertainty stated.
 *
 * Per compared pixel channel i (alpha > PRT_COMPARE_COVERED in A and R):
 * a = A, r = truth t + e with E e = 0, Var e = v (v-hat: the reference's
 * unbiased estimate from n samples), b = a - t, d = a - r.
 *   B = sum (d^2 - v-hat)            E B = sum b^2       (unbiased, signed)
 *   T = sum (r^2 - v-hat)            E T = sum t^2
 *   Var B = sum 4 b^2 v + 2 v^2 + Var v-hat
 * (the e are independent across pixels and the pixel means are close to
 * normal: n >= 256 bounded samples; Var v-hat = 2 v^2 / (n - 1) for normal
 * samples), estimated by replacing b^2 with d^2 - v-hat.
 * Reported, in relative-RMSE units (all signed where B is):
 *   rel        = sign(B) sqrt(|B| / T)    the estimate, never clamped
 *   rel_upper  = sqrt(max(B + 2 sd, 0) / T)   the one-sided 97.7% bound
 *   resolution = sqrt(2 sd / T)           what can be told from zero
 * A limit L holds when rel_upper <= L, i.e. B + 2 sd <= L^2 T, and is
 * resolvable only when resolution <= L: a measurement noisier than its limit
 * fails as unresolved, never passes. */
#ifndef PRT_IMAGE_COMPARE_NOISY_H
#define PRT_IMAGE_COMPARE_NOISY_H

#include <stdbool.h>

#include "core/error.h"
#include "image/image.h"

typedef struct prt_noisy_compare {
    long compared;       /* pixels covered in both */
    double rel;          /* signed estimate of the relative RMSE */
    double rel_upper;    /* rel + 2 standard deviations (in squared units) */
    double resolution;   /* sqrt(2 sd / T) */
    double rel_raw;      /* plain relative RMSE sqrt(sum d^2 / sum r^2), noise included */
    double rel_noise;    /* the reference's relative RMS noise sqrt(sum v-hat / T) */
    double sum_b2, sd_b2, sum_t2; /* B, sd(B), T */
} prt_noisy_compare;

/* a: the image under test; ref: the reference's mean; ref_var: the variance
 * of each of its pixel means (RGB; same size); samples: n, per pixel. Errors
 * as prt_image_compare, and T <= 0. */
bool prt_image_compare_noisy(const prt_image *a, const prt_image *ref, const prt_image *ref_var, int samples,
                             prt_noisy_compare *res, prt_error *err);

#endif
