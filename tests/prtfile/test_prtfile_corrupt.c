/* Damaged .prt files are rejected with one line naming the file, never a
 * crash: truncation at a set of cut points (header, section table, every
 * section boundary, inside data), single bit flips (caught by the checksum or
 * the header checks), and crafted files whose checksum is right but whose
 * content is not (bad indices, materials, slots, counts, offsets), for a
 * plain file (with back sides) and one with compressed sections (version 2). */
#include <stdio.h>

#include "core/fileio.h"
#include "compress/compress.h"
#include "synthetic.h"
#include "test.h"

static unsigned char *good;
static size_t good_size;

static uint64_t fnv(const unsigned char *p, size_t n)
{
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t i = 0; i < n; i++)
        h = (h ^ p[i]) * 0x100000001b3ull;
    return h;
}

/* Writes bytes to a scratch file and expects the reader to reject them with
 * a message naming the file and containing `want`. */
static void expect_reject(const unsigned char *d, size_t n, const char *want, const char *what)
{
    const char *path = prt_test_tmp("corrupt.prt");
    prt_error err;
    CHECK(prt_write_file_atomic(path, d, n, &err), "scratch write");
    prt_file f;
    memset(&f, 0x5a, sizeof f); /* the reader must not rely on a zeroed struct */
    bool ok = prt_file_read(path, &f, &err);
    CHECK(!ok, "%s: accepted", what);
    if (ok) {
        prt_file_free(&f);
        return;
    }
    CHECK(strstr(err.message, "corrupt.prt") && strstr(err.message, want) && !strchr(err.message, '\n'),
          "%s: message '%s' (want '%s')", what, err.message, want);
    CHECK(f.transfers == NULL && f.scene.positions == NULL, "%s: struct zeroed on failure", what);
}

static unsigned char *copy(void)
{
    unsigned char *d = malloc(good_size);
    memcpy(d, good, good_size);
    return d;
}

static void reseal(unsigned char *d, size_t n)
{
    uint64_t h = fnv(d + 32, n - 32);
    memcpy(d + 24, &h, 8);
}

/* Offset of section (tag, index) in the good file. */
static size_t section(const char tag[4], uint32_t index, uint64_t *size)
{
    uint32_t count, t, i;
    uint64_t table, off;
    memcpy(&count, good + 36, 4);
    memcpy(&table, good + 40, 8);
    for (uint32_t k = 0; k < count; k++) {
        const unsigned char *e = good + table + 24 * k;
        memcpy(&t, e, 4);
        memcpy(&i, e + 4, 4);
        if (!memcmp(&t, tag, 4) && i == index) {
            memcpy(&off, e + 8, 8);
            if (size)
                memcpy(size, e + 16, 8);
            return (size_t)off;
        }
    }
    return 0;
}

static void crafted(const char tag[4], uint32_t index, size_t at, const void *value, size_t n, const char *want,
                    const char *what)
{
    size_t off = tag ? section(tag, index, NULL) : 0;
    CHECK(!tag || off, "%s: section found", what);
    unsigned char *d = copy();
    memcpy(d + off + at, value, n);
    reseal(d, good_size);
    expect_reject(d, good_size, want, what);
    free(d);
}

