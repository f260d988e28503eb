/* The .prt file format, version 2 (version 1 still read: the same without
 * compressed sections, bytes 52..63 of every transfer header zero). All numbers little-endian; every section
 * starts on a 16-byte boundary (zero padding between sections).
 *
 * Header, 128 bytes:
 *     0  u8[8]  magic "\x89PRT\r\n\x1a\n" (PNG-style: catches text-mode and 7-bit damage)
 *     8  u32    format version (PRT_FILE_VERSION)
 *    12  u32    header size (128)
 *    16  u64    file size in bytes
 *    24  u64    FNV-1a 64 checksum of bytes [32, file size)
 *    32  u32    flags: 1 transfer data float16, 2 uvs present, 4 vertex colours present
 *    36  u32    section count
 *    40  u64    section table offset
 *    48  u32    vertex count, 52 triangle count, 56 material count, 60 texture count,
 *    64  u32    transfer count
 *    68  f32[3] bounds min, 80 f32[3] bounds max, 92..127 zero
 * Section table: section count entries of {u32 tag, u32 index, u64 offset, u64 size}.
 * Sections (tag, index): 'SRC ' source glTF path (UTF-8, no NUL); 'POS ' f32[3V];
 * 'NRM ' f32[3V]; 'UV  ' f32[2V]; 'COL ' f32[4V]; 'IDX ' u32[3T]; 'VMAT' u32[V];
 * 'MATL' 128-byte records (see write_material); 'TEX ' k: {i32 w, i32 h, f32 average[3],
 * u32 0[3]} then w*h*4 RGBA8 sRGB bytes; per transfer k: 'XFER' k a 64-byte header
 * (see write_transfer_header), 'DIFF' k diffuse values [v][c][i], 'GSLT' k i32[V]
 * glossy slots, 'GLOS' k glossy values [g][c][j][k]; values are f32, or f16 when the
 * header's value size is 2.
 * Version 2: a transfer header's u32 at 52 says which of its arrays are stored
 * compressed (prtfile/cpca.h): bit 1 glossy, in 'GCPC' k instead of 'GLOS' k
 * ('GSLT' k stays), bit 2 diffuse, in 'DCPC' k instead of 'DIFF' k. A compressed
 * section: u32 K, u32 P, u32 items, u32 dim, f32 relative Frobenius error,
 * f32 worst item's relative error, u32 worst item, u32 0; then u32 cluster
 * ids[items], weights[items][P] and basis[K][P + 1][dim] values (f32 or f16 as
 * above).
 * Bit 4 (joint, prt compress --joint; never with bits 1 or 2): both arrays
 * in 'JCPC' k, one item per vertex (transfer.h cpca_joint): u32 K, P,
 * items (V), dd (diffuse values per item), dg (glossy values), id bytes
 * (1, 2 or 4: the fewest holding K - 1), weight bytes (2), f32 diffuse
 * relative error, worst item's, u32 worst vertex, f32 glossy relative
 * error, worst item's, u32 worst glossy slot, f32 the diffuse part's weight
 * in the fit, u32 0[2]; then cluster ids[V] (padded to 4 bytes), float16
 * weights[V][P] and basis[K][P + 1] rows of dd diffuse then dg glossy
 * values (f32 or f16 as above). A glossy slot's id and weights are its
 * vertex's; a vertex without a slot has a glossy part that is not used.
 * Bit 8 (compressed transfers only): every vertex is glossy with slot v = v,
 * and 'GSLT' k is not stored. Readers before bits 4 and 8 reject such files
 * ("unknown compression bits").
 * Optional, per transfer k with back sides
 * (transfer.h): 'BACK' k {u32 back count B, u32 back glossy count GB, u32 0[2]},
 * u32[B] vertices (increasing), i32[B] back glossy slots, then the back
 * diffuse values [b][c][i] and back glossy values [g][c][j][k] in the
 * transfer's value size. Readers that predate it skip the section.
 * Optional, per fitted transfer k (transfer.h prt_fit_record; the 64-byte
 * transfer header is full): 'FITP' k, 32 bytes {i32 sample levels, f32 sample
 * threshold, u32 triangles given level-2 samples, f32 smoothness, i32
 * refinement rounds allowed, f32 vertex budget, u32 smooth refinement (0
 * or 1), u32 moved samples (0 or 1)}; absent: not
 * recorded (all zero). Readers that predate it skip it too. */
#include "prtfile/prtfile.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "prtfile/half.h"

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "the .prt reader and writer assume a little-endian host"
#endif

#define PRT_FILE_VERSION 2u
#define CPCA_HEADER_SIZE 32u
#define COMPRESSED_GLOSSY 1u
#define COMPRESSED_DIFFUSE 2u
#define COMPRESSED_JOINT 4u   /* both arrays in one 'JCPC' section */
#define SLOTS_IMPLICIT 8u     /* every vertex glossy, slot v = v: no 'GSLT' */
#define JOINT_HEADER_SIZE 64u
#define JOINT_WEIGHT_BYTES 2u /* float16 weights, whatever the value size */
#define HEADER_SIZE 128u
#define ENTRY_SIZE 24u
#define MATERIAL_SIZE 128u
#define TEXTURE_HEADER_SIZE 32u
#define TRANSFER_HEADER_SIZE 64u
#define MAX_ORDER 16
#define FLAG_HALF 1u
#define FLAG_UVS 2u
#define FLAG_COLORS 4u

static const unsigned char magic[8] = {0x89, 'P', 'R', 'T', '\r', '\n', 0x1a, '\n'};

#define TAG(a, b, c, d) ((uint32_t)(a) | (uint32_t)(b) << 8 | (uint32_t)(c) << 16 | (uint32_t)(d) << 24)
enum {
    TAG_SRC = TAG('S', 'R', 'C', ' '),
    TAG_POS = TAG('P', 'O', 'S', ' '),
    TAG_NRM = TAG('N', 'R', 'M', ' '),
    TAG_UV = TAG('U', 'V', ' ', ' '),
    TAG_COL = TAG('C', 'O', 'L', ' '),
    TAG_IDX = TAG('I', 'D', 'X', ' '),
    TAG_VMAT = TAG('V', 'M', 'A', 'T'),
    TAG_MATL = TAG('M', 'A', 'T', 'L'),
    TAG_TEX = TAG('T', 'E', 'X', ' '),
    TAG_XFER = TAG('X', 'F', 'E', 'R'),
    TAG_DIFF = TAG('D', 'I', 'F', 'F'),
    TAG_GSLT = TAG('G', 'S', 'L', 'T'),
    TAG_GLOS = TAG('G', 'L', 'O', 'S'),
    TAG_GCPC = TAG('G', 'C', 'P', 'C'),
    TAG_DCPC = TAG('D', 'C', 'P', 'C'),
    TAG_JCPC = TAG('J', 'C', 'P', 'C'),
    TAG_BACK = TAG('B', 'A', 'C', 'K'),
};
#define BACK_HEADER_SIZE 16u
/* The fit-parameters record (prt_fit_record), after the enum so that other
 * tags keep their place. */
#define TAG_FITP TAG('F', 'I', 'T', 'P')
#define FIT_RECORD_SIZE 32u

