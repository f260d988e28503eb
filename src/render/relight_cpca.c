/* The relight of compressed transfer (prtfile/cpca.h), in two compute
 * stages. Stage 1 is relight.comp itself, run over a cluster's K (P + 1)
 * basis items (its mean and P directions) instead of the vertices, into a
 * buffer of per-basis results (relight.c sets that up: the basis is just
 * transfer data); stage 2 (relight_combine.comp, here) sums per item its
 * cluster's results with its P weights into the same per-vertex (or per
 * glossy slot) output the raster pass reads, so nothing downstream changes.
 * Per frame: K (P + 1) N^2 N^2 + V P N^2 multiply-adds instead of V N^4,
 * and 4 + 2 P or 4 + 4 P bytes read per item instead of N^4 values.
 *
 * Stage 2 runs one dispatch per chunk, each invocation summing
 * PRT_COMBINE_PER_LANE items of one cluster, so that each fetch of a first-
 * stage result (a gather per lane on lavapipe, the stage's cost) serves
 * that many items; the records are sorted by cluster and each cluster's
 * run padded to whole invocations for this. A joint
 * transfer (both arrays one fit) whose vertex v has glossy slot v sums both
 * arrays in one dispatch from one fetch of the weights. */
#include "render/renderer_internal.h"

#include <stdlib.h>
#include <string.h>

#include "prtfile/half.h"

#include "relight_combine.comp.h"

/* 32-bit words of one record: the item's index in its chunk, its cluster,
 * then the weights (float32, or float16 pairs). */
static uint32_t record_words(uint32_t pca, bool half)
{
    return 2 + (half ? (pca + 1) / 2 : pca);
}

static uint32_t record_texels(uint32_t pca, bool half)
{
    return (record_words(pca, half) + 3) / 4;
}

/* Every weight an exact float16 (joint files store them so): then the
 * records hold them as halves, the same values in half the words. */
static bool weights_are_half(const prt_cpca *c)
{
    size_t n = (size_t)c->items * c->pca;
    for (size_t i = 0; i < n; i++)
        if (prt_half_to_float(prt_float_to_half(c->weights[i])) != c->weights[i])
            return false;
    return true;
}

typedef struct record_source {
    const prt_cpca *c;
    const prt_render_combine *cb;
    uint32_t *next; /* K entries of scratch */
} record_source;

/* Chunk q's padded record layout in cluster_first: cluster k's records from
 * [k], each cluster's run padded to whole invocations (PRT_COMBINE_PER_LANE
 * records of one cluster each), [K] the chunk's record count. */
static uint32_t plan_records(const prt_cpca *c, const prt_render_combine *cb, uint32_t q)
{
    const prt_render_chunk *ch = &cb->chunks[q];
    uint32_t K = c->clusters, *first = cb->cluster_first + (size_t)q * (K + 1);
    memset(first, 0, sizeof *first * (K + 1));
    for (uint32_t i = 0; i < ch->count; i++)
        first[c->cluster[ch->first + i] + 1]++;
    for (uint32_t k = 0; k < K; k++) {
        uint32_t n = first[k + 1], pad = (PRT_COMBINE_PER_LANE - n % PRT_COMBINE_PER_LANE) % PRT_COMBINE_PER_LANE;
        first[k + 1] = first[k] + n + pad;
    }
    return first[K];
}

static void put_record(const prt_cpca *c, const prt_render_combine *cb, const prt_render_chunk *ch, uint32_t i,
                       uint32_t rec, uint32_t stride, uint32_t *tmp)
{
    uint32_t item = ch->first + i;
    const float *w = c->weights + (size_t)item * c->pca;
    const uint32_t nw = record_words(c->pca, cb->half);
    for (uint32_t j = 0; j < nw; j++) {
        uint32_t word = 0;
        if (j == 0)
            word = i;
        else if (j == 1)
            word = c->cluster[item];
        else if (cb->half)
            for (uint32_t h = 0; h < 2 && 2 * (j - 2) + h < c->pca; h++)
                word |= (uint32_t)prt_float_to_half(w[2 * (j - 2) + h]) << (16 * h);
        else
            memcpy(&word, &w[j - 2], 4);
        tmp[((size_t)(j / 4) * stride + rec) * 4 + j % 4] = word;
    }
}

/* One chunk's records in its cluster_first layout (items in order within a
 * cluster; a run's padding repeats its last record, which then writes the
 * same values twice), SoA by texel: word j of record r at
 * ((j / 4) stride + r) 4 + j % 4, stride the chunk's record count. */