/* Truncations, appended bytes and bit flips of the good file. */
static void damage_everywhere(void)
{

    /* Truncation. The cut points: inside the header, the section table, at
     * and around every section boundary, and spread through the data. */
    size_t cuts[512];
    int nc = 0;
    size_t fixed[] = {0, 1, 7, 8, 16, 31, 32, 33, 64, 127, 128, 129, 150};
    for (size_t k = 0; k < sizeof fixed / sizeof *fixed; k++)
        cuts[nc++] = fixed[k];
    uint32_t count;
    uint64_t table;
    memcpy(&count, good + 36, 4);
    memcpy(&table, good + 40, 8);
    for (uint32_t k = 0; k < count && nc < 400; k++) {
        uint64_t off;
        memcpy(&off, good + table + 24 * k + 8, 8);
        cuts[nc++] = (size_t)off - 1;
        cuts[nc++] = (size_t)off;
        cuts[nc++] = (size_t)off + 1;
    }
    for (int k = 1; k < 64; k++)
        cuts[nc++] = good_size * (size_t)k / 64;
    cuts[nc++] = good_size - 1;
    for (int k = 0; k < nc; k++) {
        if (cuts[k] >= good_size)
            continue;
        char what[64];
        snprintf(what, sizeof what, "truncated to %zu of %zu bytes", cuts[k], good_size);
        expect_reject(good, cuts[k], cuts[k] < 8 ? "not a .prt" : "corrupt .prt", what);
    }
    /* Appended garbage is corruption too (the size is in the header). */
    unsigned char *longer = malloc(good_size + 5);
    memcpy(longer, good, good_size);
    memset(longer + good_size, 0, 5);
    expect_reject(longer, good_size + 5, "corrupt .prt", "appended bytes");
    free(longer);

    /* Bit flips: every bit of the header's first 32 bytes, then one bit in
     * every 97th byte of the rest (all caught by the checksum). */
    for (size_t pos = 0; pos < good_size; pos += pos < 32 ? 1 : 97) {
        for (int bit = 0; bit < (pos < 32 ? 8 : 1); bit++) {
            unsigned char *d = copy();
            d[pos] ^= (unsigned char)(1u << ((pos + (size_t)bit) % 8));
            char what[64];
            snprintf(what, sizeof what, "bit flip at byte %zu", pos);
            const char *want = pos < 8 ? "not a .prt" : (pos >= 8 && pos < 12) ? "version" : "corrupt .prt";
            expect_reject(d, good_size, want, what);
            free(d);
        }
    }
}

/* Back sides (transfer.h) for the double-sided material's vertices of t,
 * every other one with a glossy matrix. */
static void add_back_sides(prt_transfer *t, const prt_scene *s)
{
    const size_t n2 = (size_t)t->order * t->order, row = (size_t)t->channels * n2;
    uint32_t nb = 0;
    for (uint32_t v = 0; v < s->vertex_count; v++)
        nb += s->vertex_material[v] == 1;
    t->back_count = nb;
    t->back_vertex = malloc(sizeof(uint32_t) * nb);
    t->back_glossy_slot = malloc(sizeof(int32_t) * nb);
    t->back_diffuse = malloc(sizeof(float) * nb * row);
    t->back_glossy = malloc(sizeof(float) * nb * row * n2);
    uint32_t b = 0, seed = 99;
    for (uint32_t v = 0; v < s->vertex_count; v++)
        if (s->vertex_material[v] == 1) {
            t->back_vertex[b] = v;
            t->back_glossy_slot[b] = b % 2 ? -1 : (int32_t)t->back_glossy_count++;
            b++;
        }
    for (size_t i = 0; i < nb * row; i++)
        t->back_diffuse[i] = synth_value(&seed, 1.0f);
    for (size_t i = 0; i < t->back_glossy_count * row * n2; i++)
        t->back_glossy[i] = synth_value(&seed, 2.0f);
}

/* The good file: the synthetic one, with back sides on its interreflected
 * transfer, with compress = true its shadowed glossy
 * and its interreflected glossy and diffuse arrays clustered-PCA compressed. */
static size_t nback;

/* compress: 0 plain, 1 per array (GCPC, DCPC), 2 joint (JCPC, transfer 0). */
static void make_good(const char *name, int compress)
{
    prt_file f;
    prt_error err;
    synth_file(&f, 3, 6);
    add_back_sides(&f.transfers[2], &f.scene);
    nback = f.transfers[2].back_count;
    if (compress == 2) {
        prt_compress_params cp = {.clusters = 3, .pca = 2, .threads = 1, .joint = true, .joint_weight = 2};
        CHECK(prt_compress_transfer(&f.transfers[0], &cp, NULL, &err), "compress: %s", err.message);
    } else if (compress) {
        prt_compress_params cp = {.clusters = 3, .pca = 2, .threads = 1};
        CHECK(prt_compress_transfer(&f.transfers[1], &cp, NULL, &err), "compress: %s", err.message);
        cp.diffuse = true;
        CHECK(prt_compress_transfer(&f.transfers[2], &cp, NULL, &err), "compress: %s", err.message);
    }
    const char *path = prt_test_tmp(name);
    prt_write_options opt = {0};
    CHECK(prt_file_write(path, &f, &opt, &err), "write: %s", err.message);
    prt_file_free(&f);
    free(good);
    CHECK(prt_read_file(path, &good, &good_size, &err), "read back: %s", err.message);
    CHECK(prt_file_read(path, &f, &err), "the good file reads: %s", err.message);
    prt_file_free(&f);
}

