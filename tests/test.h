/* A minimal test harness: each test is its own executable (one meson test()
 * per behaviour). CHECK* report file:line and keep going; prt_test_end()
 * returns the exit status. Exit 77 means "skipped" to meson. */
#ifndef PRT_TESTS_TEST_H
#define PRT_TESTS_TEST_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int prt_test_failures;
static int prt_test_checks;

#define CHECK(cond, ...)                                                              \
    do {                                                                              \
        prt_test_checks++;                                                            \
        if (!(cond)) {                                                                \
            fprintf(stderr, "%s:%d: CHECK(%s) failed: ", __FILE__, __LINE__, #cond);  \
            fprintf(stderr, __VA_ARGS__);                                             \
            fputc('\n', stderr);                                                      \
            prt_test_failures++;                                                      \
        }                                                                             \
    } while (0)

/* |a - b| <= tol, NaN fails. */
#define CHECK_NEAR(a, b, tol, what)                                                   \
    do {                                                                              \
        double prt_a_ = (double)(a), prt_b_ = (double)(b), prt_t_ = (double)(tol);     \
        CHECK(fabs(prt_a_ - prt_b_) <= prt_t_, "%s: %.12g vs %.12g (|diff| %.3g > %.3g)", \
              what, prt_a_, prt_b_, fabs(prt_a_ - prt_b_), prt_t_);                     \
    } while (0)

static inline int prt_test_end(const char *name)
{
    if (prt_test_failures)
        fprintf(stderr, "%s: %d of %d checks failed\n", name, prt_test_failures, prt_test_checks);
    else
        printf("%s: all %d checks passed\n", name, prt_test_checks);
    return prt_test_failures ? 1 : 0;
}

/* Whether PRT_REQUIRE_ASSETS=1 (set by .ci/run, where ../shared is always
 * beside the checkout): a missing asset is then a failure, not a skip. */
static inline int prt_test_require_assets(void)
{
    const char *r = getenv("PRT_REQUIRE_ASSETS");
    return r && *r && strcmp(r, "0") != 0;
}

/* Path of a file under ../shared/assets (PRT_ASSETS, set by meson), or, when
 * it is absent, exits 77 (skipped) with a message - or 1 (failed) under
 * PRT_REQUIRE_ASSETS, or once any check has run: a test resolves its assets
 * before its first check, so that a failure can never turn into a skip. */
static inline const char *prt_test_asset(const char *relative)
{
    static char buf[8][4096];
    static int next;
    const char *root = getenv("PRT_ASSETS");
    char *out = buf[next++ % 8];
    snprintf(out, sizeof buf[0], "%s/%s", root ? root : "", relative);
    FILE *f = root ? fopen(out, "rb") : NULL;
    if (!f) {
        if (prt_test_require_assets() || prt_test_checks > 0) {
            fprintf(stderr, "FAIL: shared asset %s not found (%s)\n", relative,
                    prt_test_checks > 0 ? "asked for after the first check" : "PRT_REQUIRE_ASSETS=1");
            exit(1);
        }
        printf("SKIP: shared asset %s not found (../shared/assets absent)\n", relative);
        exit(77);
    }
    fclose(f);
    return out;
}

/* A case's input: under the project's data/ (from PRT_SOURCE_ROOT, set by
 * meson) for paths that start with "data/", else a shared asset
 * (prt_test_asset: exits 77 where ../shared is absent). */
static inline const char *prt_test_case_file(const char *path)
{
    static char buf[8][4096];
    static int next;
    if (strncmp(path, "data/", 5) != 0)
        return prt_test_asset(path);
    const char *root = getenv("PRT_SOURCE_ROOT");
    char *out = buf[next++ % 8];
    snprintf(out, sizeof buf[0], "%s/%s", root ? root : ".", path);
    return out;
}

/* A scratch directory for outputs (PRT_TEST_TMP, set by meson to the build dir). */
static inline const char *prt_test_tmp(const char *name)
{
    static char buf[8][4096];
    static int next;
    const char *root = getenv("PRT_TEST_TMP");
    char *out = buf[next++ % 8];
    snprintf(out, sizeof buf[0], "%s/%s", root ? root : ".", name);
    return out;
}

#endif