static void fill_records(const void *user, const prt_render_chunk *ch, uint32_t *tmp)
{
    const record_source *s = user;
    const prt_cpca *c = s->c;
    const prt_render_combine *cb = s->cb;
    uint32_t K = c->clusters, *first = cb->cluster_first + (size_t)(ch - cb->chunks) * (K + 1), *next = s->next;
    memcpy(next, first, sizeof *next * K);
    for (uint32_t i = 0; i < ch->count; i++)
        put_record(c, cb, ch, i, next[c->cluster[ch->first + i]]++, first[K], tmp);
    for (uint32_t i = ch->count; i-- > 0;) { /* each cluster's last item fills its run's padding */
        uint32_t k = c->cluster[ch->first + i];
        while (next[k] < first[k + 1])
            put_record(c, cb, ch, i, next[k]++, first[K], tmp);
    }
}

/* The first stage's output buffer, read by the second stage as texels. */
static bool basis_buffer(prt_renderer *r, prt_render_combine *cb, const char *what, prt_error *err)
{
    uint64_t texels = (uint64_t)cb->stride * cb->clusters * (cb->pca + 1);
    uint64_t max_texels = r->gpu->props.limits.maxTexelBufferElements;
    if (texels > max_texels)
        return prt_fail_code(err, PRT_ERROR_LIMIT,
                             "%s: %u clusters x %u basis results (%llu texels) exceed the device's %llu texel-buffer "
                             "elements",
                             what, cb->clusters, cb->pca + 1, (unsigned long long)texels,
                             (unsigned long long)max_texels);
    return prt_render_device_buffer(r, 16 * texels, &cb->basis_out, what, err);
}

static void init_combine(prt_render_combine *cb, const prt_cpca *c, uint32_t stride)
{
    cb->clusters = c->clusters;
    cb->pca = c->pca;
    cb->stride = stride;
}

/* Records of c (one per item) in chunks whose output, out_bytes per item,
 * stays within a binding; a fused joint's chunks must also start at an
 * aligned offset of the diffuse output (false in *misaligned, nothing
 * uploaded, when they do not). */
static bool upload_records(prt_renderer *r, prt_render_combine *cb, const prt_cpca *c, uint64_t out_bytes,
                           uint64_t max_binding, uint64_t align, bool *misaligned, const char *what, prt_error *err)
{
    /* Room in each chunk's records for its clusters' padding. */
    uint64_t record = 16ull * record_texels(c->pca, cb->half), pad = record * (PRT_COMBINE_PER_LANE - 1) * c->clusters;
    if (!prt_render_plan_chunks(c->items, record, out_bytes, max_binding > 2 * pad ? max_binding - pad : max_binding / 2,
                                align, &cb->chunks, &cb->chunk_count, what, err))
        return false;
    if (misaligned) {
        *misaligned = false;
        for (uint32_t q = 0; q < cb->chunk_count; q++)
            if ((16ull * cb->chunks[q].first) % align || 16ull * cb->chunks[q].count > max_binding)
                *misaligned = true;
        if (*misaligned) {
            free(cb->chunks);
            cb->chunks = NULL;
            cb->chunk_count = 0;
            return true;
        }
    }
    uint32_t *next = malloc(sizeof *next * c->clusters);
    if (!(cb->cluster_first = calloc((size_t)cb->chunk_count * (c->clusters + 1), sizeof *cb->cluster_first)) ||
        !next) {
        free(next);
        return prt_fail(err, "out of memory");
    }
    uint64_t records = 0;
    for (uint32_t q = 0; q < cb->chunk_count; q++) {
        uint32_t n = plan_records(c, cb, q);
        cb->chunks[q].bytes = record * n;
        records += n;
    }
    bool ok = prt_render_upload_chunks(r->gpu, cb->chunks, cb->chunk_count, fill_records,
                                       &(record_source){c, cb, next}, "compressed transfer", err);
    free(next);
    if (!ok)
        return false;
    r->transfer_bytes += record * records;
    r->combine_chunk_count += cb->chunk_count;
    return true;
}

/* Both arrays one fit with the same items: vertex v's glossy slot is v, and
 * its cluster and weights are the same in both. */
static bool joint_same_items(const prt_transfer *t, const prt_cpca *dc, const prt_cpca *gc)
{
    if (!t->cpca_joint || !dc || !gc || dc->items != gc->items || dc->pca != gc->pca || dc->clusters != gc->clusters ||
        t->glossy_count != t->vertex_count)
        return false;
    for (uint32_t v = 0; v < t->vertex_count; v++)
        if (t->glossy_slot[v] != (int32_t)v)
            return false;
    return !memcmp(dc->cluster, gc->cluster, sizeof *dc->cluster * dc->items) &&
           !memcmp(dc->weights, gc->weights, sizeof *dc->weights * dc->items * dc->pca);
}

