/* prt sky: writes the bundled default environment, an analytic clear sky
 * with a sun, as a float EXR lat-long map (CONVENTIONS.md orientation).
 *
 * The model is deliberately simple and exactly reproducible: a sky whose
 * radiance falls from the horizon to the zenith (bluer upwards), a uniform
 * brownish ground, and a sun disk of angular radius PRT_SKY_SUN_RADIUS_DEG
 * whose radiance is set so that it gives PRT_SKY_SUN_IRRADIANCE at normal
 * incidence: bright enough to cast clear shadows, and a test of ringing. */
#include <math.h>
#include <stdio.h>

#include "app/cli.h"
#include "app/commands.h"
#include "image/envmap.h"
#include "image/image.h"

#define PRT_SKY_SUN_RADIUS_DEG 2.0
#define PRT_SKY_SUN_IRRADIANCE 2.5

static const char usage[] =
    "usage: prt sky -o OUT.exr [--width W] [--sun-elevation DEG] [--sun-azimuth DEG]\n"
    "\n"
    "Writes the analytic sky-with-sun environment map (lat-long, linear float EXR,\n"
    "W x W/2 pixels, default 512). The sun azimuth is measured from +X towards +Z.\n"
    "Defaults: elevation 35, azimuth 120 (in front of and to the left of a camera on +Z,\n"
    "so shadows fall to the right and onto the backdrop). A white Lambertian floor under\n"
    "it has exit radiance about 0.6.\n";

static void sky_radiance(const double d[3], const double sun[3], double sun_cos, double sun_l,
                         double out[3])
{
    if (d[1] < 0) {
        /* Ground: a dim brownish floor seen below the horizon. */
        out[0] = 0.20;
        out[1] = 0.17;
        out[2] = 0.14;
    } else {
        double t = pow(1.0 - d[1], 3.0); /* 1 at the horizon, 0 at the zenith */
        out[0] = 0.12 + 0.33 * t;
        out[1] = 0.22 + 0.25 * t;
        out[2] = 0.48 + 0.02 * t;
    }
    double c = d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2];
    if (c >= sun_cos)
        for (int k = 0; k < 3; k++)
            out[k] += sun_l * (k == 0 ? 1.0 : k == 1 ? 0.95 : 0.85);
}

int prt_cmd_sky(int argc, char **argv)
{
    const char *out_path = NULL;
    int width = 512;
    double elevation = 35, azimuth = 120;
    prt_cli cli = prt_cli_begin("sky", argc, argv, usage);
    while (prt_cli_next(&cli)) {
        if (prt_cli_string(&cli, "-o", &out_path)) {
        } else if (prt_cli_int(&cli, "--width", 8, 16384, &width)) {
        } else if (prt_cli_double(&cli, "--sun-elevation", -90, 90, &elevation)) {
        } else if (prt_cli_double(&cli, "--sun-azimuth", -360, 360, &azimuth)) {
        } else
            prt_cli_unknown(&cli);
    }
    if (cli.status >= 0)
        return cli.status;
    if (!out_path)
        return prt_cli_usage_error(&cli, "-o OUT.exr is required");
    if (width % 2)
        return prt_cli_usage_error(&cli, "--width must be even");

    double el = elevation * M_PI / 180, az = azimuth * M_PI / 180;
    double sun[3] = {cos(el) * cos(az), sin(el), cos(el) * sin(az)};
    double radius = PRT_SKY_SUN_RADIUS_DEG * M_PI / 180;
    double sun_cos = cos(radius);
    double sun_solid_angle = 2 * M_PI * (1 - sun_cos);
    double sun_l = PRT_SKY_SUN_IRRADIANCE / sun_solid_angle;

    prt_image img;
    prt_error err;
    int height = width / 2;
    if (!prt_image_create(&img, width, height, 3, &err))
        return prt_report(&err);
    /* 4x4 supersampling per pixel so the sun's edge is antialiased. */
    const int ss = 4;
    for (int j = 0; j < height; j++)
        for (int i = 0; i < width; i++) {
            double acc[3] = {0, 0, 0};
            for (int sj = 0; sj < ss; sj++)
                for (int si = 0; si < ss; si++) {
                    double u = (i + (si + 0.5) / ss) / width, v = (j + (sj + 0.5) / ss) / height;
                    double d[3], l[3];
                    prt_latlong_to_dir(u, v, d);
                    sky_radiance(d, sun, sun_cos, sun_l, l);
                    for (int k = 0; k < 3; k++)
                        acc[k] += l[k];
                }
            float *p = prt_image_pixel(&img, i, j);
            for (int k = 0; k < 3; k++)
                p[k] = (float)(acc[k] / (ss * ss));
        }
    bool ok = prt_image_write(out_path, &img, &err);
    prt_image_free(&img);
    if (!ok)
        return prt_report(&err);
    return 0;
}