static uint64_t fnv1a64(const unsigned char *p, size_t n)
{
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

static uint64_t align16(uint64_t x)
{
    return (x + 15) & ~(uint64_t)15;
}

static void put32(unsigned char *p, uint32_t v) { memcpy(p, &v, 4); }
static void put64(unsigned char *p, uint64_t v) { memcpy(p, &v, 8); }
static void putf(unsigned char *p, float v) { memcpy(p, &v, 4); }
static uint32_t get32(const unsigned char *p) { uint32_t v; memcpy(&v, p, 4); return v; }
static uint64_t get64(const unsigned char *p) { uint64_t v; memcpy(&v, p, 8); return v; }
static float getf(const unsigned char *p) { float v; memcpy(&v, p, 4); return v; }

static uint64_t coeffs(int32_t order)
{
    return (uint64_t)order * (uint64_t)order;
}

static uint64_t diffuse_count(const prt_transfer *t)
{
    return (uint64_t)t->vertex_count * (uint64_t)t->channels * coeffs(t->order);
}

static uint64_t glossy_count(const prt_transfer *t)
{
    return (uint64_t)t->glossy_count * (uint64_t)t->channels * coeffs(t->order) * coeffs(t->order);
}

static uint64_t cpca_section_bytes(const prt_cpca *c, uint64_t vb)
{
    return CPCA_HEADER_SIZE + 4ull * c->items +
           vb * ((uint64_t)c->items * c->pca + (uint64_t)c->clusters * (c->pca + 1) * c->dim);
}

/* Bytes per cluster id in a joint section: the fewest that hold K - 1. */
static uint32_t joint_id_bytes(uint32_t clusters)
{
    return clusters <= 256u ? 1u : clusters <= 65536u ? 2u : 4u;
}

static uint64_t align4(uint64_t x)
{
    return (x + 3) & ~(uint64_t)3;
}

/* A joint section's size: header, ids (padded to 4 bytes), float16 weights,
 * basis rows [diffuse dd | glossy dg] in the value size. */
static uint64_t joint_section_bytes(uint32_t K, uint32_t P, uint32_t items, uint32_t dd, uint32_t dg, uint32_t idb,
                                    uint32_t wb, uint64_t vb)
{
    return JOINT_HEADER_SIZE + align4((uint64_t)items * idb) + (uint64_t)wb * items * P +
           vb * (uint64_t)K * (P + 1) * ((uint64_t)dd + dg);
}

/* Compressed transfers where every vertex is glossy in vertex order store
 * no slots. (Dense files keep them: 4 of 2504+ bytes per vertex, and their
 * layout stays that of version 2 before the bit.) */
static bool slots_implicit(const prt_transfer *t)
{
    if ((!t->glossy_cpca && !t->diffuse_cpca) || !t->glossy_count || t->glossy_count != t->vertex_count)
        return false;
    for (uint32_t v = 0; v < t->vertex_count; v++)
        if (t->glossy_slot[v] != (int32_t)v)
            return false;
    return true;
}

static uint32_t compressed_bits(const prt_transfer *t)
{
    uint32_t arrays = t->cpca_joint ? COMPRESSED_JOINT
                                    : (t->glossy_cpca ? COMPRESSED_GLOSSY : 0) | (t->diffuse_cpca ? COMPRESSED_DIFFUSE : 0);
    return arrays | (slots_implicit(t) ? SLOTS_IMPLICIT : 0);
}

uint64_t prt_file_transfer_bytes(const prt_transfer *t, uint32_t value_bytes)
{
    uint64_t vb = value_bytes;
    uint64_t slots = t->glossy_count && !slots_implicit(t) ? 4ull * t->vertex_count : 0;
    if (t->cpca_joint && t->diffuse_cpca && t->glossy_cpca) {
        const prt_cpca *d = t->diffuse_cpca;
        return slots + joint_section_bytes(d->clusters, d->pca, d->items, d->dim, t->glossy_cpca->dim,
                                           joint_id_bytes(d->clusters), JOINT_WEIGHT_BYTES, vb) -
               JOINT_HEADER_SIZE;
    }
    uint64_t diffuse = t->diffuse_cpca ? prt_cpca_bytes(t->diffuse_cpca, value_bytes) : vb * diffuse_count(t);
    uint64_t glossy = t->glossy_cpca ? prt_cpca_bytes(t->glossy_cpca, value_bytes) : vb * glossy_count(t);
    return slots + diffuse + glossy;
}

static uint64_t back_diffuse_count(const prt_transfer *t)
{
    return (uint64_t)t->back_count * (uint64_t)t->channels * coeffs(t->order);
}

static uint64_t back_glossy_count(const prt_transfer *t)
{
    return (uint64_t)t->back_glossy_count * (uint64_t)t->channels * coeffs(t->order) * coeffs(t->order);
}

static void half_error_of(const float *v, uint64_t n, double *max_rel, double *sum_sq)
{
    for (uint64_t i = 0; i < n; i++) {
        float x = v[i];
        if (x > 65504.0f)
            x = 65504.0f;
        if (x < -65504.0f)
            x = -65504.0f;
        /* Clamped values count with their full error. */
        double h = prt_half_to_float(prt_float_to_half(x)), a = fabs((double)v[i]);
        double e = fabs(h - v[i]) / (a > 0x1p-14 ? a : 0x1p-14);
        if (e > *max_rel)
            *max_rel = e;
        *sum_sq += e * e;
    }
}

void prt_transfer_half_error(const prt_transfer *t, double *max_rel, double *rms_rel)
{
    double mx = 0, sq = 0;
    uint64_t nd = t->diffuse ? diffuse_count(t) : 0, ng = t->glossy ? glossy_count(t) : 0;
    if (nd)
        half_error_of(t->diffuse, nd, &mx, &sq);
    if (ng)
        half_error_of(t->glossy, ng, &mx, &sq);
    uint64_t nb = t->back_diffuse ? back_diffuse_count(t) : 0, nbg = t->back_glossy ? back_glossy_count(t) : 0;
    if (nb)
        half_error_of(t->back_diffuse, nb, &mx, &sq);
    if (nbg)
        half_error_of(t->back_glossy, nbg, &mx, &sq);
    *max_rel = mx;
    *rms_rel = nd + ng + nb + nbg ? sqrt(sq / (double)(nd + ng + nb + nbg)) : 0;
}

static void round_half(float *v, uint64_t n)
{
    for (uint64_t i = 0; i < n; i++)
        v[i] = prt_half_to_float(prt_float_to_half(v[i]));
}

void prt_transfer_round_half(prt_transfer *t)
{
    if (t->diffuse)
        round_half(t->diffuse, diffuse_count(t));
    if (t->glossy)
        round_half(t->glossy, glossy_count(t));
    if (t->back_diffuse)
        round_half(t->back_diffuse, back_diffuse_count(t));
    if (t->back_glossy)
        round_half(t->back_glossy, back_glossy_count(t));
}

static bool all_finite(const float *v, uint64_t n)
{
    for (uint64_t i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return false;
    return true;
}

/* ---- Writing ---------------------------------------------------------- */

typedef struct section {
    uint32_t tag, index;
    uint64_t offset, size;
} section;

typedef struct out_file {
    section *sections;
    uint32_t count, capacity;
    uint64_t end; /* running end of the payload */
    unsigned char *buf;
    bool oom;
} out_file;

/* Two passes over the same code: the first (buf NULL) lays out sections, the
 * second writes them into the allocated buffer. */
static unsigned char *add_section(out_file *o, uint32_t tag, uint32_t index, uint64_t size)
{
    uint64_t off = align16(o->end);
    o->end = off + size;
    if (!o->buf) {
        if (o->count == o->capacity) {
            uint32_t cap = o->capacity ? 2 * o->capacity : 32;
            section *s = realloc(o->sections, cap * sizeof *s);
            if (!s) {
                o->oom = true;
                return NULL;
            }
            o->sections = s;
            o->capacity = cap;
        }
        o->sections[o->count++] = (section){tag, index, off, size};
        return NULL;
    }
    return o->buf + off;
}

static void write_floats(unsigned char *p, const float *v, uint64_t n, bool half)
{
    if (!p)
        return;
    if (!half) {
        memcpy(p, v, n * 4);
        return;
    }
    for (uint64_t i = 0; i < n; i++) {
        float x = v[i] > 65504.0f ? 65504.0f : v[i] < -65504.0f ? -65504.0f : v[i];
        uint16_t h = prt_float_to_half(x);
        memcpy(p + 2 * i, &h, 2);
    }
}

static void write_material(unsigned char *p, const prt_material *m)
{
    memset(p, 0, MATERIAL_SIZE);
    size_t n = strnlen(m->name, sizeof m->name - 1);
    memcpy(p, m->name, n);
    for (int k = 0; k < 4; k++)
        putf(p + 64 + 4 * k, m->base_color[k]);
    putf(p + 80, m->metallic);
    putf(p + 84, m->roughness);
    putf(p + 88, m->specular);
    put32(p + 92, (uint32_t)m->texture);
    put32(p + 96, (uint32_t)m->double_sided);
    for (int k = 0; k < 3; k++) {
        putf(p + 100 + 4 * k, m->rho_d[k]);
        putf(p + 112 + 4 * k, m->k_s[k]);
    }
    putf(p + 124, m->phong_s);
}

static void write_transfer_header(unsigned char *p, const prt_transfer *t, bool half)
{
    memset(p, 0, TRANSFER_HEADER_SIZE);
    put32(p + 0, (uint32_t)t->policy);
    put32(p + 4, (uint32_t)t->bounces);
    put32(p + 8, (uint32_t)t->order);
    put32(p + 12, (uint32_t)t->samples);
    put32(p + 16, t->seed);
    put32(p + 20, (uint32_t)t->channels);
    put32(p + 24, t->vertex_count);
    put32(p + 28, t->glossy_count);
    putf(p + 32, t->diffuse_stderr);
    putf(p + 36, t->glossy_stderr);
    put32(p + 40, half ? 2u : 4u); /* bytes per stored value */
    double mx = 0, rms = 0;
    if (half)
        prt_transfer_half_error(t, &mx, &rms);
    putf(p + 44, (float)mx);
    putf(p + 48, (float)rms);
    /* u16 at 52: which arrays are compressed (version 2); u16 at 54: the fit;
     * then the vertices refinement added and its threshold (zero in files
     * written before them: vertex sampling, no refinement). */
    put32(p + 52, compressed_bits(t) | (uint32_t)t->fit << 16);
    put32(p + 56, t->refined_vertices);
    putf(p + 60, t->refine_threshold);
}

bool prt_fit_record_present(const prt_fit_record *r)
{
    return r->sample_levels || r->sample_threshold != 0 || r->dense_triangles || r->smoothness != 0 ||
           r->max_depth || r->vertex_budget != 0 || r->smooth_refine || r->moved_samples;
}

static void write_fit_record(unsigned char *p, const prt_fit_record *r)
{
    if (!p)
        return;
    memset(p, 0, FIT_RECORD_SIZE);
    put32(p, (uint32_t)r->sample_levels);
    putf(p + 4, r->sample_threshold);
    put32(p + 8, r->dense_triangles);
    putf(p + 12, r->smoothness);
    put32(p + 16, (uint32_t)r->max_depth);
    putf(p + 20, r->vertex_budget);
    put32(p + 24, (uint32_t)r->smooth_refine);
    put32(p + 28, (uint32_t)r->moved_samples);
}

static void write_cpca(unsigned char *p, const prt_cpca *c, bool half)
{
    if (!p)
        return;
    memset(p, 0, CPCA_HEADER_SIZE);
    put32(p, c->clusters);
    put32(p + 4, c->pca);
    put32(p + 8, c->items);
    put32(p + 12, c->dim);
    putf(p + 16, c->rel_error);
    putf(p + 20, c->worst_error);
    put32(p + 24, c->worst_item);
    p += CPCA_HEADER_SIZE;
    memcpy(p, c->cluster, 4ull * c->items);
    p += 4ull * c->items;
    uint64_t nw = (uint64_t)c->items * c->pca, vb = half ? 2 : 4;
    write_floats(p, c->weights, nw, half);
    write_floats(p + nw * vb, c->basis, (uint64_t)c->clusters * (c->pca + 1) * c->dim, half);
}

/* Transfer t's joint section: ids and weights from the diffuse part (one
 * item per vertex; a glossy slot's equal its vertex's, checked by
 * validate), basis rows of both parts side by side. */
static void write_joint(unsigned char *p, const prt_transfer *t, bool half)
{
    if (!p)
        return;
    const prt_cpca *d = t->diffuse_cpca, *g = t->glossy_cpca;
    uint32_t idb = joint_id_bytes(d->clusters);
    memset(p, 0, JOINT_HEADER_SIZE);
    put32(p, d->clusters);
    put32(p + 4, d->pca);
    put32(p + 8, d->items);
    put32(p + 12, d->dim);
    put32(p + 16, g->dim);
    put32(p + 20, idb);
    put32(p + 24, JOINT_WEIGHT_BYTES);
    putf(p + 28, d->rel_error);
    putf(p + 32, d->worst_error);
    put32(p + 36, d->worst_item);
    putf(p + 40, g->rel_error);
    putf(p + 44, g->worst_error);
    put32(p + 48, g->worst_item);
    putf(p + 52, t->cpca_joint_weight);
    p += JOINT_HEADER_SIZE;
    for (uint32_t i = 0; i < d->items; i++)
        memcpy(p + (size_t)i * idb, &d->cluster[i], idb); /* little-endian: the low bytes */
    p += align4((uint64_t)d->items * idb);
    uint64_t nw = (uint64_t)d->items * d->pca, vb = half ? 2 : 4;
    write_floats(p, d->weights, nw, true);
    p += nw * JOINT_WEIGHT_BYTES;
    for (uint64_t r = 0; r < (uint64_t)d->clusters * (d->pca + 1); r++) {
        write_floats(p, d->basis + r * d->dim, d->dim, half);
        write_floats(p + vb * d->dim, g->basis + r * g->dim, g->dim, half);
        p += vb * ((uint64_t)d->dim + g->dim);
    }
}

static void lay_out(out_file *o, const prt_file *f, bool half)
{
    const prt_scene *s = &f->scene;
    uint64_t nv = s->vertex_count, vb = half ? 2 : 4;
    unsigned char *p;
    size_t src_len = strnlen(f->source, sizeof f->source);
    if ((p = add_section(o, TAG_SRC, 0, src_len)))
        memcpy(p, f->source, src_len);
    if ((p = add_section(o, TAG_POS, 0, nv * 12)))
        memcpy(p, s->positions, nv * 12);
    if ((p = add_section(o, TAG_NRM, 0, nv * 12)))
        memcpy(p, s->normals, nv * 12);
    if (s->uvs && (p = add_section(o, TAG_UV, 0, nv * 8)))
        memcpy(p, s->uvs, nv * 8);
    if (s->colors && (p = add_section(o, TAG_COL, 0, nv * 16)))
        memcpy(p, s->colors, nv * 16);
    if ((p = add_section(o, TAG_IDX, 0, (uint64_t)s->triangle_count * 12)))
        memcpy(p, s->indices, (uint64_t)s->triangle_count * 12);
    if ((p = add_section(o, TAG_VMAT, 0, nv * 4)))
        memcpy(p, s->vertex_material, nv * 4);
    if ((p = add_section(o, TAG_MATL, 0, (uint64_t)s->material_count * MATERIAL_SIZE)))
        for (uint32_t m = 0; m < s->material_count; m++)
            write_material(p + (uint64_t)m * MATERIAL_SIZE, &s->materials[m]);
    for (uint32_t k = 0; k < s->texture_count; k++) {
        const prt_texture *t = &s->textures[k];
        uint64_t bytes = (uint64_t)t->width * (uint64_t)t->height * 4;
        if ((p = add_section(o, TAG_TEX, k, TEXTURE_HEADER_SIZE + bytes))) {
            memset(p, 0, TEXTURE_HEADER_SIZE);
            put32(p, (uint32_t)t->width);
            put32(p + 4, (uint32_t)t->height);
            for (int c = 0; c < 3; c++)
                putf(p + 8 + 4 * c, t->average[c]);
            memcpy(p + TEXTURE_HEADER_SIZE, t->rgba, bytes);
        }
    }
    for (uint32_t k = 0; k < f->transfer_count; k++) {
        const prt_transfer *t = &f->transfers[k];
        if ((p = add_section(o, TAG_XFER, k, TRANSFER_HEADER_SIZE)))
            write_transfer_header(p, t, half);
        if (t->cpca_joint) {
            const prt_cpca *d = t->diffuse_cpca;
            write_joint(add_section(o, TAG_JCPC, k,
                                    joint_section_bytes(d->clusters, d->pca, d->items, d->dim, t->glossy_cpca->dim,
                                                        joint_id_bytes(d->clusters), JOINT_WEIGHT_BYTES, vb)),
                        t, half);
        } else if (t->diffuse_cpca) {
            write_cpca(add_section(o, TAG_DCPC, k, cpca_section_bytes(t->diffuse_cpca, vb)), t->diffuse_cpca, half);
        } else {
            p = add_section(o, TAG_DIFF, k, diffuse_count(t) * vb);
            write_floats(p, t->diffuse, diffuse_count(t), half);
        }
        if (t->glossy_count) {
            if (!slots_implicit(t) && (p = add_section(o, TAG_GSLT, k, nv * 4)))
                memcpy(p, t->glossy_slot, nv * 4);
            if (t->cpca_joint) {
            } else if (t->glossy_cpca) {
                write_cpca(add_section(o, TAG_GCPC, k, cpca_section_bytes(t->glossy_cpca, vb)), t->glossy_cpca,
                           half);
            } else {
                p = add_section(o, TAG_GLOS, k, glossy_count(t) * vb);
                write_floats(p, t->glossy, glossy_count(t), half);
            }
        }
        if (t->back_count) {
            const uint64_t nb = back_diffuse_count(t), nbg = back_glossy_count(t);
            p = add_section(o, TAG_BACK, k, BACK_HEADER_SIZE + 8ull * t->back_count + (nb + nbg) * vb);
            if (p) {
                put32(p, t->back_count);
                put32(p + 4, t->back_glossy_count);
                memcpy(p + BACK_HEADER_SIZE, t->back_vertex, 4ull * t->back_count);
                memcpy(p + BACK_HEADER_SIZE + 4ull * t->back_count, t->back_glossy_slot, 4ull * t->back_count);
                p += BACK_HEADER_SIZE + 8ull * t->back_count;
                write_floats(p, t->back_diffuse, nb, half);
                if (nbg)
                    write_floats(p + nb * vb, t->back_glossy, nbg, half);
            }
        }
        if (prt_fit_record_present(&t->fit_record))
            write_fit_record(add_section(o, TAG_FITP, k, FIT_RECORD_SIZE), &t->fit_record);
    }
}

/* A joint form: both parts, the same K and P, and every glossy slot with
 * the cluster and weights of the one vertex that has it. */
static bool joint_consistent(const prt_transfer *t)
{
    const prt_cpca *d = t->diffuse_cpca, *g = t->glossy_cpca;
    if (!d || !g || d->clusters != g->clusters || d->pca != g->pca)
        return false;
    uint32_t *seen = calloc((size_t)t->glossy_count + 1, sizeof *seen);
    bool ok = seen != NULL;
    for (uint32_t v = 0; ok && v < t->vertex_count; v++) {
        int32_t s = t->glossy_slot[v];
        if (s < 0)
            continue;
        ok = !seen[s]++ && g->cluster[s] == d->cluster[v] &&
             !memcmp(g->weights + (size_t)s * g->pca, d->weights + (size_t)v * d->pca, sizeof(float) * d->pca);
    }
    free(seen);
    return ok;
}

/* A compressed array's consistency with its transfer (what the reader checks). */
static bool cpca_consistent(const prt_cpca *c, uint32_t items, uint32_t dim, uint32_t max_clusters, uint32_t max_pca)
{
    if (c->items != items || c->dim != dim || !c->clusters || c->clusters > max_clusters || c->pca > max_pca ||
        c->pca > PRT_CPCA_MAX_PCA || !c->cluster || !c->weights || !c->basis || !isfinite(c->rel_error) ||
        !isfinite(c->worst_error) || c->rel_error < 0 || c->worst_error < 0 || c->worst_item >= items)
        return false;
    for (uint32_t i = 0; i < items; i++)
        if (c->cluster[i] >= c->clusters)
            return false;
    return all_finite(c->weights, (uint64_t)items * c->pca) &&
           all_finite(c->basis, (uint64_t)c->clusters * (c->pca + 1) * dim);
}

/* What the reader will check, checked before writing so that a bad bake is
 * caught where it happens. */
static bool check_for_write(const char *path, const prt_file *f, prt_error *err)
{
    const prt_scene *s = &f->scene;
    if (!s->vertex_count || !s->triangle_count || !s->positions || !s->normals || !s->indices ||
        !s->vertex_material || !s->material_count || !s->materials)
        return prt_fail(err, "%s: cannot write: the scene is empty or incomplete", path);
    for (uint64_t i = 0; i < 3 * (uint64_t)s->triangle_count; i++)
        if (s->indices[i] >= s->vertex_count)
            return prt_fail(err, "%s: cannot write: index %u out of range", path, s->indices[i]);
    for (uint32_t v = 0; v < s->vertex_count; v++)
        if (s->vertex_material[v] >= s->material_count)
            return prt_fail(err, "%s: cannot write: vertex %u has material %u of %u", path, v,
                            s->vertex_material[v], s->material_count);
    for (uint32_t m = 0; m < s->material_count; m++)
        if (s->materials[m].texture < -1 || s->materials[m].texture >= (int32_t)s->texture_count)
            return prt_fail(err, "%s: cannot write: material %u has texture %d of %u", path, m,
                            s->materials[m].texture, s->texture_count);
    for (uint32_t k = 0; k < s->texture_count; k++)
        if (s->textures[k].width <= 0 || s->textures[k].height <= 0 || !s->textures[k].rgba)
            return prt_fail(err, "%s: cannot write: texture %u is empty", path, k);
    for (uint32_t k = 0; k < f->transfer_count; k++) {
        const prt_transfer *t = &f->transfers[k];
        if ((unsigned)t->policy >= PRT_POLICY_COUNT || t->order < 1 || t->order > MAX_ORDER ||
            (t->channels != 1 && t->channels != 3) || t->vertex_count != s->vertex_count ||
            (!t->diffuse && !t->diffuse_cpca) || t->glossy_count > t->vertex_count ||
            (t->glossy_count && ((!t->glossy && !t->glossy_cpca) || !t->glossy_slot)) ||
            (t->glossy_cpca && !t->glossy_count) ||
            !isfinite(t->diffuse_stderr) || !isfinite(t->glossy_stderr) || t->diffuse_stderr < 0 ||
            t->glossy_stderr < 0 || t->bounces < 0 || t->samples < 0)
            return prt_fail(err, "%s: cannot write: transfer %u is inconsistent with the scene", path, k);
        for (uint32_t j = 0; j < k; j++)
            if (f->transfers[j].policy == t->policy)
                return prt_fail(err, "%s: cannot write: two %s transfers", path, prt_policy_name(t->policy));
        if ((!t->diffuse_cpca && !all_finite(t->diffuse, diffuse_count(t))) ||
            (t->glossy_count && !t->glossy_cpca && !all_finite(t->glossy, glossy_count(t))))
            return prt_fail(err, "%s: cannot write: transfer %u has NaN or infinite values", path, k);
        uint32_t n2 = (uint32_t)coeffs(t->order), ch = (uint32_t)t->channels;
        /* A joint fit's K and P are bounded by its items (the vertices) and
         * its dimension (both parts'), not by either part's. */
        uint32_t dd = ch * n2, dg = ch * n2 * n2, nv = t->vertex_count;
        bool joint = t->cpca_joint;
        if ((t->glossy_cpca && !cpca_consistent(t->glossy_cpca, t->glossy_count, dg, joint ? nv : t->glossy_count,
                                                joint ? dd + dg : dg)) ||
            (t->diffuse_cpca && !cpca_consistent(t->diffuse_cpca, nv, dd, nv, joint ? dd + dg : dd)))
            return prt_fail(err, "%s: cannot write: transfer %u's compressed form is inconsistent", path, k);
        if (t->glossy_count)
            for (uint32_t v = 0; v < t->vertex_count; v++)
                if (t->glossy_slot[v] < -1 || t->glossy_slot[v] >= (int32_t)t->glossy_count)
                    return prt_fail(err, "%s: cannot write: glossy slot %d of vertex %u out of range", path,
                                    t->glossy_slot[v], v);
        if (t->cpca_joint && !joint_consistent(t))
            return prt_fail(err, "%s: cannot write: transfer %u's joint compressed form is inconsistent", path, k);
        if (t->back_count) {
            bool bad = t->back_count > t->vertex_count || t->back_glossy_count > t->back_count || !t->back_vertex ||
                       !t->back_diffuse || !t->back_glossy_slot || (t->back_glossy_count && !t->back_glossy);
            for (uint32_t b = 0; !bad && b < t->back_count; b++)
                bad = t->back_vertex[b] >= t->vertex_count || (b && t->back_vertex[b] <= t->back_vertex[b - 1]) ||
                      t->back_glossy_slot[b] < -1 || t->back_glossy_slot[b] >= (int32_t)t->back_glossy_count;
            if (bad || !all_finite(t->back_diffuse, back_diffuse_count(t)) ||
                (t->back_glossy_count && !all_finite(t->back_glossy, back_glossy_count(t))))
                return prt_fail(err, "%s: cannot write: the back sides of transfer %u are inconsistent", path, k);
        }
    }
    return true;
}

bool prt_file_write(const char *path, const prt_file *f, const prt_write_options *opt, prt_error *err)
{
    bool half = opt && opt->half;
    if (!check_for_write(path, f, err))
        return false;
    out_file o = {0};
    o.end = HEADER_SIZE; /* the table goes right after the header; sized in the first pass */
    lay_out(&o, f, half);
    if (o.oom || !o.sections) {
        free(o.sections);
        return prt_fail(err, "%s: out of memory", path);
    }
    /* Second pass: shift everything past the section table. */
    uint64_t table = HEADER_SIZE, table_size = (uint64_t)o.count * ENTRY_SIZE;
    uint64_t first = align16(table + table_size);
    uint32_t count = o.count;
    section *laid = o.sections;
    uint64_t shift = first - HEADER_SIZE;
    uint64_t total = o.end + shift;
    if (total > SIZE_MAX) {
        free(laid);
        return prt_fail(err, "%s: too large for this machine", path);
    }
    unsigned char *buf = calloc(1, (size_t)total);
    if (!buf) {
        free(laid);
        return prt_fail(err, "%s: out of memory (%llu bytes)", path, (unsigned long long)total);
    }
    out_file w = {.buf = buf, .end = first, .capacity = 0};
    lay_out(&w, f, half);
    /* Same layout, shifted by a multiple of 16: record the final offsets. */
    memcpy(buf, magic, 8);
    put32(buf + 8, PRT_FILE_VERSION);
    put32(buf + 12, HEADER_SIZE);
    put64(buf + 16, total);
    const prt_scene *s = &f->scene;
    uint32_t flags = (half ? FLAG_HALF : 0) | (s->uvs ? FLAG_UVS : 0) | (s->colors ? FLAG_COLORS : 0);
    put32(buf + 32, flags);
    put32(buf + 36, count);
    put64(buf + 40, table);
    put32(buf + 48, s->vertex_count);
    put32(buf + 52, s->triangle_count);
    put32(buf + 56, s->material_count);
    put32(buf + 60, s->texture_count);
    put32(buf + 64, f->transfer_count);
    for (int k = 0; k < 3; k++) {
        putf(buf + 68 + 4 * k, s->bounds_min[k]);
        putf(buf + 80 + 4 * k, s->bounds_max[k]);
    }
    for (uint32_t k = 0; k < count; k++) {
        unsigned char *e = buf + table + (uint64_t)k * ENTRY_SIZE;
        put32(e, laid[k].tag);
        put32(e + 4, laid[k].index);
        put64(e + 8, laid[k].offset + shift);
        put64(e + 16, laid[k].size);
    }
    free(laid);
    put64(buf + 24, fnv1a64(buf + 32, (size_t)total - 32));
    bool ok = prt_write_file_atomic(path, buf, (size_t)total, err);
    free(buf);
    return ok;
}

/* ---- Reading ---------------------------------------------------------- */

typedef struct in_file {
    uint32_t version;
    const char *path;
    const unsigned char *data;
    uint64_t size;
    uint32_t count;
    const unsigned char *table;
    prt_error *err;
} in_file;

#define CORRUPT(in, fmt, ...) (prt_fail((in)->err, "%s: corrupt .prt: " fmt, (in)->path, ##__VA_ARGS__), false)

/* Finds section (tag, index) and checks its size is exactly `expect`
 * (UINT64_MAX: any size). Missing optional sections give *p = NULL. */
static bool find_section(in_file *in, uint32_t tag, uint32_t index, uint64_t expect, bool required,
                         const unsigned char **p, uint64_t *size)
{
    *p = NULL;
    if (size)
        *size = 0;
    for (uint32_t k = 0; k < in->count; k++) {
        const unsigned char *e = in->table + (uint64_t)k * ENTRY_SIZE;
        if (get32(e) != tag || get32(e + 4) != index)
            continue;
        uint64_t off = get64(e + 8), sz = get64(e + 16);
        char name[5] = {(char)(tag & 255), (char)(tag >> 8 & 255), (char)(tag >> 16 & 255), (char)(tag >> 24), 0};
        if (off > in->size || sz > in->size - off)
            return CORRUPT(in, "section '%s' %u (offset %llu, %llu bytes) runs past the end of the file", name, index,
                           (unsigned long long)off, (unsigned long long)sz);
        if (expect != UINT64_MAX && sz != expect)
            return CORRUPT(in, "section '%s' %u has %llu bytes, expected %llu", name, index,
                           (unsigned long long)sz, (unsigned long long)expect);
        *p = in->data + off;
        if (size)
            *size = sz;
        return true;
    }
    if (required) {
        char name[5] = {(char)(tag & 255), (char)(tag >> 8 & 255), (char)(tag >> 16 & 255), (char)(tag >> 24), 0};
        return CORRUPT(in, "section '%s' %u is missing", name, index);
    }
    return true;
}

static void *dup_bytes(const void *p, uint64_t n)
{
    void *q = malloc((size_t)n + 1);
    if (q && n)
        memcpy(q, p, (size_t)n);
    return q;
}

static float *read_values(const unsigned char *p, uint64_t n, uint32_t value_bytes)
{
    float *v = malloc((size_t)n * sizeof *v + 1);
    if (!v)
        return NULL;
    if (value_bytes == 4)
        memcpy(v, p, (size_t)n * 4);
    else
        for (uint64_t i = 0; i < n; i++) {
            uint16_t h;
            memcpy(&h, p + 2 * i, 2);
            v[i] = prt_half_to_float(h);
        }
    return v;
}

/* A compressed section (tag, k) of `items` items of dim values into *out. */
static bool read_cpca(in_file *in, uint32_t tag, uint32_t k, uint32_t items, uint32_t dim, uint32_t value_bytes,
                      prt_cpca **out)
{
    const char *what = tag == TAG_GCPC ? "glossy" : "diffuse";
    const unsigned char *p;
    uint64_t sz;
    if (!find_section(in, tag, k, UINT64_MAX, true, &p, &sz))
        return false;
    if (sz < CPCA_HEADER_SIZE)
        return CORRUPT(in, "transfer %u: compressed %s section too short", k, what);
    uint32_t K = get32(p), P = get32(p + 4), n = get32(p + 8), d = get32(p + 12);
    if (n != items || d != dim)
        return CORRUPT(in, "transfer %u: compressed %s holds %u items of %u values, expected %u of %u", k, what, n, d,
                       items, dim);
    if (!K || K > n || P > d || P > PRT_CPCA_MAX_PCA)
        return CORRUPT(in, "transfer %u: compressed %s has %u clusters and %u basis vectors for %u items of %u values",
                       k, what, K, P, n, d);
    /* Every factor < 2^32 and P + 1 <= 65: no overflow below 2^64. */
    prt_cpca shape = {.clusters = K, .pca = P, .items = n, .dim = d};
    if (sz != cpca_section_bytes(&shape, value_bytes))
        return CORRUPT(in, "transfer %u: compressed %s section has %llu bytes, expected %llu", k, what,
                       (unsigned long long)sz, (unsigned long long)cpca_section_bytes(&shape, value_bytes));
    prt_cpca *c = calloc(1, sizeof *c);
    if (!c || !prt_cpca_alloc(c, K, P, n, d)) {
        free(c);
        return prt_fail(in->err, "%s: out of memory", in->path);
    }
    *out = c;
    c->rel_error = getf(p + 16);
    c->worst_error = getf(p + 20);
    c->worst_item = get32(p + 24);
    if (!(c->rel_error >= 0) || !(c->worst_error >= 0) || !isfinite(c->rel_error) || !isfinite(c->worst_error) ||
        c->worst_item >= n)
        return CORRUPT(in, "transfer %u: compressed %s has bad error figures", k, what);
    p += CPCA_HEADER_SIZE;
    memcpy(c->cluster, p, 4ull * n);
    for (uint32_t i = 0; i < n; i++)
        if (c->cluster[i] >= K)
            return CORRUPT(in, "transfer %u: compressed %s item %u in cluster %u of %u", k, what, i, c->cluster[i], K);
    p += 4ull * n;
    uint64_t nw = (uint64_t)n * P, nb = (uint64_t)K * (P + 1) * d;
    float *w = read_values(p, nw, value_bytes), *b = read_values(p + nw * value_bytes, nb, value_bytes);
    if (!w || !b) {
        free(w);
        free(b);
        return prt_fail(in->err, "%s: out of memory", in->path);
    }
    free(c->weights);
    free(c->basis);
    c->weights = w;
    c->basis = b;
    if (!all_finite(w, nw) || !all_finite(b, nb))
        return CORRUPT(in, "transfer %u: compressed %s has NaN or infinite values", k, what);
    return true;
}

/* Transfer k's joint section ('JCPC', after its glossy slots are read)
 * into t->diffuse_cpca (one item per vertex) and t->glossy_cpca (one per
 * glossy slot, with its vertex's id and weights). */
static bool read_joint(in_file *in, uint32_t k, uint32_t value_bytes, prt_transfer *t)
{
    const unsigned char *p;
    uint64_t sz;
    if (!find_section(in, TAG_JCPC, k, UINT64_MAX, true, &p, &sz))
        return false;
    if (sz < JOINT_HEADER_SIZE)
        return CORRUPT(in, "transfer %u: joint compressed section too short", k);
    uint32_t n2 = (uint32_t)coeffs(t->order), ch = (uint32_t)t->channels, nv = t->vertex_count, G = t->glossy_count;
    uint32_t K = get32(p), P = get32(p + 4), n = get32(p + 8), dd = get32(p + 12), dg = get32(p + 16);
    uint32_t idb = get32(p + 20), wb = get32(p + 24);
    if (n != nv || dd != ch * n2 || dg != ch * n2 * n2)
        return CORRUPT(in, "transfer %u: joint compressed section holds %u items of %u + %u values, expected %u of %u + %u",
                       k, n, dd, dg, nv, ch * n2, ch * n2 * n2);
    if (!K || K > n || P > dd + dg || P > PRT_CPCA_MAX_PCA || (idb != 1 && idb != 2 && idb != 4) ||
        (idb < 4 && K > 1u << (8 * idb)) || (wb != 2 && wb != 4))
        return CORRUPT(in, "transfer %u: joint compressed section has K %u, P %u, %u-byte ids, %u-byte weights", k, K,
                       P, idb, wb);
    uint64_t want = joint_section_bytes(K, P, n, dd, dg, idb, wb, value_bytes);
    if (sz != want)
        return CORRUPT(in, "transfer %u: joint compressed section has %llu bytes, expected %llu", k,
                       (unsigned long long)sz, (unsigned long long)want);
    prt_cpca *d = calloc(1, sizeof *d), *g = calloc(1, sizeof *g);
    bool allocated = d && g && prt_cpca_alloc(d, K, P, nv, dd) && prt_cpca_alloc(g, K, P, G, dg);
    t->diffuse_cpca = d;
    t->glossy_cpca = g;
    t->cpca_joint = true;
    if (!allocated)
        return prt_fail(in->err, "%s: out of memory", in->path);
    d->rel_error = getf(p + 28);
    d->worst_error = getf(p + 32);
    d->worst_item = get32(p + 36);
    g->rel_error = getf(p + 40);
    g->worst_error = getf(p + 44);
    g->worst_item = get32(p + 48);
    t->cpca_joint_weight = getf(p + 52);
    if (!(d->rel_error >= 0) || !(d->worst_error >= 0) || !isfinite(d->rel_error) || !isfinite(d->worst_error) ||
        !(g->rel_error >= 0) || !(g->worst_error >= 0) || !isfinite(g->rel_error) || !isfinite(g->worst_error) ||
        d->worst_item >= nv || g->worst_item >= G || !(t->cpca_joint_weight > 0) || !isfinite(t->cpca_joint_weight))
        return CORRUPT(in, "transfer %u: joint compressed section has bad error figures", k);
    p += JOINT_HEADER_SIZE;
    for (uint32_t i = 0; i < nv; i++) {
        uint32_t id = 0;
        memcpy(&id, p + (size_t)i * idb, idb);
        if (id >= K)
            return CORRUPT(in, "transfer %u: joint compressed item %u in cluster %u of %u", k, i, id, K);
        d->cluster[i] = id;
    }
    p += align4((uint64_t)nv * idb);
    uint64_t nw = (uint64_t)nv * P;
    float *w = read_values(p, nw, wb);
    if (!w)
        return prt_fail(in->err, "%s: out of memory", in->path);
    free(d->weights);
    d->weights = w;
    p += nw * wb;
    for (uint64_t r = 0; r < (uint64_t)K * (P + 1); r++) {
        float *bd = read_values(p, dd, value_bytes), *bg = read_values(p + (uint64_t)dd * value_bytes, dg, value_bytes);
        if (bd && bg) {
            memcpy(d->basis + r * dd, bd, sizeof(float) * dd);
            memcpy(g->basis + r * dg, bg, sizeof(float) * dg);
        }
        free(bd);
        free(bg);
        if (!bd || !bg)
            return prt_fail(in->err, "%s: out of memory", in->path);
        p += (uint64_t)value_bytes * (dd + dg);
    }
    if (!all_finite(w, nw) || !all_finite(d->basis, (uint64_t)K * (P + 1) * dd) ||
        !all_finite(g->basis, (uint64_t)K * (P + 1) * dg))
        return CORRUPT(in, "transfer %u: joint compressed section has NaN or infinite values", k);
    /* Each glossy slot takes its vertex's id and weights: one vertex per slot. */
    uint32_t *seen = calloc((size_t)G + 1, sizeof *seen);
    if (!seen)
        return prt_fail(in->err, "%s: out of memory", in->path);
    uint32_t covered = 0;
    for (uint32_t v = 0; v < nv; v++) {
        int32_t s = t->glossy_slot[v];
        if (s < 0)
            continue;
        if (seen[s]++) {
            free(seen);
            return CORRUPT(in, "transfer %u: glossy slot %d of a joint compressed form has two vertices", k, s);
        }
        covered++;
        g->cluster[s] = d->cluster[v];
        memcpy(g->weights + (size_t)s * P, d->weights + (size_t)v * P, sizeof(float) * P);
    }
    free(seen);
    if (covered != G)
        return CORRUPT(in, "transfer %u: joint compressed form needs one vertex per glossy slot", k);
    return true;
}

/* The optional back sides of transfer k (section 'BACK'). */
static bool read_back(in_file *in, uint32_t k, uint32_t value_bytes, prt_transfer *t)
{
    const unsigned char *p;
    uint64_t size;
    if (!find_section(in, TAG_BACK, k, UINT64_MAX, false, &p, &size))
        return false;
    if (!p)
        return true;
    if (size < BACK_HEADER_SIZE)
        return CORRUPT(in, "transfer %u: back-side section too short", k);
    t->back_count = get32(p);
    t->back_glossy_count = get32(p + 4);
    if (t->back_count == 0 || t->back_count > t->vertex_count || t->back_glossy_count > t->back_count)
        return CORRUPT(in, "transfer %u has %u back sides (%u glossy) for %u vertices", k, t->back_count,
                       t->back_glossy_count, t->vertex_count);
    const uint64_t nb = back_diffuse_count(t), nbg = back_glossy_count(t);
    if (size != BACK_HEADER_SIZE + 8ull * t->back_count + (nb + nbg) * value_bytes)
        return CORRUPT(in, "transfer %u: back-side section has %llu bytes", k, (unsigned long long)size);
    p += BACK_HEADER_SIZE;
    if (!(t->back_vertex = dup_bytes(p, 4ull * t->back_count)) ||
        !(t->back_glossy_slot = dup_bytes(p + 4ull * t->back_count, 4ull * t->back_count)))
        return prt_fail(in->err, "%s: out of memory", in->path);
    for (uint32_t b = 0; b < t->back_count; b++)
        if (t->back_vertex[b] >= t->vertex_count || (b && t->back_vertex[b] <= t->back_vertex[b - 1]) ||
            t->back_glossy_slot[b] < -1 || t->back_glossy_slot[b] >= (int32_t)t->back_glossy_count)
            return CORRUPT(in, "transfer %u: back side %u has vertex %u and glossy slot %d", k, b, t->back_vertex[b],
                           t->back_glossy_slot[b]);
    p += 8ull * t->back_count;
    if (!(t->back_diffuse = read_values(p, nb, value_bytes)) ||
        (nbg && !(t->back_glossy = read_values(p + nb * value_bytes, nbg, value_bytes))))
        return prt_fail(in->err, "%s: out of memory", in->path);
    if (!all_finite(t->back_diffuse, nb) || (nbg && !all_finite(t->back_glossy, nbg)))
        return CORRUPT(in, "transfer %u has NaN or infinite back-side values", k);
    return true;
}

/* The optional fit-parameters record of transfer k (section 'FITP'). */
static bool read_fit_record(in_file *in, uint32_t k, const prt_transfer *t, prt_fit_record *r)
{
    const unsigned char *p;
    memset(r, 0, sizeof *r);
    if (!find_section(in, TAG_FITP, k, FIT_RECORD_SIZE, false, &p, NULL))
        return false;
    if (!p)
        return true;
    r->sample_levels = (int32_t)get32(p);
    r->sample_threshold = getf(p + 4);
    r->dense_triangles = get32(p + 8);
    r->smoothness = getf(p + 12);
    r->max_depth = (int32_t)get32(p + 16);
    r->vertex_budget = getf(p + 20);
    r->smooth_refine = (int32_t)get32(p + 24);
    r->moved_samples = (int32_t)get32(p + 28);
    const float f[3] = {r->sample_threshold, r->smoothness, r->vertex_budget};
    for (int i = 0; i < 3; i++)
        if (!(f[i] >= 0) || !isfinite(f[i]))
            return CORRUPT(in, "transfer %u's fit record has a bad threshold, smoothness or budget", k);
    if (r->sample_levels < 0 || r->sample_levels > 16 || r->max_depth < 0 || r->max_depth > 64 ||
        (r->smooth_refine != 0 && r->smooth_refine != 1) || (r->moved_samples != 0 && r->moved_samples != 1) ||
        (r->dense_triangles > 0 && t->fit != PRT_FIT_LEAST_SQUARES))
        return CORRUPT(in, "transfer %u's fit record has %d sample levels, %d rounds, %u dense triangles", k,
                       r->sample_levels, r->max_depth, r->dense_triangles);
    return true;
}

static bool read_transfer(in_file *in, uint32_t k, uint32_t nv, uint32_t flags, prt_transfer *t)
{
    const unsigned char *h, *p;
    if (!find_section(in, TAG_XFER, k, TRANSFER_HEADER_SIZE, true, &h, NULL))
        return false;
    uint32_t policy = get32(h), value_bytes = get32(h + 40);
    uint32_t compressed = in->version >= 2 ? get32(h + 52) & 0xffffu : 0;
    t->policy = (prt_policy)policy;
    t->bounces = (int32_t)get32(h + 4);
    t->order = (int32_t)get32(h + 8);
    t->samples = (int32_t)get32(h + 12);
    t->seed = get32(h + 16);
    t->channels = (int32_t)get32(h + 20);
    t->vertex_count = get32(h + 24);
    t->glossy_count = get32(h + 28);
    t->diffuse_stderr = getf(h + 32);
    t->glossy_stderr = getf(h + 36);
    t->half_max_rel_error = getf(h + 44);
    t->half_rms_rel_error = getf(h + 48);
    t->fit = (int32_t)(get32(h + 52) >> 16);
    t->refined_vertices = get32(h + 56);
    t->refine_threshold = getf(h + 60);
    if (policy >= PRT_POLICY_COUNT)
        return CORRUPT(in, "transfer %u has unknown policy %u", k, policy);
    if (t->fit != PRT_FIT_VERTEX && t->fit != PRT_FIT_LEAST_SQUARES)
        return CORRUPT(in, "transfer %u has unknown fit %d", k, t->fit);
    if (t->refined_vertices > nv || !(t->refine_threshold >= 0) || !isfinite(t->refine_threshold))
        return CORRUPT(in, "transfer %u has bad refinement figures", k);
    if (t->order < 1 || t->order > MAX_ORDER)
        return CORRUPT(in, "transfer %u has SH order %d (1 to %d)", k, t->order, MAX_ORDER);
    if (t->channels != 1 && t->channels != 3)
        return CORRUPT(in, "transfer %u has %d channels (1 or 3)", k, t->channels);
    if (t->bounces < 0 || t->samples < 0)
        return CORRUPT(in, "transfer %u has negative samples or bounces", k);
    if (t->vertex_count != nv)
        return CORRUPT(in, "transfer %u has %u vertices, the mesh %u", k, t->vertex_count, nv);
    if (t->glossy_count > nv)
        return CORRUPT(in, "transfer %u has %u glossy vertices of %u", k, t->glossy_count, nv);
    if (value_bytes != ((flags & FLAG_HALF) ? 2u : 4u))
        return CORRUPT(in, "transfer %u stores %u-byte values, the header says %s", k, value_bytes,
                       (flags & FLAG_HALF) ? "float16" : "float32");
    if (compressed & ~(COMPRESSED_GLOSSY | COMPRESSED_DIFFUSE | COMPRESSED_JOINT | SLOTS_IMPLICIT))
        return CORRUPT(in, "transfer %u has unknown compression bits 0x%x", k, compressed);
    if ((compressed & COMPRESSED_JOINT) && (compressed & (COMPRESSED_GLOSSY | COMPRESSED_DIFFUSE)))
        return CORRUPT(in, "transfer %u is compressed both jointly and per array", k);
    if ((compressed & (COMPRESSED_GLOSSY | COMPRESSED_JOINT)) && !t->glossy_count)
        return CORRUPT(in, "transfer %u has compressed glossy data but no glossy vertices", k);
    if ((compressed & SLOTS_IMPLICIT) && t->glossy_count != nv)
        return CORRUPT(in, "transfer %u has implicit glossy slots but %u glossy vertices of %u", k, t->glossy_count,
                       nv);
    if (!(t->diffuse_stderr >= 0) || !(t->glossy_stderr >= 0) || !isfinite(t->diffuse_stderr) ||
        !isfinite(t->glossy_stderr) || !(t->half_max_rel_error >= 0) || !(t->half_rms_rel_error >= 0) ||
        !isfinite(t->half_max_rel_error) || !isfinite(t->half_rms_rel_error))
        return CORRUPT(in, "transfer %u has bad error figures", k);
    /* All sizes below are < 2^52 (counts < 2^32, channels <= 3, order <= 16). */
    uint64_t nd = diffuse_count(t), ng = glossy_count(t);
    uint32_t n2 = (uint32_t)coeffs(t->order), ch = (uint32_t)t->channels;
    /* Slots first: a joint section's glossy part is gathered through them. */
    if (!(t->glossy_slot = malloc((size_t)nv * 4 + 1)))
        return prt_fail(in->err, "%s: out of memory", in->path);
    if (!t->glossy_count) { /* still a slot array for consumers, all -1 */
        for (uint32_t v = 0; v < nv; v++)
            t->glossy_slot[v] = -1;
    } else if (compressed & SLOTS_IMPLICIT) {
        for (uint32_t v = 0; v < nv; v++)
            t->glossy_slot[v] = (int32_t)v;
    } else {
        if (!find_section(in, TAG_GSLT, k, (uint64_t)nv * 4, true, &p, NULL))
            return false;
        memcpy(t->glossy_slot, p, (size_t)nv * 4);
        for (uint32_t v = 0; v < nv; v++)
            if (t->glossy_slot[v] < -1 || t->glossy_slot[v] >= (int32_t)t->glossy_count)
                return CORRUPT(in, "transfer %u: vertex %u has glossy slot %d of %u", k, v, t->glossy_slot[v],
                               t->glossy_count);
    }
    if (compressed & (COMPRESSED_DIFFUSE | COMPRESSED_JOINT)) {
        if (compressed & COMPRESSED_JOINT) {
            if (!read_joint(in, k, value_bytes, t))
                return false;
        } else if (!read_cpca(in, TAG_DCPC, k, nv, ch * n2, value_bytes, &t->diffuse_cpca))
            return false;
        /* The dense diffuse array is small: rebuilt for every consumer. */
        if (!(t->diffuse = malloc((size_t)nd * sizeof(float) + 1)))
            return prt_fail(in->err, "%s: out of memory", in->path);
        prt_cpca_reconstruct_all(t->diffuse_cpca, t->diffuse);
        if (!all_finite(t->diffuse, nd))
            return CORRUPT(in, "transfer %u's compressed diffuse values overflow", k);
    } else {
        if (!find_section(in, TAG_DIFF, k, nd * value_bytes, true, &p, NULL))
            return false;
        if (!(t->diffuse = read_values(p, nd, value_bytes)))
            return prt_fail(in->err, "%s: out of memory", in->path);
        if (!all_finite(t->diffuse, nd))
            return CORRUPT(in, "transfer %u has NaN or infinite diffuse values", k);
    }
    if (t->glossy_count && !(compressed & COMPRESSED_JOINT)) {
        if (compressed & COMPRESSED_GLOSSY) { /* stays compressed: the renderer relights it so */
            if (!read_cpca(in, TAG_GCPC, k, t->glossy_count, ch * n2 * n2, value_bytes, &t->glossy_cpca))
                return false;
        } else {
            if (!find_section(in, TAG_GLOS, k, ng * value_bytes, true, &p, NULL))
                return false;
            if (!(t->glossy = read_values(p, ng, value_bytes)))
                return prt_fail(in->err, "%s: out of memory", in->path);
            if (!all_finite(t->glossy, ng))
                return CORRUPT(in, "transfer %u has NaN or infinite glossy values", k);
        }
    }
    return read_back(in, k, value_bytes, t) && read_fit_record(in, k, t, &t->fit_record);
}

static bool read_material(in_file *in, const unsigned char *p, uint32_t index, uint32_t texture_count,
                          prt_material *m)
{
    memset(m, 0, sizeof *m);
    memcpy(m->name, p, 63);
    m->name[63] = 0;
    for (int k = 0; k < 4; k++)
        m->base_color[k] = getf(p + 64 + 4 * k);
    m->metallic = getf(p + 80);
    m->roughness = getf(p + 84);
    m->specular = getf(p + 88);
    m->texture = (int32_t)get32(p + 92);
    m->double_sided = (int32_t)get32(p + 96);
    for (int k = 0; k < 3; k++) {
        m->rho_d[k] = getf(p + 100 + 4 * k);
        m->k_s[k] = getf(p + 112 + 4 * k);
    }
    m->phong_s = getf(p + 124);
    float all[16] = {m->base_color[0], m->base_color[1], m->base_color[2], m->base_color[3], m->metallic,
                     m->roughness, m->specular, m->rho_d[0], m->rho_d[1], m->rho_d[2], m->k_s[0], m->k_s[1],
                     m->k_s[2], m->phong_s, 0, 0};
    if (!all_finite(all, 16) || m->phong_s < 0)
        return CORRUPT(in, "material %u has NaN, infinite or negative factors", index);
    if (m->texture < -1 || m->texture >= (int32_t)texture_count)
        return CORRUPT(in, "material %u uses texture %d of %u", index, m->texture, texture_count);
    return true;
}

static bool parse(in_file *in, prt_file *f)
{
    const unsigned char *d = in->data;
    if (in->size < 8 || memcmp(d, magic, 8) != 0)
        return prt_fail(in->err, "%s: not a .prt file (bad magic)", in->path);
    if (in->size < 32)
        return CORRUPT(in, "truncated header (%llu bytes)", (unsigned long long)in->size);
    uint32_t version = get32(d + 8);
    if (version < 1 || version > PRT_FILE_VERSION)
        return prt_fail(in->err, "%s: .prt format version %u, this prt reads versions 1 to %u%s", in->path, version,
                        PRT_FILE_VERSION, version > PRT_FILE_VERSION ? " (re-bake or update prt)" : "");
    in->version = version;
    if (get64(d + 16) != in->size)
        return CORRUPT(in, "the header says %llu bytes, the file has %llu (truncated or appended to)",
                       (unsigned long long)get64(d + 16), (unsigned long long)in->size);
    if (get32(d + 12) != HEADER_SIZE || in->size < HEADER_SIZE)
        return CORRUPT(in, "bad header size");
    if (fnv1a64(d + 32, (size_t)in->size - 32) != get64(d + 24))
        return CORRUPT(in, "checksum mismatch (the file was damaged after writing)");

    /* The checksum matched, but validate everything anyway: a file can be
     * crafted, and a checksum says nothing about the writer's bugs. */
    uint32_t flags = get32(d + 32);
    in->count = get32(d + 36);
    uint64_t table = get64(d + 40);
    if (flags & ~(FLAG_HALF | FLAG_UVS | FLAG_COLORS))
        return CORRUPT(in, "unknown flags 0x%x", flags);
    if (table > in->size || (uint64_t)in->count * ENTRY_SIZE > in->size - table)
        return CORRUPT(in, "section table runs past the end of the file");
    in->table = d + table;
    prt_scene *s = &f->scene;
    uint32_t nv = get32(d + 48), nt = get32(d + 52), nm = get32(d + 56), ntex = get32(d + 60);
    uint32_t nx = get32(d + 64);
    for (int k = 0; k < 3; k++) {
        s->bounds_min[k] = getf(d + 68 + 4 * k);
        s->bounds_max[k] = getf(d + 80 + 4 * k);
    }
    if (!nv || !nt || !nm)
        return CORRUPT(in, "no vertices, triangles or materials");
    if (!all_finite(s->bounds_min, 3) || !all_finite(s->bounds_max, 3))
        return CORRUPT(in, "NaN bounds");
    /* Every count must be backed by sections inside the file, so corrupt
     * counts fail on size before anything is allocated. */
    if ((uint64_t)ntex * TEXTURE_HEADER_SIZE > in->size || (uint64_t)nx * TRANSFER_HEADER_SIZE > in->size)
        return CORRUPT(in, "texture or transfer count too large for the file");

    const unsigned char *p;
    uint64_t sz;
    if (!find_section(in, TAG_SRC, 0, UINT64_MAX, false, &p, &sz))
        return false;
    if (p) {
        if (sz >= sizeof f->source)
            return CORRUPT(in, "source path longer than %zu bytes", sizeof f->source - 1);
        memcpy(f->source, p, (size_t)sz);
        f->source[sz] = 0;
    }
    uint64_t v12 = (uint64_t)nv * 12;
    const unsigned char *pos, *nrm, *uv = NULL, *col = NULL, *idx, *vmat, *matl;
    if (!find_section(in, TAG_POS, 0, v12, true, &pos, NULL) || !find_section(in, TAG_NRM, 0, v12, true, &nrm, NULL) ||
        !find_section(in, TAG_IDX, 0, (uint64_t)nt * 12, true, &idx, NULL) ||
        !find_section(in, TAG_VMAT, 0, (uint64_t)nv * 4, true, &vmat, NULL) ||
        !find_section(in, TAG_MATL, 0, (uint64_t)nm * MATERIAL_SIZE, true, &matl, NULL) ||
        ((flags & FLAG_UVS) && !find_section(in, TAG_UV, 0, (uint64_t)nv * 8, true, &uv, NULL)) ||
        ((flags & FLAG_COLORS) && !find_section(in, TAG_COL, 0, (uint64_t)nv * 16, true, &col, NULL)))
        return false;

    s->vertex_count = nv;
    s->triangle_count = nt;
    s->material_count = nm;
    if (!(s->positions = dup_bytes(pos, v12)) || !(s->normals = dup_bytes(nrm, v12)) ||
        !(s->indices = dup_bytes(idx, (uint64_t)nt * 12)) || !(s->vertex_material = dup_bytes(vmat, (uint64_t)nv * 4)) ||
        (uv && !(s->uvs = dup_bytes(uv, (uint64_t)nv * 8))) || (col && !(s->colors = dup_bytes(col, (uint64_t)nv * 16))) ||
        !(s->materials = calloc(nm, sizeof *s->materials)))
        return prt_fail(in->err, "%s: out of memory", in->path);
    if (!all_finite(s->positions, 3 * (uint64_t)nv) || !all_finite(s->normals, 3 * (uint64_t)nv) ||
        (s->uvs && !all_finite(s->uvs, 2 * (uint64_t)nv)) || (s->colors && !all_finite(s->colors, 4 * (uint64_t)nv)))
        return CORRUPT(in, "NaN or infinite vertex data");
    for (uint64_t i = 0; i < 3 * (uint64_t)nt; i++)
        if (s->indices[i] >= nv)
            return CORRUPT(in, "index %u out of range (%u vertices)", s->indices[i], nv);
    for (uint32_t v = 0; v < nv; v++)
        if (s->vertex_material[v] >= nm)
            return CORRUPT(in, "vertex %u has material %u of %u", v, s->vertex_material[v], nm);
    for (uint32_t m = 0; m < nm; m++)
        if (!read_material(in, matl + (uint64_t)m * MATERIAL_SIZE, m, ntex, &s->materials[m]))
            return false;

    if (ntex && !(s->textures = calloc(ntex, sizeof *s->textures)))
        return prt_fail(in->err, "%s: out of memory", in->path);
    s->texture_count = ntex;
    for (uint32_t k = 0; k < ntex; k++) {
        if (!find_section(in, TAG_TEX, k, UINT64_MAX, true, &p, &sz))
            return false;
        if (sz < TEXTURE_HEADER_SIZE)
            return CORRUPT(in, "texture %u section too short", k);
        prt_texture *t = &s->textures[k];
        t->width = (int32_t)get32(p);
        t->height = (int32_t)get32(p + 4);
        for (int c = 0; c < 3; c++)
            t->average[c] = getf(p + 8 + 4 * c);
        if (t->width <= 0 || t->height <= 0 || (uint64_t)t->width * (uint64_t)t->height * 4 != sz - TEXTURE_HEADER_SIZE)
            return CORRUPT(in, "texture %u is %dx%d but holds %llu bytes", k, t->width, t->height,
                           (unsigned long long)(sz - TEXTURE_HEADER_SIZE));
        if (!all_finite(t->average, 3))
            return CORRUPT(in, "texture %u has a NaN average", k);
        if (!(t->rgba = dup_bytes(p + TEXTURE_HEADER_SIZE, sz - TEXTURE_HEADER_SIZE)))
            return prt_fail(in->err, "%s: out of memory", in->path);
    }

    if (nx && !(f->transfers = calloc(nx, sizeof *f->transfers)))
        return prt_fail(in->err, "%s: out of memory", in->path);
    f->transfer_count = nx;
    for (uint32_t k = 0; k < nx; k++) {
        if (!read_transfer(in, k, nv, flags, &f->transfers[k]))
            return false;
        for (uint32_t j = 0; j < k; j++)
            if (f->transfers[j].policy == f->transfers[k].policy)
                return CORRUPT(in, "two %s transfers", prt_policy_name(f->transfers[k].policy));
    }
    f->stored_half = (flags & FLAG_HALF) ? 1 : 0;
    f->format_version = version;
    return true;
}

bool prt_file_read_memory(const void *data, size_t size, const char *name, prt_file *f, prt_error *err)
{
    memset(f, 0, sizeof *f);
    in_file in = {.path = name, .data = data, .size = size, .err = err};
    bool ok = parse(&in, f);
    if (!ok)
        prt_file_free(f);
    return ok;
}

bool prt_file_read(const char *path, prt_file *f, prt_error *err)
{
    memset(f, 0, sizeof *f);
    unsigned char *data;
    size_t size;
    if (!prt_read_file(path, &data, &size, err))
        return false;
    bool ok = prt_file_read_memory(data, size, path, f, err);
    free(data);
    return ok;
}

void prt_file_free(prt_file *f)
{
    if (!f)
        return;
    prt_scene_free(&f->scene);
    if (f->transfers)
        for (uint32_t k = 0; k < f->transfer_count; k++)
            prt_transfer_free(&f->transfers[k]);
    free(f->transfers);
    memset(f, 0, sizeof *f);
}

const prt_transfer *prt_file_find(const prt_file *f, prt_policy policy)
{
    for (uint32_t k = 0; k < f->transfer_count; k++)
        if (f->transfers[k].policy == policy)
            return &f->transfers[k];
    return NULL;
}