bool prt_render_combine_upload(prt_renderer *r, const prt_transfer *t, const prt_cpca *dc, const prt_cpca *gc,
                               uint64_t max_binding, uint64_t align, prt_error *err)
{
    prt_render_relight *rl = &r->state->relight;
    prt_render_combine *d = &rl->diffuse_combine, *g = &rl->glossy_combine;
    uint32_t gv4 = (uint32_t)PRT_GPU_GLOSSY_VEC4(r->order);
    if (dc) {
        init_combine(d, dc, 1);
        d->half = weights_are_half(dc);
    }
    if (gc) {
        init_combine(g, gc, gv4);
        g->half = weights_are_half(gc);
    }
    if ((dc && !basis_buffer(r, d, "compressed diffuse", err)) || (gc && !basis_buffer(r, g, "compressed glossy", err)))
        return false;
    if (joint_same_items(t, dc, gc)) {
        bool misaligned;
        d->stride2 = gv4;
        if (!upload_records(r, d, dc, 16ull * gv4, max_binding, align, &misaligned, "compressed joint", err))
            return false;
        if (!misaligned) {
            g->fused = true;
            return true;
        }
        d->stride2 = 0;
    }
    return (!dc || upload_records(r, d, dc, 16, max_binding, align, NULL, "compressed diffuse", err)) &&
           (!gc || upload_records(r, g, gc, 16ull * gv4, max_binding, align, NULL, "compressed glossy", err));
}

static bool create_pipeline(prt_renderer *r, prt_render_combine *cb, prt_error *err)
{
    int32_t values[PRT_SPEC_COMBINE_COUNT] = {[PRT_SPEC_COMBINE_PCA] = (int32_t)cb->pca,
                                              [PRT_SPEC_COMBINE_STRIDE] = (int32_t)cb->stride,
                                              [PRT_SPEC_COMBINE_STRIDE2] = (int32_t)cb->stride2,
                                              [PRT_SPEC_COMBINE_HALF] = cb->half};
    return prt_render_compute_pipeline(r, prt_spv_relight_combine_comp, sizeof prt_spv_relight_combine_comp, values,
                                       PRT_SPEC_COMBINE_COUNT, r->state->relight.combine_layout, &cb->pipeline, err);
}

/* A second stage of its own (not fused into the other array's). */
static bool runs(const prt_render_combine *cb)
{
    return cb->clusters && !cb->fused;
}

bool prt_render_combine_pipelines(prt_renderer *r, prt_error *err)
{
    prt_render_relight *rl = &r->state->relight;
    if (!rl->diffuse_combine.clusters && !rl->glossy_combine.clusters)
        return true;
    const VkShaderStageFlags cs = VK_SHADER_STAGE_COMPUTE_BIT;
    const VkDescriptorSetLayoutBinding b[PRT_COMBINE_BINDINGS] = {
        {PRT_COMBINE_BIND_RECORDS, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, cs, NULL},
        {PRT_COMBINE_BIND_BASIS, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, cs, NULL},
        {PRT_COMBINE_BIND_OUT, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, cs, NULL},
        {PRT_COMBINE_BIND_BASIS2, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, cs, NULL},
        {PRT_COMBINE_BIND_OUT2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, cs, NULL}};
    return prt_render_compute_layout(r, b, PRT_COMBINE_BINDINGS, sizeof(prt_gpu_combine_push), &rl->combine_set_layout,
                                     &rl->combine_layout, err) &&
           (!runs(&rl->diffuse_combine) || create_pipeline(r, &rl->diffuse_combine, err)) &&
           (!runs(&rl->glossy_combine) || create_pipeline(r, &rl->glossy_combine, err));
}

/* cb's records against its first-stage results and out; with stride2,
 * also against cb2's results and out2 (else those bindings repeat the
 * first pair, unread). */
