/* prt info: what a .prt file holds (the reader has validated all of it). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "app/app_util.h"
#include "app/cli.h"
#include "app/commands.h"
#include "prtfile/prtfile.h"

static const char usage[] =
    "usage: prt info FILE.prt [--json]\n"
    "\n"
    "Prints what a .prt file holds: format version and storage precision, the\n"
    "source scene, mesh counts and bounds, each baked transfer (policy, SH order,\n"
    "samples, bounces, channels, Monte Carlo standard errors, bytes), each\n"
    "material (rho_d, k_s, Phong exponent, whether glossy transfer is stored and\n"
    "why not), and the memory per vertex. For compressed (clustered PCA) arrays:\n"
    "clusters K, basis vectors P, bytes per vertex, the compression ratio and the\n"
    "approximation error measured when compressing (relative Frobenius error over\n"
    "all vertices, and the worst vertex's). --json prints the same as one object.\n";

typedef struct transfer_stats {
    uint64_t file_bytes, memory_bytes;
} transfer_stats;

static transfer_stats stats_of(const prt_transfer *t, bool half)
{
    uint64_t n2 = (uint64_t)t->order * (uint64_t)t->order, vb = half ? 2 : 4;
    uint64_t nd = (uint64_t)t->vertex_count * (uint64_t)t->channels * n2;
    uint64_t ng = (uint64_t)t->glossy_count * (uint64_t)t->channels * n2 * n2;
    /* back sides: their rows, vertex and glossy slot indices, a 16-byte header */
    uint64_t nbd = (uint64_t)t->back_count * (uint64_t)t->channels * n2;
    uint64_t nbg = (uint64_t)t->back_glossy_count * (uint64_t)t->channels * n2 * n2;
    uint64_t back = t->back_count ? 16 + 8ull * t->back_count : 0;
    /* A compressed array is stored and held (glossy) in its compressed form. */
    uint64_t front = prt_file_transfer_bytes(t, (uint32_t)vb);
    uint64_t dmem = nd * 4 + (t->diffuse_cpca ? prt_cpca_bytes(t->diffuse_cpca, 4) : 0);
    uint64_t gmem = t->glossy_cpca ? prt_cpca_bytes(t->glossy_cpca, 4) : ng * 4;
    return (transfer_stats){front + (nbd + nbg) * vb + back,
                            dmem + gmem + (nbd + nbg) * 4 + (uint64_t)t->vertex_count * 4 + back};
}

/* What prt info says of a compressed array: K, P, bytes per item against
 * the uncompressed ones (the stored value size), the error figures. */
typedef struct cpca_stats {
    double bytes_per_item, ratio;   /* everything (basis shared out), against dense */
    double record_bytes, basis_bytes; /* per item: cluster id + P weights; the K (P + 1) basis */
} cpca_stats;

static cpca_stats cpca_stats_of(const prt_cpca *c, bool half)
{
    uint32_t vb = half ? 2 : 4;
    double bytes = (double)prt_cpca_bytes(c, vb), dense = (double)c->items * c->dim * vb;
    return (cpca_stats){bytes / c->items, dense / bytes, 4.0 + (double)vb * c->pca,
                        (double)vb * c->clusters * (c->pca + 1) * c->dim};
}

static void print_cpca_json(const char *name, const prt_cpca *c, bool half)
{
    if (!c) {
        printf(", \"%s_compressed\": null", name);
        return;
    }
    cpca_stats cs = cpca_stats_of(c, half);
    printf(", \"%s_compressed\": {\"clusters\": %u, \"pca\": %u, \"bytes_per_vertex\": %.2f, "
           "\"record_bytes_per_vertex\": %.0f, \"basis_bytes\": %.0f, \"compression_ratio\": %.2f, \"rel_error\": %.6g, "
           "\"worst_vertex_rel_error\": %.6g, \"worst_item\": %u}",
           name, c->clusters, c->pca, cs.bytes_per_item, cs.record_bytes, cs.basis_bytes, cs.ratio, c->rel_error,
           c->worst_error, c->worst_item);
}

