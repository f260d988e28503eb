/* Compressed transfers through the .prt file (version 2): written and read
 * back bit for bit (float32, and float16 where the fit already rounded
 * basis and weights to what the file holds); the glossy array stays
 * compressed in memory, the diffuse one is rebuilt; prt_compress_expand
 * gives the reconstruction; the joint form (--joint: one fit of
 * [w diffuse | glossy] per vertex) splits into parts that reconstruct the
 * stacked fit, is the same for any thread count, stores float16 weights,
 * 1-byte ids and, where every vertex is glossy, no slots, and reads back
 * bit for bit; and a version-1 file (the same bytes as an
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

/* Offset and size of section (tag, index) in the file bytes d, or 0. */
static uint64_t section_size(const unsigned char *d, const char tag[4], uint32_t index)
{
    uint32_t count, t, i;
    uint64_t table, size;
    memcpy(&count, d + 36, 4);
    memcpy(&table, d + 40, 8);
    for (uint32_t k = 0; k < count; k++) {
        const unsigned char *e = d + table + 24 * k;
        memcpy(&t, e, 4);
        memcpy(&i, e + 4, 4);
        if (!memcmp(&t, tag, 4) && i == index) {
            memcpy(&size, e + 16, 8);
            return size;
        }
    }
    return 0;
}

/* Transfer 1 made glossy at every vertex, slot v = v (implicit slots). */
static void all_glossy(prt_transfer *t)
{
    uint32_t seed = 99;
    size_t dg = (size_t)t->channels * t->order * t->order * t->order * t->order;
    free(t->glossy);
    t->glossy_count = t->vertex_count;
    t->glossy = malloc(sizeof(float) * dg * t->vertex_count);
    for (uint32_t v = 0; v < t->vertex_count; v++)
        t->glossy_slot[v] = (int32_t)v;
    for (size_t e = 0; e < dg * t->vertex_count; e++)
        t->glossy[e] = synth_value(&seed, 2.0f);
}

