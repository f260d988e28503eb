/* `prt render` end to end, through the executable ($PRT_EXE): a sphere .prt
 * (written with prt_file_write) under a constant environment gives an RGBA
 * float EXR of the albedo where covered (alpha 1) and the environment
 * (alpha 0) elsewhere, plus a PNG preview; usage errors exit 2; a missing
 * Vulkan driver (VK_ICD_FILENAMES pointing nowhere) exits 1 with one line
 * "prt: ..."; a missing file names it, and so does a file the renderer
 * cannot take (order 9). */
#include <sys/wait.h>

#include "core/fileio.h"
#include "gpu/gpu_test.h"

static int run(const char *cmd)
{
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static int count_lines(const char *path)
{
    FILE *f = fopen(path, "r");
    if (!f)
        return -1;
    int n = 0, c;
    while ((c = fgetc(f)) != EOF)
        n += c == '\n';
    fclose(f);
    return n;
}

static void first_line(const char *path, char *line, size_t n)
{
    line[0] = '\0';
    FILE *f = fopen(path, "r");
    if (f) {
        if (!fgets(line, (int)n, f))
            line[0] = '\0';
        fclose(f);
    }
}

int main(void)
{
    prt_gpu gpu;
    prt_test_gpu_open(&gpu); /* skip (77) or fail here when there is no device */
    prt_test_gpu_close(&gpu);
    const char *exe = getenv("PRT_EXE");
    CHECK(exe != NULL, "PRT_EXE is set");
    if (!exe)
        return prt_test_end("test_render_cli");
    prt_error err;
    prt_file f;
    prt_test_sphere_params sp = {.order = 3, .channels = 1, .nlat = 24, .nlon = 48, .rho_d = 0.25f};
    prt_test_sphere(&f, &sp);
    const char *prt = prt_test_tmp("cli_sphere.prt"), *env = prt_test_tmp("cli_const.exr");
    const char *out = prt_test_tmp("cli_out.exr"), *png = prt_test_tmp("cli_out.png");
    const char *log = prt_test_tmp("cli_render_err.txt");
    CHECK(prt_file_write(prt, &f, NULL, &err), "write .prt: %s", err.message);
    prt_test_file_free(&f);
    prt_image img;
    prt_image_create(&img, 256, 128, 3, &err);
    for (int k = 0; k < 256 * 128 * 3; k++)
        img.pixels[k] = 2.0f;
    CHECK(prt_image_write(env, &img, &err), "write env: %s", err.message);
    prt_image_free(&img);

    char cmd[8192];
    remove(out);
    snprintf(cmd, sizeof cmd, "'%s' render '%s' --env '%s' -o '%s' --width 40 --height 30 --png '%s' 2>'%s'", exe,
             prt, env, out, png, log);
    CHECK(run(cmd) == 0, "render exits 0 (see %s)", log);
    CHECK(prt_image_read(out, 0, &img, &err), "read result: %s", err.message);
    if (img.pixels) {
        CHECK(img.width == 40 && img.height == 30 && img.channels == 4, "40x30 RGBA, got %dx%dx%d", img.width,
              img.height, img.channels);
        long covered = 0, bad = 0;
        for (long p = 0; p < (long)img.width * img.height && img.channels == 4; p++) {
            const float *px = img.pixels + 4 * p;
            /* albedo 0.25 x irradiance/pi of L = 2 -> 0.5; background 2. The
             * projection samples pixel centres, so a constant map keeps a
             * band-2 residue of order (pi / H)^2 / 10: 1e-4 at H = 128. */
            float want = px[3] == 1.0f ? 0.5f : 2.0f;
            covered += px[3] == 1.0f;
            bad += fabsf(px[0] - want) > 1e-4f * want || (px[3] != 0.0f && px[3] != 1.0f);
        }
        CHECK(covered > 50, "sphere covers %ld pixels", covered);
        CHECK(bad == 0, "%ld pixels off (albedo x light = 0.5, background 2)", bad);
        prt_image_free(&img);
    }
    CHECK(prt_file_exists(png), "PNG preview written");

    /* Usage errors: exit 2, one line. */
    snprintf(cmd, sizeof cmd, "'%s' render '%s' -o '%s' 2>'%s'", exe, prt, out, log);
    CHECK(run(cmd) == 2, "missing --env is a usage error");
    CHECK(count_lines(log) == 1, "one line");
    snprintf(cmd, sizeof cmd, "'%s' render '%s' --env '%s' -o '%s' --rotate-env 0,0,0,10 2>'%s'", exe, prt, env, out,
             log);
    CHECK(run(cmd) == 2, "zero rotation axis is a usage error");
    snprintf(cmd, sizeof cmd, "'%s' render '%s' --env '%s' -o '%s' --policy bogus 2>'%s'", exe, prt, env, out, log);
    CHECK(run(cmd) == 2, "unknown policy is a usage error");
    snprintf(cmd, sizeof cmd, "'%s' render '%s' --env '%s' -o '%s' --policy shadowed 2>'%s'", exe, prt, env, out, log);
    CHECK(run(cmd) == 1, "a policy the file lacks is a runtime error");
    /* Missing input: exit 1, names the file. */
    snprintf(cmd, sizeof cmd, "'%s' render '%s.missing' --env '%s' -o '%s' 2>'%s'", exe, prt, env, out, log);
    CHECK(run(cmd) == 1, "missing .prt exits 1");
    /* A file the renderer cannot take (order 9; it renders 1 to 8): one
     * line naming the file, exit 1. */
    prt_test_sphere_params sp9 = {.order = 9, .channels = 1, .nlat = 6, .nlon = 8, .rho_d = 0.25f};
    prt_test_sphere(&f, &sp9);
    const char *prt9 = prt_test_tmp("cli_sphere_order9.prt");
    CHECK(prt_file_write(prt9, &f, NULL, &err), "write order-9 .prt: %s", err.message);
    prt_test_file_free(&f);
    snprintf(cmd, sizeof cmd, "'%s' render '%s' --env '%s' -o '%s' 2>'%s'", exe, prt9, env, out, log);
    CHECK(run(cmd) == 1, "an order-9 file exits 1");
    CHECK(count_lines(log) == 1, "order 9: one line on stderr (%d)", count_lines(log));
    char line[1024];
    first_line(log, line, sizeof line);
    CHECK(strncmp(line, "prt: ", 5) == 0 && strstr(line, prt9) && strstr(line, "orders up to 8"),
          "order 9: the message names the file: %s", line);
    /* No Vulkan driver at all: one clear line, exit 1. */
    snprintf(cmd, sizeof cmd, "PRT_VALIDATION=0 VK_ICD_FILENAMES=/nonexistent.json VK_DRIVER_FILES=/nonexistent.json '%s' render '%s' "
             "--env '%s' -o '%s' 2>'%s'", exe, prt, env, out, log);
    CHECK(run(cmd) == 1, "no driver exits 1");
    CHECK(count_lines(log) == 1, "no driver: one line on stderr (%d)", count_lines(log));
    first_line(log, line, sizeof line);
    CHECK(strncmp(line, "prt: ", 5) == 0 && strstr(line, "Vulkan"), "message: %s", line);
    return prt_test_end("test_render_cli");
}
