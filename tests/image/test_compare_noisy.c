/* image/compare_noisy: the noise-corrected relative RMSE against a noisy
 * reference, on synthetic images whose truth is known. A = t (1 + delta):
 * true relative RMSE |delta|; the reference R = t + e, e normal with the
 * variance the test passes as ref_var. Over many trials:
 *  - the estimate is unbiased in squared units (mean of B / T = delta^2);
 *  - its stated sd is its actual spread (the z-scores have variance ~1);
 *  - the 2 sd upper bound covers the truth in ~97.7% of trials;
 *  - a reference noisier than the limit leaves a resolution above it
 *    (a measurement that must fail as unresolved), a quiet one below. */
#include <stdint.h>

#include "image/compare_noisy.h"
#include "test.h"

static double gauss(uint64_t *s)
{
    double u[2];
    for (int k = 0; k < 2; k++) {
        *s = *s * 6364136223846793005ull + 1442695040888963407ull;
        u[k] = ((*s >> 11) + 0.5) / 9007199254740992.0;
    }
    return sqrt(-2 * log(u[0])) * cos(2 * M_PI * u[1]);
}

/* One trial: a W x W object (alpha 1) of smooth truth; relative noise nu per pixel. */
static void trial(double delta, double nu, uint64_t *seed, prt_noisy_compare *out)
{
    const int w = 48;
    prt_image a, r, v;
    prt_error err;
    prt_image_create(&a, w, w, 4, &err);
    prt_image_create(&r, w, w, 4, &err);
    prt_image_create(&v, w, w, 4, &err);
    for (int i = 0; i < w * w; i++)
        for (int c = 0; c < 4; c++) {
            double t = c == 3 ? 1 : 0.2 + 0.8 * (i % w) / w + 0.1 * c;
            double sd = nu * t;
            a.pixels[4 * i + c] = (float)(c == 3 ? 1 : t * (1 + delta * ((i + c) % 2 ? 1 : -1)));
            r.pixels[4 * i + c] = (float)(c == 3 ? 1 : t + sd * gauss(seed));
            v.pixels[4 * i + c] = (float)(c == 3 ? 0 : sd * sd);
        }
    CHECK(prt_image_compare_noisy(&a, &r, &v, 1024, out, &err), "compare: %s", err.message);
    prt_image_free(&a);
    prt_image_free(&r);
    prt_image_free(&v);
}

int main(void)
{
    uint64_t seed = 12345;
    const double delta = 0.01;
    const int trials = 400;
    double mean = 0, z2 = 0;
    int covered = 0;
    for (int k = 0; k < trials; k++) {
        prt_noisy_compare c;
        trial(delta, 0.05, &seed, &c);
        mean += c.sum_b2 / c.sum_t2 / trials;
        double z = (c.sum_b2 - delta * delta * c.sum_t2) / c.sd_b2;
        z2 += z * z / trials;
        covered += c.rel_upper >= delta;
    }
    printf("delta %.3f, reference noise 5%%: mean B/T %.4g (want %.4g), var z %.3f, 2 sd bound covers %d of %d\n",
           delta, mean, delta * delta, z2, covered, trials);
    /* sd of the mean over 400 trials: sd(B/T) / 20, about 2e-6 here. */
    CHECK(fabs(mean - delta * delta) < 1e-5, "unbiased: mean B / T %.4g, want %.4g", mean, delta * delta);
    /* var z of 400 normal z-scores: 1 +- 0.07 (3 sd: 0.21). */
    CHECK(fabs(z2 - 1) < 0.25, "stated sd is the actual spread: var z %.3f", z2);
    /* 97.7% of 400 = 391, binomial sd 3. */
    CHECK(covered >= 380, "the 2 sd upper bound covers the truth: %d of %d", covered, trials);

    prt_noisy_compare quiet, noisy;
    trial(0, 0.01, &seed, &quiet);
    trial(0, 0.5, &seed, &noisy);
    printf("resolution at 1%% noise %.4f, at 50%% noise %.4f\n", quiet.resolution, noisy.resolution);
    CHECK(quiet.resolution < 0.005, "a quiet reference resolves 1%%: %.4f", quiet.resolution);
    CHECK(noisy.resolution > 0.01, "a noisy one does not: %.4f", noisy.resolution);
    return prt_test_end("test_compare_noisy");
}
