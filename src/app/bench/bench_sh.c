/* prt bench sh: SH projection throughput and rotation time per order, each
 * against a baseline measured in the same run:
 *  - projection: the separable sum of sh_project.c against the definition,
 *    one basis evaluation per pixel (prt_sh_eval_d at the pixel centre);
 *  - rotation: prt_sh_rotation_build + prt_sh_rotate (tabulated
 *    Ivanic-Ruedenberg constants) against the textbook form of the same
 *    recurrence (u, v, w with their square roots computed per entry, as in the
 *    paper's pseudo-code), plus the float path and apply-only times.
 * Medians of --runs runs; a markdown table on stdout. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/bench/bench.h"
#include "app/cli.h"
#include "core/rotation.h"
#include "core/timer.h"
#include "image/envmap.h"
#include "image/image.h"
#include "sh/sh.h"

static const char usage[] =
    "usage: prt bench sh [--size WxH] [--runs K]\n"
    "\n"
    "Times SH projection of a synthetic WxH lat-long map (default 2048x1024) at\n"
    "orders 2 to 16 against a per-pixel evaluation baseline, and SH rotation of an\n"
    "RGB vector at orders 2 to 10 (matrix build included, and apply only) against\n"
    "the textbook Ivanic-Ruedenberg recurrence. Prints medians of K runs\n"
    "(default 5) as markdown tables.\n";

/* ---- baselines ---------------------------------------------------------- */

static void project_per_pixel(const prt_image *img, int order, double *coeffs)
{
    const int n = order * order;
    memset(coeffs, 0, sizeof(double) * 3 * n);
    for (int j = 0; j < img->height; j++) {
        double dw = prt_latlong_pixel_solid_angle(j, img->width, img->height);
        for (int i = 0; i < img->width; i++) {
            double d[3], y[PRT_SH_MAX_COEFFS];
            prt_latlong_to_dir((i + 0.5) / img->width, (j + 0.5) / img->height, d);
            prt_sh_eval_d(order, d, y);
            const float *p = prt_image_pixel(img, i, j);
            for (int k = 0; k < n; k++) {
                double w = y[k] * dw;
                coeffs[3 * k] += p[0] * w;
                coeffs[3 * k + 1] += p[1] * w;
                coeffs[3 * k + 2] += p[2] * w;
            }
        }
    }
}

/* The textbook recurrence: every entry computes its own u, v, w. */
typedef struct textbook {
    const double *r1;   /* 3x3, centred indices -1..1 */
    const double *prev; /* band l - 1 */
    int l;
} textbook;

static double tb_r1(const textbook *t, int i, int j) { return t->r1[(i + 1) * 3 + (j + 1)]; }
static double tb_prev(const textbook *t, int a, int b)
{
    int n = 2 * t->l - 1;
    return t->prev[(a + t->l - 1) * n + (b + t->l - 1)];
}
static double tb_p(const textbook *t, int i, int a, int b)
{
    int l = t->l;
    if (b == l)
        return tb_r1(t, i, 1) * tb_prev(t, a, l - 1) - tb_r1(t, i, -1) * tb_prev(t, a, -l + 1);
    if (b == -l)
        return tb_r1(t, i, 1) * tb_prev(t, a, -l + 1) + tb_r1(t, i, -1) * tb_prev(t, a, l - 1);
    return tb_r1(t, i, 0) * tb_prev(t, a, b);
}
static double tb_u(const textbook *t, int m, int n) { return tb_p(t, 0, m, n); }
static double tb_v(const textbook *t, int m, int n)
{
    if (m == 0)
        return tb_p(t, 1, 1, n) + tb_p(t, -1, -1, n);
    if (m > 0)
        return tb_p(t, 1, m - 1, n) * sqrt(1.0 + (m == 1)) - tb_p(t, -1, -m + 1, n) * (1 - (m == 1));
    return tb_p(t, 1, m + 1, n) * (1 - (m == -1)) + tb_p(t, -1, -m - 1, n) * sqrt(1.0 + (m == -1));
}
static double tb_w(const textbook *t, int m, int n)
{
    if (m > 0)
        return tb_p(t, 1, m + 1, n) + tb_p(t, -1, -m - 1, n);
    return tb_p(t, 1, m - 1, n) - tb_p(t, -1, -m + 1, n);
}

