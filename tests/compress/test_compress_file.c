/* Compressed transfers through the .prt file (version 2): written and read
 * back bit for bit (float32, and float16 where the fit already rounded
 * basis and weights to what the file holds); the glossy array stays
 * compressed in memory, the diffuse one is rebuilt; prt_compress_expand
 * gives the reconstruction; and a version-1 file (the same bytes as an
 * uncompressed version-2 file but for the version number) still reads. */
#include "test.h"

#include "compress/compress.h"
#include "core/fileio.h"
#include "prtfile/half.h"
#include "../prtfile/synthetic.h"

static bool same_cpca(const prt_cpca *a, const prt_cpca *b)
{
    return a && b && a->clusters == b->clusters && a->pca == b->pca && a->items == b->items && a->dim == b->dim &&
           a->rel_error == b->rel_error && a->worst_error == b->worst_error && a->worst_item == b->worst_item &&
           memcmp(a->cluster, b->cluster, 4ull * a->items) == 0 &&
           memcmp(a->weights, b->weights, 4ull * a->items * a->pca) == 0 &&
           memcmp(a->basis, b->basis, 4ull * a->clusters * (a->pca + 1) * a->dim) == 0;
}

static const char *what_policy(int k)
{
    return prt_policy_name((prt_policy)k);
}

static void compressed_round_trip(bool half)
{
    prt_file f, g;
    prt_error err;
    synth_file(&f, 3, 6);
    prt_compress_params cp = {.clusters = 4, .pca = 3, .threads = 2, .half = half};
    CHECK(prt_compress_transfer(&f.transfers[0], &cp, NULL, &err), "compress: %s", err.message);
    cp.diffuse = true;
    CHECK(prt_compress_transfer(&f.transfers[2], &cp, NULL, &err), "compress: %s", err.message);
    const prt_cpca *gc = f.transfers[0].glossy_cpca;
    CHECK(gc && gc->rel_error > 0 && gc->rel_error < 1 && gc->worst_error >= gc->rel_error,
          "error figures measured: %g, worst %g", gc ? gc->rel_error : -1, gc ? gc->worst_error : -1);
    const char *path = prt_test_tmp(half ? "compressed_half.prt" : "compressed.prt");
    prt_write_options opt = {.half = half};
    CHECK(prt_file_write(path, &f, &opt, &err), "write: %s", err.message);
    CHECK(prt_file_read(path, &g, &err), "read: %s", err.message);
    CHECK(g.format_version == 2, "format version %u", g.format_version);
    for (int k = 0; k < 3 && g.transfer_count == 3; k++) {
        const prt_transfer *a = &f.transfers[k], *b = &g.transfers[k];
        CHECK((a->glossy_cpca != NULL) == (b->glossy_cpca != NULL) && (a->diffuse_cpca != NULL) == (b->diffuse_cpca != NULL),
              "%s: which arrays are compressed", what_policy(k));
        if (a->glossy_cpca)
            CHECK(same_cpca(a->glossy_cpca, b->glossy_cpca) && b->glossy == NULL,
                  "transfer %d: glossy compressed form differs or a dense copy was made", k);
        if (a->diffuse_cpca) {
            CHECK(same_cpca(a->diffuse_cpca, b->diffuse_cpca), "transfer %d: diffuse compressed form differs", k);
            float *rec = malloc(sizeof(float) * a->diffuse_cpca->items * a->diffuse_cpca->dim);
            prt_cpca_reconstruct_all(a->diffuse_cpca, rec);
            CHECK(memcmp(rec, b->diffuse, sizeof(float) * a->diffuse_cpca->items * a->diffuse_cpca->dim) == 0,
                  "transfer %d: the dense diffuse array is not the reconstruction", k);
            free(rec);
        }
        CHECK(memcmp(a->glossy_slot, b->glossy_slot, 4ull * a->vertex_count) == 0, "transfer %d: slots", k);
    }
    /* Expansion: the dense glossy array is the reconstruction. */
    prt_transfer *t = &g.transfers[0];
    float *rec = malloc(sizeof(float) * t->glossy_cpca->items * t->glossy_cpca->dim);
    prt_cpca_reconstruct_all(t->glossy_cpca, rec);
    size_t n = (size_t)t->glossy_cpca->items * t->glossy_cpca->dim;
    CHECK(prt_compress_expand(t, &err) && t->glossy && !t->glossy_cpca, "expand: %s", err.message);
    CHECK(t->glossy && memcmp(rec, t->glossy, sizeof(float) * n) == 0, "expanded glossy = reconstruction");
    free(rec);
    prt_file_free(&f);
    prt_file_free(&g);
}

static uint64_t fnv(const unsigned char *p, size_t n)
{
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

/* An uncompressed file relabelled version 1 reads, and equals the original. */
static void version1_reads(void)
{
    prt_file f, g, h;
    prt_error err;
    synth_file(&f, 3, 6);
    const char *path = prt_test_tmp("plain_v2.prt"), *path1 = prt_test_tmp("plain_v1.prt");
    CHECK(prt_file_write(path, &f, NULL, &err), "write: %s", err.message);
    unsigned char *d;
    size_t n;
    CHECK(prt_read_file(path, &d, &n, &err), "read bytes: %s", err.message);
    uint32_t v = 1;
    memcpy(d + 8, &v, 4);
    uint64_t sum = fnv(d + 32, n - 32);
    memcpy(d + 24, &sum, 8);
    CHECK(prt_write_file_atomic(path1, d, n, &err), "write v1: %s", err.message);
    free(d);
    CHECK(prt_file_read(path, &g, &err), "read v2: %s", err.message);
    CHECK(prt_file_read(path1, &h, &err), "read v1: %s", err.message);
    CHECK(h.format_version == 1 && g.format_version == 2, "versions %u, %u", h.format_version, g.format_version);
    for (uint32_t k = 0; k < h.transfer_count && k < g.transfer_count; k++) {
        const prt_transfer *a = &g.transfers[k], *b = &h.transfers[k];
        size_t n2 = (size_t)a->order * a->order;
        CHECK(!b->glossy_cpca && !b->diffuse_cpca &&
                  memcmp(a->diffuse, b->diffuse, 4 * a->vertex_count * a->channels * n2) == 0 &&
                  memcmp(a->glossy, b->glossy, 4 * a->glossy_count * a->channels * n2 * n2) == 0,
              "transfer %u differs between the version 1 and 2 reads", k);
    }
    prt_file_free(&f);
    prt_file_free(&g);
    prt_file_free(&h);
}

int main(void)
{
    compressed_round_trip(false);
    compressed_round_trip(true);
    version1_reads();
    return prt_test_end("test_compress_file");
}
