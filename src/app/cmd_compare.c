/* prt compare: error metrics between an image and a reference (image/compare.h). */
#include <math.h>
#include <stdio.h>

#include "app/app_util.h"
#include "app/cli.h"
#include "app/commands.h"
#include "image/compare.h"
#include "image/image.h"

static const char usage[] =
    "usage: prt compare A.exr B.exr [--diff OUT.png|OUT.exr] [--diff-scale E] [--json]\n"
    "                   [--threshold REL]\n"
    "\n"
    "Compares image A against the reference B over the pixels covered in both\n"
    "(alpha > 0.999 in both; a missing alpha channel counts as covered):\n"
    "  relative RMSE  sqrt(sum |a - b|^2 / sum |b|^2) over those pixels and RGB\n"
    "  RMSE           sqrt(sum |a - b|^2 / (3 n))\n"
    "  PSNR           10 log10(peak^2 / RMSE^2), peak = max RGB value of B there\n"
    "  max error      max |a - b| over those pixels and channels, and where\n"
    "--diff writes a difference image: PNG in false colour (black, blue, magenta,\n"
    "  orange, yellow, white up to --diff-scale, default the largest error; grey\n"
    "  where not compared), EXR as |a - b| per channel with alpha = compared.\n"
    "--threshold REL: exit status 1 when the relative RMSE exceeds REL.\n"
    "--json prints one JSON object instead of the text report.\n";

static void json_number(const char *key, double v, const char *sep)
{
    if (isfinite(v))
        printf("\"%s\": %.9g%s", key, v, sep);
    else
        printf("\"%s\": null%s", key, sep); /* JSON has no infinity */
}

int prt_cmd_compare(int argc, char **argv)
{
    const char *paths[2] = {NULL, NULL}, *diff_path = NULL;
    int npaths = 0;
    bool json = false;
    double diff_scale = 0, threshold = -1;
    prt_cli cli = prt_cli_begin("compare", argc, argv, usage);
    while (prt_cli_next(&cli)) {
        if (prt_cli_flag(&cli, "--json")) {
            json = true;
        } else if (prt_cli_string(&cli, "--diff", &diff_path)) {
        } else if (prt_cli_double(&cli, "--diff-scale", 0, 1e30, &diff_scale)) {
        } else if (prt_cli_double(&cli, "--threshold", 0, 1e30, &threshold)) {
        } else if (prt_cli_positional_list(&cli, paths, &npaths, 2)) {
        } else
            prt_cli_unknown(&cli);
    }
    if (cli.status >= 0)
        return cli.status;
    if (npaths != 2)
        return prt_cli_usage_error(&cli, "expected two images, A and the reference B");
    if (diff_path && !prt_has_suffix_nocase(diff_path, ".png") && !prt_has_suffix_nocase(diff_path, ".exr"))
        return prt_cli_usage_error(&cli, "--diff must name a .png or .exr file");

    prt_image a = {0}, b = {0};
    prt_error err;
    if (!prt_image_read(paths[0], 4, &a, &err))
        return prt_report(&err);
    if (!prt_image_read(paths[1], 4, &b, &err)) {
        prt_image_free(&a);
        return prt_report(&err);
    }
    prt_compare_result r;
    int status = 0;
    if (!prt_image_compare(&a, &b, paths[0], paths[1], &r, &err)) {
        status = prt_report(&err);
        goto done;
    }
    if (diff_path) {
        prt_image d;
        bool ok = prt_has_suffix_nocase(diff_path, ".png")
                      ? prt_image_diff_false_colour(&a, &b, diff_scale, &d, &err)
                      : prt_image_diff_abs(&a, &b, &d, &err);
        ok = ok && prt_image_write(diff_path, &d, &err);
        prt_image_free(&d);
        if (!ok) {
            status = prt_report(&err);
            goto done;
        }
    }
    if (json) {
        printf("{\"a\": ");
        prt_json_string(paths[0]);
        printf(", \"b\": ");
        prt_json_string(paths[1]);
        printf(", \"width\": %d, \"height\": %d, ", a.width, a.height);
        printf("\"compared\": %ld, \"total\": %ld, ", r.compared, r.total);
        json_number("rel_rmse", r.rel_rmse, ", ");
        json_number("rmse", r.rmse, ", ");
        json_number("psnr", r.psnr, ", ");
        json_number("peak", r.peak, ", ");
        json_number("max_error", r.max_error, ", ");
        printf("\"max_at\": [%d, %d, %d]}\n", r.max_x, r.max_y, r.max_channel);
    } else {
        printf("compared      %ld of %ld pixels (alpha > %g in both)\n", r.compared, r.total,
               PRT_COMPARE_COVERED);
        printf("relative RMSE %.6g\n", r.rel_rmse);
        printf("RMSE          %.6g\n", r.rmse);
        printf("PSNR          %.2f dB (peak %.6g = max of B)\n", r.psnr, r.peak);
        printf("max error     %.6g at pixel (%d, %d) channel %c\n", r.max_error, r.max_x,
               r.max_y, "RGB"[r.max_channel]);
    }
    if (threshold >= 0 && !(r.rel_rmse <= threshold)) {
        fprintf(stderr, "prt: %s: relative RMSE %.6g against %s exceeds --threshold %g\n",
                paths[0], r.rel_rmse, paths[1], threshold);
        status = 1;
    }
done:
    prt_image_free(&a);
    prt_image_free(&b);
    return status;
}