static void rotation_build_textbook(int order, const double r[9], double *blocks)
{
    static const int axis[3] = {1, 2, 0};
    blocks[0] = 1;
    if (order < 2)
        return;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            blocks[1 + 3 * i + j] = r[3 * axis[i] + axis[j]];
    for (int l = 2; l < order; l++) {
        textbook t = {blocks + 1, blocks + prt_sh_rotation_offset(l - 1), l};
        double *out = blocks + prt_sh_rotation_offset(l);
        for (int m = -l; m <= l; m++)
            for (int n = -l; n <= l; n++) {
                int am = abs(m);
                double d = m == 0, denom = abs(n) < l ? (l + n) * (l - n) : (2 * l) * (2 * l - 1);
                double u = sqrt((l + m) * (l - m) / denom);
                double v = 0.5 * sqrt((1 + d) * (l + am - 1) * (l + am) / denom) * (1 - 2 * d);
                double w = -0.5 * sqrt((l - am - 1) * (l - am) / denom) * (1 - d);
                double s = 0;
                if (u != 0)
                    s += u * tb_u(&t, m, n);
                if (v != 0)
                    s += v * tb_v(&t, m, n);
                if (w != 0)
                    s += w * tb_w(&t, m, n);
                out[(m + l) * (2 * l + 1) + n + l] = s;
            }
    }
}

/* ---- timing ------------------------------------------------------------- */

static volatile double sink; /* keeps results alive */

typedef enum rot_kind { ROT_BUILD_APPLY, ROT_APPLY, ROT_FLOAT, ROT_TEXTBOOK } rot_kind;

/* Microseconds per call of one rotation variant: the median over 5 x runs
 * short runs (~1 ms each, so that most runs are not preempted on a busy
 * machine) of the mean time per call. */
static double time_rotation(rot_kind kind, int order, int runs)
{
    runs = runs * 5 > 64 ? 64 : runs * 5;
    static double blocks[PRT_SH_ROTATION_MAX_SIZE];
    static float fblocks[PRT_SH_ROTATION_MAX_SIZE];
    double in[3 * PRT_SH_MAX_COEFFS], out[3 * PRT_SH_MAX_COEFFS];
    float fin[3 * PRT_SH_MAX_COEFFS], fout[3 * PRT_SH_MAX_COEFFS];
    for (int i = 0; i < 3 * order * order; i++) {
        in[i] = 1.0 / (i + 1);
        fin[i] = (float)in[i];
    }
    double axis[3] = {0.3, -0.5, 0.8}, r[9];
    prt_rot_axis_angle(axis, 37, r);
    prt_sh_rotation_build(order, r, blocks);
    double times[64];
    int iters = 1;
    for (int run = -1; run < runs; run++) { /* run -1 calibrates the count */
        double t0 = prt_now_seconds();
        for (int k = 0; k < iters; k++) {
            r[0] += 1e-17; /* defeat hoisting; the change is below rounding */
            switch (kind) {
            case ROT_BUILD_APPLY:
                prt_sh_rotation_build(order, r, blocks);
                prt_sh_rotate(order, blocks, in, out, 3);
                break;
            case ROT_APPLY:
                prt_sh_rotate(order, blocks, in, out, 3);
                in[0] = out[0];
                break;
            case ROT_FLOAT:
                prt_sh_rotation_build_f(order, r, fblocks);
                prt_sh_rotate_f(order, fblocks, fin, fout, 3);
                out[0] = fout[0];
                break;
            case ROT_TEXTBOOK:
                rotation_build_textbook(order, r, blocks);
                prt_sh_rotate(order, blocks, in, out, 3);
                break;
            }
            sink = out[0];
        }
        double dt = prt_now_seconds() - t0;
        if (run < 0) {
            /* One call at first; then enough calls for ~1 ms per run. */
            if (iters == 1) {
                iters = 1000;
                run = -2;
            } else {
                iters = (int)fmin(1e7, fmax(1, 1e-3 / (dt / iters)));
            }
            continue;
        }
        times[run] = dt / iters * 1e6;
    }
    return prt_median(times, runs);
}

/* Parses "WxH". */
static bool parse_size(const char *s, int *w, int *h)
{
    char *end;
    long a = strtol(s, &end, 10);
    if (end == s || (*end != 'x' && *end != 'X'))
        return false;
    const char *p = end + 1;
    long b = strtol(p, &end, 10);
    if (end == p || *end != '\0' || a < 2 || b < 1 || a > 65536 || b > 32768)
        return false;
    *w = (int)a;
    *h = (int)b;
    return true;
}