static void print_cpca_text(const char *name, const prt_cpca *c, bool half)
{
    if (!c)
        return;
    cpca_stats cs = cpca_stats_of(c, half);
    printf("%20s%s compressed: K %u clusters, P %u basis vectors; %.0f B/vertex (cluster id, weights) + %.1f KB "
           "basis = %.1f B/vertex, %.1fx smaller\n",
           "", name, c->clusters, c->pca, cs.record_bytes, cs.basis_bytes / 1e3, cs.bytes_per_item, cs.ratio);
    printf("%20s%s approximation error: %.3g relative (Frobenius, all vertices), worst vertex %.3g\n", "", name,
           c->rel_error, c->worst_error);
}

/* A joint form (one item per vertex for both arrays): what it stores per
 * vertex against the dense arrays, and both parts' errors. */
typedef struct joint_stats {
    double record_bytes, basis_bytes, bytes_per_vertex, dense_per_vertex, ratio;
} joint_stats;

static joint_stats joint_stats_of(const prt_transfer *t, bool half)
{
    uint32_t vb = half ? 2 : 4;
    const prt_cpca *d = t->diffuse_cpca, *g = t->glossy_cpca;
    prt_transfer dense = {.order = t->order, .channels = t->channels, .vertex_count = t->vertex_count,
                          .glossy_count = t->glossy_count, .glossy_slot = t->glossy_slot};
    double bytes = (double)prt_file_transfer_bytes(t, vb), dense_bytes = (double)prt_file_transfer_bytes(&dense, vb);
    double basis = (double)vb * d->clusters * (d->pca + 1) * (d->dim + g->dim);
    return (joint_stats){(bytes - basis) / t->vertex_count, basis, bytes / t->vertex_count,
                         dense_bytes / t->vertex_count, dense_bytes / bytes};
}

static void print_joint_json(const prt_transfer *t, bool half)
{
    if (!t->cpca_joint) {
        printf(", \"joint_compressed\": null");
        return;
    }
    joint_stats js = joint_stats_of(t, half);
    const prt_cpca *d = t->diffuse_cpca, *g = t->glossy_cpca;
    printf(", \"joint_compressed\": {\"clusters\": %u, \"pca\": %u, \"diffuse_weight\": %.6g, "
           "\"bytes_per_vertex\": %.2f, \"record_bytes_per_vertex\": %.2f, \"basis_bytes\": %.0f, "
           "\"dense_bytes_per_vertex\": %.2f, \"compression_ratio\": %.2f, \"diffuse_rel_error\": %.6g, "
           "\"diffuse_worst_vertex_rel_error\": %.6g, \"glossy_rel_error\": %.6g, "
           "\"glossy_worst_vertex_rel_error\": %.6g}",
           d->clusters, d->pca, t->cpca_joint_weight, js.bytes_per_vertex, js.record_bytes, js.basis_bytes,
           js.dense_per_vertex, js.ratio, d->rel_error, d->worst_error, g->rel_error, g->worst_error);
}

static void print_joint_text(const prt_transfer *t, bool half)
{
    joint_stats js = joint_stats_of(t, half);
    const prt_cpca *d = t->diffuse_cpca, *g = t->glossy_cpca;
    printf("%20sjoint compressed (diffuse vector x %g beside the glossy matrix, one item per vertex): K %u clusters, "
           "P %u basis vectors; %.1f B/vertex (cluster id, float16 weights%s) + %.1f KB basis = %.1f B/vertex, "
           "%.1fx smaller than %.1f\n",
           "", t->cpca_joint_weight, d->clusters, d->pca, js.record_bytes,
           t->glossy_count == t->vertex_count ? "" : ", glossy slot", js.basis_bytes / 1e3, js.bytes_per_vertex,
           js.ratio, js.dense_per_vertex);
    printf("%20sjoint approximation error: diffuse %.3g relative (Frobenius, all vertices), worst vertex %.3g; "
           "glossy %.3g, worst vertex %.3g\n",
           "", d->rel_error, d->worst_error, g->rel_error, g->worst_error);
}

static uint64_t mesh_bytes(const prt_scene *s)
{
    uint64_t nv = s->vertex_count;
    return nv * (12 + 12 + 4 + (s->uvs ? 8 : 0) + (s->colors ? 16 : 0)) + (uint64_t)s->triangle_count * 12;
}