static void joint_round_trip(bool half)
{
    prt_file f, g, one;
    prt_error err;
    synth_file(&f, 3, 6);
    synth_file(&one, 3, 6);
    all_glossy(&f.transfers[1]);
    all_glossy(&one.transfers[1]);
    prt_compress_params cp = {.clusters = 4, .pca = 3, .threads = 2, .half = half, .joint = true, .joint_weight = 4};
    for (int k = 0; k < 2; k++)
        CHECK(prt_compress_transfer(&f.transfers[k], &cp, NULL, &err), "joint compress %d: %s", k, err.message);
    cp.threads = 1;
    CHECK(prt_compress_transfer(&one.transfers[0], &cp, NULL, &err), "joint compress, 1 thread: %s", err.message);
    const prt_transfer *t = &f.transfers[0];
    CHECK(t->cpca_joint && t->diffuse_cpca && t->glossy_cpca && t->cpca_joint_weight == 4, "joint form set");
    CHECK(same_cpca(t->diffuse_cpca, one.transfers[0].diffuse_cpca) &&
              same_cpca(t->glossy_cpca, one.transfers[0].glossy_cpca),
          "joint fit the same on 1 and 2 threads");
    const prt_cpca *d = t->diffuse_cpca, *gc = t->glossy_cpca;
    CHECK(d->rel_error > 0 && d->rel_error < 1 && gc->rel_error > 0 && gc->rel_error < 1,
          "both parts' errors measured: %g, %g", d->rel_error, gc->rel_error);
    bool f16 = true, shared = true;
    for (size_t e = 0; e < (size_t)d->items * d->pca; e++)
        f16 &= prt_half_to_float(prt_float_to_half(d->weights[e])) == d->weights[e];
    for (uint32_t v = 0; v < t->vertex_count; v++) {
        int32_t sl = t->glossy_slot[v];
        if (sl >= 0)
            shared &= gc->cluster[sl] == d->cluster[v] &&
                      !memcmp(gc->weights + (size_t)sl * gc->pca, d->weights + (size_t)v * d->pca, 4ull * d->pca);
    }
    CHECK(f16, "joint weights are float16 values");
    CHECK(shared, "a glossy slot has its vertex's cluster and weights");
    CHECK(d->dim == 9 && gc->dim == 81 && d->items == t->vertex_count && gc->items == t->glossy_count,
          "part shapes %u x %u, %u x %u", d->items, d->dim, gc->items, gc->dim);
    /* The parts' figures (measured on the stacked items, the diffuse part
     * scaled by a power of two) are those of each part against its own
     * dense array: the split reconstructs the fit. */
    prt_cpca dm = *d, gm = *gc;
    prt_cpca_measure(&dm, t->diffuse, 2);
    prt_cpca_measure(&gm, t->glossy, 2);
    CHECK(fabs(dm.rel_error - d->rel_error) <= 1e-6 * d->rel_error && dm.worst_item == d->worst_item &&
              fabs(gm.rel_error - gc->rel_error) <= 1e-6 * gc->rel_error && gm.worst_item == gc->worst_item,
          "parts' errors %g, %g (worst %u, %u) against the dense arrays %g, %g (worst %u, %u)", d->rel_error,
          gc->rel_error, d->worst_item, gc->worst_item, dm.rel_error, gm.rel_error, dm.worst_item, gm.worst_item);

    const char *path = prt_test_tmp(half ? "joint_half.prt" : "joint.prt");
    prt_write_options opt = {.half = half};
    CHECK(prt_file_write(path, &f, &opt, &err), "write: %s", err.message);
    CHECK(prt_file_read(path, &g, &err), "read: %s", err.message);
    for (int k = 0; k < 2 && g.transfer_count == 3; k++) {
        const prt_transfer *a = &f.transfers[k], *b = &g.transfers[k];
        CHECK(b->cpca_joint && b->cpca_joint_weight == 4 && !b->glossy, "transfer %d: read back joint", k);
        CHECK(same_cpca(a->diffuse_cpca, b->diffuse_cpca) && same_cpca(a->glossy_cpca, b->glossy_cpca),
              "transfer %d: joint parts differ after the file", k);
        CHECK(memcmp(a->glossy_slot, b->glossy_slot, 4ull * a->vertex_count) == 0, "transfer %d: slots", k);
    }
    unsigned char *bytes;
    size_t n;
    CHECK(prt_read_file(path, &bytes, &n, &err), "file bytes: %s", err.message);
    uint64_t vb = half ? 2 : 4, nv = t->vertex_count;
    for (uint32_t k = 0; k < 2; k++) {
        const prt_transfer *a = &f.transfers[k];
        uint64_t want = 64 + ((nv + 3) & ~3ull) + 2 * nv * 3 + vb * 4 * 4 * (9 + 81);
        CHECK(section_size(bytes, "JCPC", k) == want, "transfer %u: JCPC of %llu bytes, want %llu (1-byte ids, f16 "
              "weights)", k, (unsigned long long)section_size(bytes, "JCPC", k), (unsigned long long)want);
        CHECK(!section_size(bytes, "DCPC", k) && !section_size(bytes, "GCPC", k) && !section_size(bytes, "DIFF", k) &&
                  !section_size(bytes, "GLOS", k),
              "transfer %u: only the joint section", k);
        CHECK((section_size(bytes, "GSLT", k) != 0) == (a->glossy_count != nv), "transfer %u: slots stored only when "
              "not every vertex is glossy", k);
        CHECK(prt_file_transfer_bytes(a, (uint32_t)vb) == want - 64 + section_size(bytes, "GSLT", k),
              "transfer %u: prt_file_transfer_bytes counts what is stored", k);
    }
    free(bytes);
    prt_file_free(&f);
    prt_file_free(&g);
    prt_file_free(&one);
}

int main(void)
{
    compressed_round_trip(false);
    compressed_round_trip(true);
    joint_round_trip(false);
    joint_round_trip(true);
    version1_reads();
    return prt_test_end("test_compress_file");
}
