#include "image/compare.h"

#include <math.h>
#include <stdio.h>

static float alpha_of(const prt_image *img, const float *p)
{
    return img->channels >= 4 ? p[3] : 1.0f;
}

static bool check_pair(const prt_image *a, const prt_image *b, const char *name_a,
                       const char *name_b, prt_error *err)
{
    if (a->channels < 3)
        return prt_fail(err, "%s: %d channels; need RGB", name_a, a->channels);
    if (b->channels < 3)
        return prt_fail(err, "%s: %d channels; need RGB", name_b, b->channels);
    if (a->width != b->width || a->height != b->height)
        return prt_fail(err, "%s: %dx%d, but %s is %dx%d; sizes must match", name_a, a->width,
                        a->height, name_b, b->width, b->height);
    const prt_image *imgs[2] = {a, b};
    const char *names[2] = {name_a, name_b};
    for (int k = 0; k < 2; k++) {
        const prt_image *m = imgs[k];
        int ch = m->channels < 4 ? m->channels : 4;
        for (int y = 0; y < m->height; y++)
            for (int x = 0; x < m->width; x++) {
                const float *p = prt_image_pixel(m, x, y);
                for (int c = 0; c < ch; c++)
                    if (!isfinite(p[c]))
                        return prt_fail(err, "%s: pixel (%d, %d) channel %c is %s", names[k], x,
                                        y, "RGBA"[c], isnan(p[c]) ? "NaN" : "infinite");
            }
    }
    return true;
}

static bool compared(const prt_image *a, const prt_image *b, const float *pa, const float *pb)
{
    return alpha_of(a, pa) > PRT_COMPARE_COVERED && alpha_of(b, pb) > PRT_COMPARE_COVERED;
}

bool prt_image_compare(const prt_image *a, const prt_image *b, const char *name_a,
                       const char *name_b, prt_compare_result *res, prt_error *err)
{
    *res = (prt_compare_result){0};
    if (!check_pair(a, b, name_a, name_b, err))
        return false;
    res->total = (long)a->width * a->height;
    double sdd = 0, sbb = 0, peak = 0, maxe = -1;
    for (int y = 0; y < a->height; y++)
        for (int x = 0; x < a->width; x++) {
            const float *pa = prt_image_pixel(a, x, y), *pb = prt_image_pixel(b, x, y);
            if (!compared(a, b, pa, pb))
                continue;
            res->compared++;
            for (int c = 0; c < 3; c++) {
                double d = (double)pa[c] - pb[c];
                sdd += d * d;
                sbb += (double)pb[c] * pb[c];
                peak = fmax(peak, pb[c]);
                if (fabs(d) > maxe) {
                    maxe = fabs(d);
                    res->max_x = x;
                    res->max_y = y;
                    res->max_channel = c;
                }
            }
        }
    if (res->compared == 0)
        return prt_fail(err, "%s, %s: no pixel is covered in both (alpha > %g)", name_a, name_b,
                        PRT_COMPARE_COVERED);
    res->sum_sq_diff = sdd;
    res->sum_sq_ref = sbb;
    res->rel_rmse = sbb > 0 ? sqrt(sdd / sbb) : (sdd > 0 ? INFINITY : 0);
    res->rmse = sqrt(sdd / (3.0 * res->compared));
    res->peak = peak;
    res->psnr = res->rmse > 0 ? 20 * log10(peak / res->rmse) : INFINITY;
    if (peak <= 0 && res->rmse > 0)
        res->psnr = -INFINITY;
    res->max_error = maxe;
    return true;
}

/* Black, blue, magenta, orange, yellow, white: monotone in brightness. */
static void colour_map(double t, float out[3])
{
    static const float stops[6][3] = {{0, 0, 0},    {0.1f, 0.1f, 0.9f}, {0.8f, 0.1f, 0.7f},
                                      {1, 0.5f, 0}, {1, 0.95f, 0.1f},   {1, 1, 1}};
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    double x = t * 5;
    int k = (int)x;
    if (k >= 5)
        k = 4;
    double f = x - k;
    for (int c = 0; c < 3; c++)
        out[c] = (float)(stops[k][c] + f * (stops[k + 1][c] - stops[k][c]));
}

bool prt_image_diff_false_colour(const prt_image *a, const prt_image *b, double scale,
                                 prt_image *out, prt_error *err)
{
    *out = (prt_image){0};
    if (!check_pair(a, b, "A", "B", err))
        return false;
    if (!prt_image_create(out, a->width, a->height, 4, err))
        return false;
    double emax = 0;
    for (int pass = 0; pass < 2; pass++)
        for (int y = 0; y < a->height; y++)
            for (int x = 0; x < a->width; x++) {
                const float *pa = prt_image_pixel(a, x, y), *pb = prt_image_pixel(b, x, y);
                float *po = prt_image_pixel(out, x, y);
                if (!compared(a, b, pa, pb)) {
                    po[0] = po[1] = po[2] = 0.5f;
                    po[3] = 1;
                    continue;
                }
                double e = 0;
                for (int c = 0; c < 3; c++) {
                    double d = (double)pa[c] - pb[c];
                    e += d * d / 3;
                }
                e = sqrt(e);
                if (pass == 0) {
                    emax = fmax(emax, e);
                    continue;
                }
                double s = scale > 0 ? scale : emax;
                colour_map(s > 0 ? e / s : 0, po);
                po[3] = 1;
            }
    return true;
}

bool prt_image_diff_abs(const prt_image *a, const prt_image *b, prt_image *out, prt_error *err)
{
    *out = (prt_image){0};
    if (!check_pair(a, b, "A", "B", err))
        return false;
    if (!prt_image_create(out, a->width, a->height, 4, err))
        return false;
    for (int y = 0; y < a->height; y++)
        for (int x = 0; x < a->width; x++) {
            const float *pa = prt_image_pixel(a, x, y), *pb = prt_image_pixel(b, x, y);
            float *po = prt_image_pixel(out, x, y);
            for (int c = 0; c < 3; c++)
                po[c] = fabsf(pa[c] - pb[c]);
            po[3] = compared(a, b, pa, pb) ? 1.0f : 0.0f;
        }
    return true;
}