/* Vertices of material m, and how many of them have a glossy matrix in t. */
static void material_counts(const prt_file *f, uint32_t m, const prt_transfer *t, uint32_t *verts,
                            uint32_t *glossy)
{
    *verts = *glossy = 0;
    for (uint32_t v = 0; v < f->scene.vertex_count; v++)
        if (f->scene.vertex_material[v] == m) {
            (*verts)++;
            if (t && t->glossy_slot && t->glossy_slot[v] >= 0)
                (*glossy)++;
        }
}

/* Why a material has (or lacks) glossy transfer in t, in words. */
static const char *glossy_reason(const prt_material *m, uint32_t verts, uint32_t glossy)
{
    if (!prt_material_is_glossy(m))
        return "not needed (k_s = 0: Lambertian)";
    if (glossy == 0)
        return "not stored (the bake folded the lobe into the diffuse transfer)";
    if (glossy < verts)
        return "stored for part of its vertices";
    return "stored";
}

/* The fit's parameters beyond the header's (files before the record: none). */
static void print_fit_record(const prt_fit_record *r)
{
    if (!prt_fit_record_present(r))
        return;
    printf("%20sfit parameters:", "");
    if (r->sample_levels) {
        printf(" samples %d level%s", r->sample_levels, r->sample_levels == 1 ? "" : "s");
        if (r->sample_threshold > 0)
            printf(" (level 2 only where level 1 scores over %.3g: %u triangles)", r->sample_threshold,
                   r->dense_triangles);
        printf(", smoothness %.3g%s", r->smoothness, r->moved_samples ? ", moved buried samples in" : "");
    }
    if (r->max_depth) {
        printf("%s refinement at most %d round%s", r->sample_levels ? ";" : "", r->max_depth,
               r->max_depth == 1 ? "" : "s");
        if (r->vertex_budget > 0)
            printf(", vertex budget %.3gx", r->vertex_budget);
        printf(", %s midpoints", r->smooth_refine ? "smooth (Phong)" : "flat");
    }
    printf("\n");
}

