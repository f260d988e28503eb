/* prt project: SH coefficients of a lat-long environment map
 * (CONVENTIONS.md: L_i = integral L(w) Y_i(w) dw per linear RGB channel). */
#include <stdio.h>

#include "app/cli.h"
#include "app/commands.h"
#include "core/rotation.h"
#include "image/envmap.h"
#include "image/image.h"
#include "sh/sh.h"

static const char usage[] =
    "usage: prt project ENV [--order N] [--rotate AX,AY,AZ,DEG] [--window none|hann|lanczos] [--json]\n"
    "\n"
    "Prints the spherical-harmonic coefficients L_i = integral L(w) Y_i(w) dw of a\n"
    "lat-long environment map (.hdr, .exr, .pfm), per linear RGB channel, in index\n"
    "order i = l(l+1) + m (real orthonormal SH, polar axis +z, no Condon-Shortley\n"
    "phase; see CONVENTIONS.md). Pixels are sampled at their centres and weighted\n"
    "by their exact solid angle.\n"
    "\n"
    "  --order N     bands 0..N-1, N^2 coefficients (1 to 16, default 3)\n"
    "  --rotate R    rotate the environment by axis-angle AX,AY,AZ,DEG (right-handed,\n"
    "                degrees): the result is the projection of L'(w) = L(R^-1 w)\n"
    "  --window W    taper band l against ringing: none (default), hann\n"
    "                ((1 + cos(pi l / N)) / 2) or lanczos (sin(x) / x, x = pi l / N)\n"
    "  --json        print {\"order\": N, \"coefficients\": [[r, g, b], ...]}\n"
    "\n"
    "NaN or infinite texels are an error; negative texels are clamped to 0 and a\n"
    "map that is not 2:1 is used as it is, both with a warning on stderr.\n";

int prt_cmd_project(int argc, char **argv)
{
    const char *path = NULL, *rotate = NULL, *window_name = NULL;
    int order = 3;
    bool json = false;
    prt_cli cli = prt_cli_begin("project", argc, argv, usage);
    while (prt_cli_next(&cli)) {
        if (prt_cli_flag(&cli, "--json")) {
            json = true;
        } else if (prt_cli_int(&cli, "--order", 1, PRT_SH_MAX_ORDER, &order)) {
        } else if (prt_cli_string(&cli, "--rotate", &rotate)) {
        } else if (prt_cli_string(&cli, "--window", &window_name)) {
        } else if (prt_cli_positional(&cli, &path)) {
        } else
            prt_cli_unknown(&cli);
    }
    if (cli.status >= 0)
        return cli.status;
    if (!path)
        return prt_cli_usage_error(&cli, "an environment map ENV is required");
    prt_error err;
    double r[9];
    if (rotate && !prt_rot_parse(rotate, "--rotate", r, &err))
        return prt_cli_usage_error(&cli, "%s", err.message);
    prt_sh_window window = PRT_SH_WINDOW_NONE;
    if (window_name) {
        int w = prt_sh_window_parse(window_name);
        if (w < 0)
            return prt_cli_usage_error(&cli, "--window must be none, hann or lanczos, got '%s'", window_name);
        window = (prt_sh_window)w;
    }

    prt_image img;
    if (!prt_envmap_load(path, &img, &err))
        return prt_report(&err);
    double coeffs[3 * PRT_SH_MAX_COEFFS];
    prt_sh_project_latlong(&img, order, coeffs);
    int width = img.width, height = img.height;
    prt_image_free(&img);
    if (rotate) {
        static double blocks[PRT_SH_ROTATION_MAX_SIZE];
        double rotated[3 * PRT_SH_MAX_COEFFS];
        prt_sh_rotation_build(order, r, blocks);
        prt_sh_rotate(order, blocks, coeffs, rotated, 3);
        for (int i = 0; i < 3 * order * order; i++)
            coeffs[i] = rotated[i];
    }
    prt_sh_apply_window(window, order, coeffs, 3);

    const int n = order * order;
    if (json) {
        /* %.9g: every float digit; the values are sums in double. */
        printf("{\"order\": %d, \"coefficients\": [", order);
        for (int i = 0; i < n; i++)
            printf("%s[%.9g, %.9g, %.9g]", i ? ", " : "", coeffs[3 * i], coeffs[3 * i + 1], coeffs[3 * i + 2]);
        printf("]}\n");
    } else {
        printf("# %s: %dx%d, order %d (%d coefficient%s per channel), window %s%s%s\n", path, width, height,
               order, n, n == 1 ? "" : "s", prt_sh_window_name(window), rotate ? ", rotated by " : "",
               rotate ? rotate : "");
        printf("%5s %3s %4s %16s %16s %16s\n", "index", "l", "m", "r", "g", "b");
        for (int l = 0; l < order; l++)
            for (int m = -l; m <= l; m++) {
                int i = prt_sh_index(l, m);
                printf("%5d %3d %4d %16.9g %16.9g %16.9g\n", i, l, m, coeffs[3 * i], coeffs[3 * i + 1],
                       coeffs[3 * i + 2]);
            }
    }
    return 0;
}
