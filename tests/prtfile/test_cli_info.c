/* `prt info` through the executable ($PRT_EXE): the text report names the
 * counts, precision, policies and the per-material glossy storage; --json is
 * one object with the same numbers; a corrupt file is one error line and
 * exit status 1; no argument is a usage error (2). */
#include <stdio.h>
#include <sys/wait.h>

#include "core/fileio.h"
#include "synthetic.h"
#include "test.h"

/* Runs a command, captures stdout+stderr into out, returns the exit status. */
static int run(const char *cmd, char *out, size_t n)
{
    FILE *p = popen(cmd, "r");
    if (!p)
        return -1;
    size_t got = fread(out, 1, n - 1, p);
    out[got] = 0;
    int st = pclose(p);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

int main(void)
{
    const char *exe = getenv("PRT_EXE");
    if (!exe) {
        printf("SKIP: PRT_EXE not set\n");
        return 77;
    }
    prt_file f;
    prt_error err;
    synth_file(&f, 3, 6);
    const char *p32 = prt_test_tmp("info32.prt"), *p16 = prt_test_tmp("info16.prt");
    prt_write_options o32 = {0}, o16 = {.half = true};
    CHECK(prt_file_write(p32, &f, &o32, &err) && prt_file_write(p16, &f, &o16, &err), "write: %s", err.message);
    prt_file_free(&f);

    static char out[1 << 16], cmd[8192];
    snprintf(cmd, sizeof cmd, "'%s' info '%s' 2>&1", exe, p32);
    CHECK(run(cmd, out, sizeof out) == 0, "info exits 0: %s", out);
    const char *want[] = {"49 vertices", "72 triangles", "2 materials", "1 texture", "float32", "synthetic/grid.gltf",
                          "unshadowed", "shadowed", "interreflected", "order 3 (9 coefficients)", "1024 samples",
                          "2 bounces", "3 channels", "glossy red", "Phong s 61.2", "not needed (k_s = 0",
                          "stored (28 of 28 vertices)", "per vertex",
                          /* shadowed's fit record (synthetic.h) */
                          "level 2 only where level 1 scores over 0.03: 17 triangles", "vertex budget 1.5x, smooth (Phong) midpoints",
                          "moved buried samples in"};
    for (size_t k = 0; k < sizeof want / sizeof *want; k++)
        CHECK(strstr(out, want[k]) != NULL, "text output lacks '%s'", want[k]);
    snprintf(cmd, sizeof cmd, "'%s' info '%s' 2>&1", exe, p16);
    CHECK(run(cmd, out, sizeof out) == 0 && strstr(out, "float16") && strstr(out, "rounding error: max"),
          "float16 file: %s", out);

    /* JSON: parse it with python3 when present (the contract is valid JSON). */
    snprintf(cmd, sizeof cmd,
             "'%s' info --json '%s' | python3 -c 'import json,sys; d=json.load(sys.stdin); "
             "print(d[\"vertex_count\"], d[\"triangle_count\"], len(d[\"transfers\"]), d[\"transfers\"][2][\"channels\"], "
             "d[\"materials\"][1][\"glossy\"][\"shadowed\"][\"stored\"], d[\"storage\"])' 2>&1",
             exe, p32);
    int st = run(cmd, out, sizeof out);
    if (system("python3 -c 1 >/dev/null 2>&1") == 0)
        CHECK(st == 0 && strcmp(out, "49 72 3 3 28 float32\n") == 0, "json: '%s'", out);

    /* Corrupt: flip a byte in the payload. */
    unsigned char *d;
    size_t n;
    CHECK(prt_read_file(p32, &d, &n, &err), "read");
    d[n / 2] ^= 0x40;
    const char *bad = prt_test_tmp("info_bad.prt");
    CHECK(prt_write_file_atomic(bad, d, n, &err), "write bad");
    free(d);
    snprintf(cmd, sizeof cmd, "'%s' info '%s' 2>&1", exe, bad);
    CHECK(run(cmd, out, sizeof out) == 1, "corrupt file exits 1");
    CHECK(strncmp(out, "prt: ", 5) == 0 && strstr(out, "info_bad.prt: corrupt .prt: checksum") &&
              strchr(out, '\n') == out + strlen(out) - 1,
          "one error line: '%s'", out);
    snprintf(cmd, sizeof cmd, "'%s' info 2>&1", exe);
    CHECK(run(cmd, out, sizeof out) == 2, "no file: usage error (2): %s", out);
    return prt_test_end("test_cli_info");
}