static void print_json(const char *path, const prt_file *f)
{
    const prt_scene *s = &f->scene;
    printf("{\"file\": ");
    prt_json_string(path);
    printf(", \"format_version\": %u, \"storage\": \"%s\", \"source\": ", f->format_version,
           f->stored_half ? "float16" : "float32");
    prt_json_string(f->source);
    printf(",\n \"vertex_count\": %u, \"triangle_count\": %u, \"material_count\": %u, \"texture_count\": %u, \"uvs\": %s, "
           "\"vertex_colors\": %s,\n",
           s->vertex_count, s->triangle_count, s->material_count, s->texture_count, s->uvs ? "true" : "false",
           s->colors ? "true" : "false");
    printf(" \"bounds\": [[%.9g, %.9g, %.9g], [%.9g, %.9g, %.9g]],\n", s->bounds_min[0] + 0.0, s->bounds_min[1] + 0.0,
           s->bounds_min[2] + 0.0, s->bounds_max[0] + 0.0, s->bounds_max[1] + 0.0, s->bounds_max[2] + 0.0);
    printf(" \"mesh_bytes_per_vertex\": %.1f,\n \"transfers\": [", (double)mesh_bytes(s) / s->vertex_count);
    for (uint32_t k = 0; k < f->transfer_count; k++) {
        const prt_transfer *t = &f->transfers[k];
        transfer_stats st = stats_of(t, f->stored_half);
        printf("%s\n  {\"policy\": \"%s\", \"order\": %d, \"coefficients\": %d, \"samples\": %d, \"seed\": %u, "
               "\"bounces\": %d, \"channels\": %d, \"diffuse_stderr\": %.6g, \"glossy_vertices\": %u, "
               "\"glossy_stderr\": %.6g, \"file_bytes\": %llu, \"memory_bytes\": %llu, "
               "\"file_bytes_per_vertex\": %.1f, \"half_max_rel_error\": %.6g, \"half_rms_rel_error\": %.6g, "
               "\"back_sides\": %u, \"back_glossy\": %u, \"fit\": \"%s\", \"refined_vertices\": %u, "
               "\"refine_threshold\": %.6g",
               k ? "," : "", prt_policy_name(t->policy), t->order, t->order * t->order, t->samples, t->seed,
               t->bounces, t->channels, t->diffuse_stderr, t->glossy_count, t->glossy_stderr,
               (unsigned long long)st.file_bytes, (unsigned long long)st.memory_bytes,
               (double)st.file_bytes / t->vertex_count, t->half_max_rel_error, t->half_rms_rel_error,
               t->back_count, t->back_glossy_count, prt_fit_name(t->fit), t->refined_vertices,
               t->refine_threshold);
        const prt_fit_record *fr = &t->fit_record;
        printf(", \"fit_record\": {\"recorded\": %s, \"sample_levels\": %d, \"sample_threshold\": %.6g, "
               "\"dense_triangles\": %u, \"smoothness\": %.6g, \"max_depth\": %d, \"vertex_budget\": %.6g, "
               "\"smooth_refine\": %s, \"moved_samples\": %s}",
               prt_fit_record_present(fr) ? "true" : "false", fr->sample_levels, fr->sample_threshold, fr->dense_triangles,
               fr->smoothness, fr->max_depth, fr->vertex_budget, fr->smooth_refine ? "true" : "false",
               fr->moved_samples ? "true" : "false");
        print_cpca_json("glossy", t->cpca_joint ? NULL : t->glossy_cpca, f->stored_half);
        print_cpca_json("diffuse", t->cpca_joint ? NULL : t->diffuse_cpca, f->stored_half);
        print_joint_json(t, f->stored_half);
        printf("}");
    }
    printf("],\n \"materials\": [");
    for (uint32_t m = 0; m < s->material_count; m++) {
        const prt_material *mt = &s->materials[m];
        printf("%s\n  {\"name\": ", m ? "," : "");
        prt_json_string(mt->name);
        printf(", \"rho_d\": [%.6g, %.6g, %.6g], \"k_s\": [%.6g, %.6g, %.6g], \"phong_s\": %.6g, "
               "\"roughness\": %.6g, \"metallic\": %.6g, \"specular\": %.6g, \"texture\": %d, \"double_sided\": %s, "
               "\"glossy\": {",
               mt->rho_d[0], mt->rho_d[1], mt->rho_d[2], mt->k_s[0], mt->k_s[1], mt->k_s[2], mt->phong_s,
               mt->roughness, mt->metallic, mt->specular, mt->texture, mt->double_sided ? "true" : "false");
        for (uint32_t k = 0; k < f->transfer_count; k++) {
            uint32_t verts, glossy;
            material_counts(f, m, &f->transfers[k], &verts, &glossy);
            printf("%s\"%s\": {\"vertices\": %u, \"stored\": %u, \"why\": \"%s\"}", k ? ", " : "",
                   prt_policy_name(f->transfers[k].policy), verts, glossy,
                   glossy_reason(mt, verts, glossy));
        }
        printf("}}");
    }
    printf("]}\n");
}