static bool combine_sets(prt_renderer *r, prt_render_combine *cb, prt_gpu_buffer *out,
                         const prt_render_combine *cb2, prt_gpu_buffer *out2, prt_error *err)
{
    VkDevice dev = r->gpu->device;
    prt_render_relight *rl = &r->state->relight;
    VkDescriptorSetAllocateInfo ai = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO,
                                      .descriptorPool = r->state->pool, .descriptorSetCount = 1,
                                      .pSetLayouts = &rl->combine_set_layout};
    if (!runs(cb))
        return true;
    if (!cb->stride2) {
        cb2 = cb;
        out2 = out;
    }
    uint32_t stride2 = cb->stride2 ? cb->stride2 : cb->stride;
    for (uint32_t q = 0; q < cb->chunk_count; q++) {
        prt_render_chunk *c = &cb->chunks[q];
        VkBufferViewCreateInfo vci = {.sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO,
                                      .buffer = c->transfer.buffer, .format = VK_FORMAT_R32G32B32A32_UINT,
                                      .range = c->bytes};
        if (!VK_CHECK(vkCreateBufferView(dev, &vci, NULL, &c->view)) ||
            !VK_CHECK(vkAllocateDescriptorSets(dev, &ai, &c->set)))
            return false;
        VkWriteDescriptorSet w[5];
        VkDescriptorBufferInfo bi[2];
        prt_render_write_buffer(&w[0], &bi[0], c->set, PRT_COMBINE_BIND_OUT, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                out->buffer, 16ull * cb->stride * c->first, 16ull * cb->stride * c->count);
        prt_render_write_buffer(&w[1], &bi[1], c->set, PRT_COMBINE_BIND_OUT2, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                out2->buffer, 16ull * stride2 * c->first, 16ull * stride2 * c->count);
        const VkBufferView *views[3] = {&c->view, &cb->basis_view, &cb2->basis_view};
        const uint32_t bindings[3] = {PRT_COMBINE_BIND_RECORDS, PRT_COMBINE_BIND_BASIS, PRT_COMBINE_BIND_BASIS2};
        for (int k = 0; k < 3; k++)
            w[2 + k] = (VkWriteDescriptorSet){.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = c->set,
                                              .dstBinding = bindings[k], .descriptorCount = 1,
                                              .descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER,
                                              .pTexelBufferView = views[k]};
        vkUpdateDescriptorSets(dev, 5, w, 0, NULL);
    }
    return true;
}

/* cb's first-stage results as a texel view, read by the second stage. */
static bool combine_view(prt_renderer *r, prt_render_combine *cb, prt_error *err)
{
    if (!cb->clusters)
        return true;
    VkBufferViewCreateInfo bvci = {.sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO,
                                   .buffer = cb->basis_out.buffer, .format = VK_FORMAT_R32G32B32A32_SFLOAT,
                                   .range = VK_WHOLE_SIZE};
    return VK_CHECK(vkCreateBufferView(r->gpu->device, &bvci, NULL, &cb->basis_view));
}

bool prt_render_combine_sets(prt_renderer *r, prt_error *err)
{
    prt_render_relight *rl = &r->state->relight;
    return combine_view(r, &rl->diffuse_combine, err) && combine_view(r, &rl->glossy_combine, err) &&
           combine_sets(r, &rl->diffuse_combine, &rl->diffuse_out, &rl->glossy_combine, &rl->glossy_out, err) &&
           combine_sets(r, &rl->glossy_combine, &rl->glossy_out, NULL, NULL, err);
}

static void dispatch(prt_renderer *r, VkCommandBuffer cmd, const prt_render_combine *cb)
{
    VkPipelineLayout layout = r->state->relight.combine_layout;
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, cb->pipeline);
    for (uint32_t q = 0; q < cb->chunk_count; q++) {
        uint32_t records = cb->cluster_first[(size_t)q * (cb->clusters + 1) + cb->clusters];
        prt_gpu_combine_push pc = {records, records / PRT_COMBINE_PER_LANE};
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout, 0, 1, &cb->chunks[q].set, 0, NULL);
        vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof pc, &pc);
        vkCmdDispatch(cmd, (pc.lanes + PRT_RELIGHT_WG - 1) / PRT_RELIGHT_WG, 1, 1);
    }
}

void prt_render_combine_dispatch(prt_renderer *r, VkCommandBuffer cmd)
{
    prt_render_relight *rl = &r->state->relight;
    if (!rl->diffuse_combine.clusters && !rl->glossy_combine.clusters)
        return;
    /* The first stage's results, written by relight.comp, read here. */
    prt_render_memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                              VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
    if (runs(&rl->diffuse_combine))
        dispatch(r, cmd, &rl->diffuse_combine);
    if (runs(&rl->glossy_combine))
        dispatch(r, cmd, &rl->glossy_combine);
}

static void destroy(prt_renderer *r, prt_render_combine *cb)
{
    prt_render_destroy_chunks(r->gpu, cb->chunks, cb->chunk_count);
    free(cb->cluster_first);
    if (cb->basis_view)
        vkDestroyBufferView(r->gpu->device, cb->basis_view, NULL);
    prt_gpu_buffer_destroy(r->gpu, &cb->basis_out);
    if (cb->pipeline)
        vkDestroyPipeline(r->gpu->device, cb->pipeline, NULL);
    memset(cb, 0, sizeof *cb);
}

void prt_render_combine_destroy(prt_renderer *r)
{
    prt_render_relight *rl = &r->state->relight;
    destroy(r, &rl->diffuse_combine);
    destroy(r, &rl->glossy_combine);
    if (rl->combine_layout)
        vkDestroyPipelineLayout(r->gpu->device, rl->combine_layout, NULL);
    if (rl->combine_set_layout)
        vkDestroyDescriptorSetLayout(r->gpu->device, rl->combine_set_layout, NULL);
}