int prt_bench_sh(int argc, char **argv)
{
    const char *size = NULL;
    int runs = 5, width = 2048, height = 1024;
    prt_cli cli = prt_cli_begin("bench sh", argc, argv, usage);
    while (prt_cli_next(&cli)) {
        if (prt_cli_string(&cli, "--size", &size)) {
        } else if (prt_cli_int(&cli, "--runs", 1, 64, &runs)) {
        } else
            prt_cli_unknown(&cli);
    }
    if (cli.status >= 0)
        return cli.status;
    if (size && !parse_size(size, &width, &height))
        return prt_cli_usage_error(&cli, "--size expects WxH (2..65536 x 1..32768), got '%s'", size);

    prt_image img;
    prt_error err;
    if (!prt_image_create(&img, width, height, 3, &err))
        return prt_report(&err);
    /* Smooth positive content with some texture; speed does not depend on it. */
    for (int j = 0; j < height; j++)
        for (int i = 0; i < width; i++) {
            float *p = prt_image_pixel(&img, i, j);
            double u = (i + 0.5) / width, v = (j + 0.5) / height;
            p[0] = (float)(1 + 0.5 * sin(6.28 * 3 * u) * sin(3.14 * 5 * v));
            p[1] = (float)(1 + 0.25 * cos(6.28 * 7 * u + v));
            p[2] = (float)(0.5 + v);
        }

    const double mpix = (double)width * height * 1e-6;
    printf("## prt bench sh: %dx%d map, median of %d runs\n\n", width, height, runs);
    printf("Projection (RGB, all pixels, exact solid angles). Baseline: one prt_sh_eval_d per pixel centre.\n\n");
    printf("| order | separable (ms) | Mpixel/s | per-pixel baseline (ms) | speed-up | max rel. diff |\n");
    printf("|------:|---------------:|---------:|------------------------:|---------:|--------------:|\n");
    static const int orders[] = {2, 3, 4, 6, 8, 10, 16};
    for (unsigned o = 0; o < sizeof orders / sizeof orders[0]; o++) {
        int order = orders[o];
        double times[64], c[3 * PRT_SH_MAX_COEFFS], b[3 * PRT_SH_MAX_COEFFS];
        for (int r = 0; r < runs; r++) {
            double t0 = prt_now_seconds();
            prt_sh_project_latlong(&img, order, c);
            times[r] = prt_now_seconds() - t0;
        }
        double fast = prt_median(times, runs);
        if (order == 3 || order == 10) {
            /* The baseline is slow: at most 3 runs. */
            int br = runs < 3 ? runs : 3;
            for (int r = 0; r < br; r++) {
                double t0 = prt_now_seconds();
                project_per_pixel(&img, order, b);
                times[r] = prt_now_seconds() - t0;
            }
            double slow = prt_median(times, br), diff = 0;
            for (int k = 0; k < 3 * order * order; k++)
                diff = fmax(diff, fabs(c[k] - b[k]) / fabs(b[k % 3])); /* relative to L_00 */
            printf("| %d | %.2f | %.0f | %.1f | %.0fx | %.1e |\n", order, fast * 1e3, mpix / fast, slow * 1e3,
                   slow / fast, diff);
        } else {
            printf("| %d | %.2f | %.0f | | | |\n", order, fast * 1e3, mpix / fast);
        }
    }
    prt_image_free(&img);

    printf("\nRotation of an RGB coefficient vector (microseconds per call, median of %d runs of ~1 ms).\n"
           "Baseline: the textbook Ivanic-Ruedenberg recurrence (u, v, w and their square roots per\n"
           "entry), same apply.\n\n", runs * 5 > 64 ? 64 : runs * 5);
    printf("| order | build + rotate | rotate only | float build + rotate | textbook build + rotate | speed-up |\n");
    printf("|------:|---------------:|------------:|---------------------:|------------------------:|---------:|\n");
    for (int order = 2; order <= 10; order++) {
        double ba = time_rotation(ROT_BUILD_APPLY, order, runs);
        double ap = time_rotation(ROT_APPLY, order, runs);
        double fl = time_rotation(ROT_FLOAT, order, runs);
        double tb = time_rotation(ROT_TEXTBOOK, order, runs);
        printf("| %d | %.3f | %.3f | %.3f | %.3f | %.1fx |\n", order, ba, ap, fl, tb, tb / ba);
    }
    return 0;
}