static void print_text(const char *path, const prt_file *f)
{
    const prt_scene *s = &f->scene;
    printf("%s\n", path);
    printf("  format      .prt version %u, transfer data stored as %s\n", f->format_version,
           f->stored_half ? "float16" : "float32");
    printf("  source      %s\n", f->source[0] ? f->source : "(not recorded)");
    printf("  mesh        %u vertices, %u triangles, %u material%s, %u texture%s%s%s\n", s->vertex_count,
           s->triangle_count, s->material_count, s->material_count == 1 ? "" : "s", s->texture_count,
           s->texture_count == 1 ? "" : "s", s->uvs ? ", uvs" : "",
           s->colors ? ", vertex colours" : "");
    /* + 0.0 prints -0 as 0 */
    printf("  bounds      (%.6g, %.6g, %.6g) to (%.6g, %.6g, %.6g)\n", s->bounds_min[0] + 0.0, s->bounds_min[1] + 0.0,
           s->bounds_min[2] + 0.0, s->bounds_max[0] + 0.0, s->bounds_max[1] + 0.0, s->bounds_max[2] + 0.0);
    uint64_t mesh = mesh_bytes(s), file_total = mesh, mem_total = mesh;
    printf("  transfers   %u\n", f->transfer_count);
    for (uint32_t k = 0; k < f->transfer_count; k++) {
        const prt_transfer *t = &f->transfers[k];
        transfer_stats st = stats_of(t, f->stored_half);
        file_total += st.file_bytes;
        mem_total += st.memory_bytes;
        printf("    %-15s order %d (%d coefficients), %d samples/vertex, seed %u", prt_policy_name(t->policy),
               t->order, t->order * t->order, t->samples, t->seed);
        if (prt_policy_interreflects(t->policy))
            printf(", %d bounce%s", t->bounces, t->bounces == 1 ? "" : "s");
        printf(", %d channel%s\n", t->channels, t->channels == 1 ? "" : "s");
        printf("%20sfit: %s", "", t->fit == PRT_FIT_LEAST_SQUARES ? "least squares to samples inside the triangles"
                                                                    : "vertex sampling");
        if (t->refine_threshold > 0)
            printf("; adaptive refinement (threshold %.3g) added %u vertices", t->refine_threshold,
                   t->refined_vertices);
        printf("\n");
        print_fit_record(&t->fit_record);
        printf("%20sdiffuse stderr %.3g (RMS Monte Carlo standard error per entry)\n", "", t->diffuse_stderr);
        if (t->glossy_count)
            printf("%20sglossy: %u vertices, %dx%d matrix per channel, stderr %.3g\n", "", t->glossy_count,
                   t->order * t->order, t->order * t->order, t->glossy_stderr);
        else
            printf("%20sglossy: none stored\n", "");
        if (t->back_count)
            printf("%20sback sides of double-sided materials: %u vertices (%u with a glossy matrix)\n", "",
                   t->back_count, t->back_glossy_count);
        if (t->cpca_joint) {
            print_joint_text(t, f->stored_half);
        } else {
            print_cpca_text("glossy", t->glossy_cpca, f->stored_half);
            print_cpca_text("diffuse", t->diffuse_cpca, f->stored_half);
        }
        printf("%20s%.2f MB in the file (%.1f B/vertex), %.2f MB in memory as float32\n", "",
               st.file_bytes / 1e6, (double)st.file_bytes / t->vertex_count, st.memory_bytes / 1e6);
        if (f->stored_half)
            printf("%20sfloat16 rounding error: max %.3g, RMS %.3g (relative, floor 2^-14)\n", "",
                   t->half_max_rel_error, t->half_rms_rel_error);
    }
    printf("  materials\n");
    for (uint32_t m = 0; m < s->material_count; m++) {
        const prt_material *mt = &s->materials[m];
        printf("    %u %s%s%s\n", m, mt->name, mt->texture >= 0 ? " (textured)" : "",
               mt->double_sided ? " (double-sided)" : "");
        printf("%8srho_d (%.4g, %.4g, %.4g), k_s (%.4g, %.4g, %.4g), Phong s %.4g (roughness %.3g)\n", "",
               mt->rho_d[0], mt->rho_d[1], mt->rho_d[2], mt->k_s[0], mt->k_s[1], mt->k_s[2], mt->phong_s,
               mt->roughness);
        for (uint32_t k = 0; k < f->transfer_count; k++) {
            uint32_t verts, glossy;
            material_counts(f, m, &f->transfers[k], &verts, &glossy);
            printf("%8s%s glossy transfer: %s (%u of %u vertices)\n", "", prt_policy_name(f->transfers[k].policy),
                   glossy_reason(mt, verts, glossy), glossy, verts);
        }
    }
    printf("  per vertex  mesh %.1f B; everything %.1f B in the file, %.1f B in memory\n",
           (double)mesh / s->vertex_count, (double)file_total / s->vertex_count,
           (double)mem_total / s->vertex_count);
}

int prt_cmd_info(int argc, char **argv)
{
    const char *path = NULL;
    bool json = false;
    prt_cli cli = prt_cli_begin("info", argc, argv, usage);
    while (prt_cli_next(&cli)) {
        if (prt_cli_flag(&cli, "--json"))
            json = true;
        else if (prt_cli_positional(&cli, &path)) {
        } else
            prt_cli_unknown(&cli);
    }
    if (cli.status >= 0)
        return cli.status;
    if (!path)
        return prt_cli_usage_error(&cli, "FILE.prt is required");
    prt_file f;
    prt_error err;
    if (!prt_file_read(path, &f, &err))
        return prt_report(&err);
    if (json)
        print_json(path, &f);
    else
        print_text(path, &f);
    prt_file_free(&f);
    return 0;
}