int main(void)
{
    prt_file f;
    prt_error err;
    make_good("corrupt_good.prt", 0);
    damage_everywhere();
    uint64_t table;
    memcpy(&table, good + 40, 8);

    /* Crafted: the checksum is right, the content is not. */
    uint32_t big = 0xfffffff0u, nv;
    memcpy(&nv, good + 48, 4);
    int32_t slot = 1000000, tex = 7;
    crafted("IDX ", 0, 8, &nv, 4, "index", "index == vertex_count");
    crafted("VMAT", 0, 4, &big, 4, "material", "vertex_material out of range");
    crafted("MATL", 0, 92, &tex, 4, "texture", "material texture out of range");
    crafted("GSLT", 1, 0, &slot, 4, "glossy slot", "glossy slot out of range");
    crafted(NULL, 0, 48, &big, 4, "corrupt .prt", "huge vertex count");
    crafted(NULL, 0, 52, &big, 4, "corrupt .prt", "huge triangle count");
    crafted(NULL, 0, 60, &big, 4, "too large", "huge texture count");
    crafted(NULL, 0, 36, &big, 4, "section table", "huge section count");
    uint64_t far = (uint64_t)-8;
    crafted(NULL, 0, 40, &far, 8, "section table", "section table offset overflow");
    crafted(NULL, 0, table + 8 - 0, &far, 8, "past the end", "section offset overflow");
    crafted(NULL, 0, table + 16, &far, 8, "past the end", "section size overflow");
    float nan = NAN;
    crafted("POS ", 0, 4, &nan, 4, "NaN", "NaN position");
    crafted("DIFF", 2, 0, &nan, 4, "NaN", "NaN diffuse value");
    int32_t order = 40, channels = 2, policy = 9, half_bytes = 2;
    crafted("XFER", 0, 8, &order, 4, "order", "bad order");
    crafted("XFER", 0, 20, &channels, 4, "channels", "bad channels");
    crafted("XFER", 1, 0, &policy, 4, "policy", "bad policy");
    crafted("XFER", 1, 40, &half_bytes, 4, "float32", "value size disagrees with the flags");
    int32_t dup = 0;
    crafted("XFER", 1, 0, &dup, 4, "two unshadowed", "duplicate policy");
    uint32_t bits = 1, bad_bits = 16, implicit = 8, both = 5;
    crafted("XFER", 0, 52, &bad_bits, 4, "compression bits", "unknown compression bits");
    crafted("XFER", 0, 52, &implicit, 4, "implicit glossy slots", "implicit slots with non-glossy vertices");
    crafted("XFER", 0, 52, &both, 4, "both jointly and per array", "joint and per-array bits together");
    crafted("XFER", 0, 52, &bits, 4, "missing", "compressed bit without its section");
    /* The optional back sides: {count, glossy count, 0, 0}, vertices, slots, values. */
    crafted("BACK", 2, 0, &big, 4, "back sides", "huge back-side count");
    crafted("BACK", 2, 4, &big, 4, "back sides", "huge back glossy count");
    crafted("BACK", 2, 16, &nv, 4, "back side", "back-side vertex out of range");
    crafted("BACK", 2, 20, &dup, 4, "back side", "back-side vertices not increasing");
    crafted("BACK", 2, 16 + 4 * nback, &slot, 4, "back side", "back glossy slot out of range");
    crafted("BACK", 2, 16 + 8 * nback, &nan, 4, "NaN", "NaN back-side value");

    /* The optional fit record ('FITP', written for transfer 1's least-squares
     * fit only): {levels, threshold, dense triangles, smoothness, rounds, budget, smooth, moved}. */
    CHECK(section("FITP", 1, NULL) && !section("FITP", 0, NULL), "fit record for the fitted transfer only");
    int32_t minus = -1;
    float neg = -1;
    crafted("FITP", 1, 4, &nan, 4, "fit record", "NaN sample threshold");
    crafted("FITP", 1, 20, &neg, 4, "fit record", "negative vertex budget");
    crafted("FITP", 1, 0, &minus, 4, "fit record", "negative sample levels");
    crafted("FITP", 1, 16, &big, 4, "fit record", "huge refinement depth");
    crafted("FITP", 1, 24, &big, 4, "fit record", "smooth refinement flag neither 0 nor 1");
    crafted("FITP", 1, 28, &big, 4, "fit record", "moved-samples flag neither 0 nor 1");

    /* Version 2's compressed sections ('GCPC', 'DCPC'). */
    make_good("corrupt_good_compressed.prt", 1);
    damage_everywhere();
    uint32_t zero = 0, many = 1000, pca = 5, cluster = 3;
    crafted("GCPC", 1, 0, &zero, 4, "clusters", "no clusters");
    crafted("GCPC", 1, 0, &many, 4, "clusters", "more clusters than items");
    crafted("GCPC", 1, 4, &pca, 4, "bytes", "basis count disagrees with the section size");
    crafted("GCPC", 1, 8, &many, 4, "items", "item count disagrees with the transfer");
    crafted("DCPC", 2, 12, &many, 4, "values", "dimension disagrees with the transfer");
    crafted("GCPC", 2, 32 + 4 * 5, &cluster, 4, "cluster 3 of 3", "cluster id out of range");
    crafted("GCPC", 1, 16, &nan, 4, "error figures", "NaN error figure");
    crafted("GCPC", 1, 24, &many, 4, "error figures", "worst item out of range");
    uint64_t gsize;
    CHECK(section("GCPC", 1, &gsize) && gsize > 8, "GCPC 1 found");
    crafted("GCPC", 1, (size_t)gsize - 4, &nan, 4, "NaN", "NaN basis value");
    crafted("DCPC", 2, (size_t)32 + 4 * nv, &nan, 4, "NaN", "NaN weight");
    /* The same file labelled version 1, which has no compressed sections:
     * the dense arrays are then missing. */
    uint32_t v1 = 1;
    crafted(NULL, 0, 8, &v1, 4, "missing", "compressed file labelled version 1");

    /* The joint form ('JCPC' 0: 64-byte header, 1-byte ids padded to 4,
     * float16 weights, basis rows). */
    make_good("corrupt_good_joint.prt", 2);
    damage_everywhere();
    uint8_t id3 = 3;
    uint32_t idb3 = 3, wb4 = 4;
    crafted("JCPC", 0, 0, &zero, 4, "K 0", "joint: no clusters");
    crafted("JCPC", 0, 0, &many, 4, "K 1000", "joint: more clusters than items");
    crafted("JCPC", 0, 8, &many, 4, "items", "joint: item count disagrees with the transfer");
    crafted("JCPC", 0, 16, &many, 4, "values", "joint: glossy dimension disagrees with the transfer");
    crafted("JCPC", 0, 20, &idb3, 4, "3-byte ids", "joint: id width not 1, 2 or 4");
    crafted("JCPC", 0, 24, &wb4, 4, "bytes", "joint: weight size disagrees with the section size");
    crafted("JCPC", 0, 28, &nan, 4, "error figures", "joint: NaN error figure");
    crafted("JCPC", 0, 48, &many, 4, "error figures", "joint: glossy worst item out of range");
    crafted("JCPC", 0, 52, &zero, 4, "error figures", "joint: zero diffuse weight");
    crafted("JCPC", 0, 64 + 5, &id3, 1, "cluster 3 of 3", "joint: cluster id out of range");
    uint64_t jsize;
    CHECK(section("JCPC", 0, &jsize) && jsize > 8, "JCPC 0 found");
    crafted("JCPC", 0, (size_t)jsize - 4, &nan, 4, "NaN", "joint: NaN basis value");
    uint32_t per_array = 1;
    crafted("XFER", 0, 52, &per_array, 4, "missing", "joint section labelled per-array glossy");

    /* Not a .prt at all, and a missing file. */
    expect_reject((const unsigned char *)"glTF....", 8, "not a .prt", "a glb");
    CHECK(!prt_file_read(prt_test_tmp("no_such_file.prt"), &f, &err), "missing file");
    CHECK(strstr(err.message, "no_such_file.prt") != NULL, "missing file message: %s", err.message);
    free(good);
    return prt_test_end("test_prtfile_corrupt");
}
