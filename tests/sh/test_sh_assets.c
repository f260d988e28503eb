/* Every environment map under ../shared/assets/env projects without error.
 *
 * usage: test_sh_assets SUBDIR      maps in env/SUBDIR
 *        test_sh_assets --others A B ...  maps in every env/ subdirectory not named
 * (meson runs one test per subdirectory, so each stays well under 20 s, and one
 * for the rest, so a new folder is never skipped silently).
 *
 * Checks per map, at order 10: it loads (prt_envmap_load), the coefficients
 * are finite, L_00 > 0, and each band's energy obeys the Cauchy-Schwarz bound
 * sum_m L_lm^2 <= (2l + 1) L_00^2 (from the addition theorem, for L >= 0), which
 * a wrong solid angle or basis normalisation would break on real maps.
 * debevec/grace_latlong.hdr is also checked against Ramamoorthi and Hanrahan
 * (2001), Table 1 "Grace Cathedral": their frame is ours rotated by 90 degrees
 * about +y (all 27 published values match in that frame), and their
 * radiance scale differs (about 12.75 times ours), so we fit one scale
 * by least squares and allow 0.01 per value (they print 2 decimals; the
 * lat-long file is a resampling of their light probe). */
#include <dirent.h>
#include <string.h>
#include <strings.h>

#include "core/error.h"
#include "core/rotation.h"
#include "image/envmap.h"
#include "sh/sh.h"
#include "test.h"

static bool is_map(const char *name)
{
    const char *dot = strrchr(name, '.');
    return dot && (strcasecmp(dot, ".hdr") == 0 || strcasecmp(dot, ".exr") == 0 || strcasecmp(dot, ".pfm") == 0);
}

static const double rh2001_grace[9][3] = {
    {.79, .44, .54},    {.39, .35, .60},  {-.34, -.18, -.27}, {-.29, -.06, .01}, {-.11, -.05, -.12},
    {-.26, -.22, -.47}, {-.16, -.09, -.15}, {.56, .21, .14},  {.21, -.05, -.30}};

static void check_grace(const double *c)
{
    double axis[3] = {0, 1, 0}, r[9], blocks[PRT_SH_ROTATION_MAX_SIZE], rc[27];
    prt_rot_axis_angle(axis, 90, r);
    prt_sh_rotation_build(3, r, blocks);
    prt_sh_rotate(3, blocks, c, rc, 3);
    double num = 0, den = 0;
    for (int i = 0; i < 27; i++) {
        num += rc[i] * rh2001_grace[i / 3][i % 3];
        den += rc[i] * rc[i];
    }
    double scale = num / den;
    for (int i = 0; i < 27; i++)
        CHECK_NEAR(rc[i] * scale, rh2001_grace[i / 3][i % 3], 0.01, "grace vs Ramamoorthi-Hanrahan 2001");
    printf("grace: matches RH2001 with scale 1/%.4g\n", 1 / scale);
}

static int project_dir(const char *env, const char *sub)
{
    char dir[4096];
    snprintf(dir, sizeof dir, "%s/%s", env, sub);
    DIR *d = opendir(dir);
    CHECK(d != NULL, "cannot list %s", dir);
    if (!d)
        return 0;
    int count = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (!is_map(e->d_name))
            continue;
        char path[8192];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        prt_image img;
        prt_error err;
        bool ok = prt_envmap_load(path, &img, &err);
        CHECK(ok, "%s", err.message);
        if (!ok)
            continue;
        double c[300];
        prt_sh_project_latlong(&img, 10, c);
        prt_image_free(&img);
        count++;
        for (int ch = 0; ch < 3; ch++) {
            CHECK(c[ch] > 0, "%s: L_00[%d] = %g", path, ch, c[ch]);
            for (int l = 0; l < 10; l++) {
                double e2 = 0;
                for (int i = l * l; i < (l + 1) * (l + 1); i++) {
                    CHECK(isfinite(c[3 * i + ch]), "%s: coefficient %d is not finite", path, i);
                    e2 += c[3 * i + ch] * c[3 * i + ch];
                }
                CHECK(e2 <= (2 * l + 1) * c[ch] * c[ch] * (1 + 1e-12), "%s: band %d energy %g > bound %g",
                      path, l, e2, (2 * l + 1) * c[ch] * c[ch]);
            }
        }
        if (strcmp(sub, "debevec") == 0 && strcmp(e->d_name, "grace_latlong.hdr") == 0)
            check_grace(c);
        printf("%s: ok\n", path);
    }
    closedir(d);
    return count;
}

int main(int argc, char **argv)
{
    prt_set_quiet(true); /* some maps have negative texels: a warning, not a failure */
    const char *env = prt_test_asset("env");
    if (argc >= 2 && strcmp(argv[1], "--others") == 0) {
        DIR *d = opendir(env);
        CHECK(d != NULL, "cannot list %s", env);
        struct dirent *e;
        while (d && (e = readdir(d))) {
            if (e->d_name[0] == '.')
                continue;
            bool named = false;
            for (int k = 2; k < argc; k++)
                named = named || strcmp(argv[k], e->d_name) == 0;
            char sub[4096];
            snprintf(sub, sizeof sub, "%s/%s", env, e->d_name);
            DIR *s = opendir(sub);
            if (s) {
                closedir(s);
                if (!named)
                    project_dir(env, e->d_name);
            } else if (is_map(e->d_name)) {
                CHECK(false, "%s: a map directly in env/ is not covered", e->d_name);
            }
        }
        if (d)
            closedir(d);
    } else if (argc == 2) {
        int n = project_dir(env, argv[1]);
        CHECK(n > 0, "no maps in env/%s", argv[1]);
    } else {
        fprintf(stderr, "usage: test_sh_assets SUBDIR | --others NAMED...\n");
        return 2;
    }
    return prt_test_end("test_sh_assets");
}
