/* The relight of compressed transfer (prtfile/cpca.h), in two compute
 * stages. Stage 1 is relight.comp itself, run over a cluster's K (P + 1)
 * basis items (its mean and P directions) instead of the vertices, into a
 * buffer of per-basis results (relight.c sets that up: the basis is just
 * transfer data); stage 2 (relight_combine.comp, here) sums per item its
 * cluster's results with its P weights into the same per-vertex (or per
 * glossy slot) output the raster pass reads, so nothing downstream changes.
 * Per frame: K (P + 1) N^2 N^2 + V P N^2 multiply-adds instead of V N^4,
 * and 4 + 4 P bytes read per item instead of N^4 values. */
#include "render/renderer_internal.h"

#include <string.h>

#include "relight_combine.comp.h"

/* Texels of one (cluster id, P weights) record. */
static uint32_t record_texels(uint32_t pca)
{
    return (pca + 4) / 4;
}

/* One chunk's records, SoA by texel: word j of item i at
 * ((j / 4) count + i) 4 + j % 4; word 0 the cluster id, words 1 .. P the
 * weights' float32 bits, zero past them. */
static void fill_records(const void *user, const prt_render_chunk *ch, uint32_t *tmp)
{
    const prt_cpca *c = user;
    for (uint32_t i = 0; i < ch->count; i++) {
        uint32_t item = ch->first + i;
        for (uint32_t j = 0; j <= c->pca; j++) {
            uint32_t word;
            if (j == 0)
                word = c->cluster[item];
            else
                memcpy(&word, &c->weights[(size_t)item * c->pca + j - 1], 4);
            tmp[((size_t)(j / 4) * ch->count + i) * 4 + j % 4] = word;
        }
    }
}

bool prt_render_combine_upload(prt_renderer *r, prt_render_combine *cb, const prt_cpca *c, uint32_t stride,
                               uint64_t max_binding, uint64_t align, const char *what, prt_error *err)
{
    cb->clusters = c->clusters;
    cb->pca = c->pca;
    cb->stride = stride;
    uint64_t basis_bytes = 16ull * stride * c->clusters * (c->pca + 1);
    /* Stage 2 reads every cluster's results through one texel view. */
    uint64_t texels = basis_bytes / 16, max_texels = r->gpu->props.limits.maxTexelBufferElements;
    if (texels > max_texels)
        return prt_fail_code(err, PRT_ERROR_LIMIT,
                             "%s: %u clusters x %u basis results (%llu texels) exceed the device's %llu texel-buffer "
                             "elements",
                             what, c->clusters, c->pca + 1, (unsigned long long)texels,
                             (unsigned long long)max_texels);
    uint64_t record = 16ull * record_texels(c->pca);
    if (!prt_render_plan_chunks(c->items, record, 16ull * stride, max_binding, align, &cb->chunks, &cb->chunk_count,
                                what, err) ||
        !prt_render_upload_chunks(r->gpu, cb->chunks, cb->chunk_count, fill_records, c, "compressed transfer", err) ||
        !prt_render_device_buffer(r, basis_bytes, &cb->basis_out, "compressed relight's first stage", err))
        return false;
    r->transfer_bytes += record * c->items;
    r->combine_chunk_count += cb->chunk_count;
    return true;
}

static bool create_pipeline(prt_renderer *r, prt_render_combine *cb, prt_error *err)
{
    int32_t values[PRT_SPEC_COMBINE_COUNT] = {[PRT_SPEC_COMBINE_PCA] = (int32_t)cb->pca,
                                              [PRT_SPEC_COMBINE_STRIDE] = (int32_t)cb->stride};
    return prt_render_compute_pipeline(r, prt_spv_relight_combine_comp, sizeof prt_spv_relight_combine_comp, values,
                                       PRT_SPEC_COMBINE_COUNT, r->state->relight.combine_layout, &cb->pipeline, err);
}

bool prt_render_combine_pipelines(prt_renderer *r, prt_error *err)
{
    prt_render_relight *rl = &r->state->relight;
    if (!rl->diffuse_combine.clusters && !rl->glossy_combine.clusters)
        return true;
    const VkDescriptorSetLayoutBinding b[PRT_COMBINE_BINDINGS] = {
        {PRT_COMBINE_BIND_WEIGHTS, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL},
        {PRT_COMBINE_BIND_BASIS, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL},
        {PRT_COMBINE_BIND_OUT, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL}};
    return prt_render_compute_layout(r, b, PRT_COMBINE_BINDINGS, &rl->combine_set_layout, &rl->combine_layout, err) &&
           (!rl->diffuse_combine.clusters || create_pipeline(r, &rl->diffuse_combine, err)) &&
           (!rl->glossy_combine.clusters || create_pipeline(r, &rl->glossy_combine, err));
}

static bool combine_sets(prt_renderer *r, prt_render_combine *cb, prt_gpu_buffer *out, prt_error *err)
{
    VkDevice dev = r->gpu->device;
    prt_render_relight *rl = &r->state->relight;
    VkDescriptorSetAllocateInfo ai = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO,
                                      .descriptorPool = r->state->pool, .descriptorSetCount = 1,
                                      .pSetLayouts = &rl->combine_set_layout};
    if (!cb->clusters)
        return true;
    VkBufferViewCreateInfo bvci = {.sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO,
                                   .buffer = cb->basis_out.buffer, .format = VK_FORMAT_R32G32B32A32_SFLOAT,
                                   .range = VK_WHOLE_SIZE};
    if (!VK_CHECK(vkCreateBufferView(dev, &bvci, NULL, &cb->basis_view)))
        return false;
    for (uint32_t q = 0; q < cb->chunk_count; q++) {
        prt_render_chunk *c = &cb->chunks[q];
        VkBufferViewCreateInfo vci = {.sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO,
                                      .buffer = c->transfer.buffer, .format = VK_FORMAT_R32G32B32A32_UINT,
                                      .range = c->bytes};
        if (!VK_CHECK(vkCreateBufferView(dev, &vci, NULL, &c->view)) ||
            !VK_CHECK(vkAllocateDescriptorSets(dev, &ai, &c->set)))
            return false;
        VkWriteDescriptorSet w[3];
        VkDescriptorBufferInfo bi;
        prt_render_write_buffer(&w[0], &bi, c->set, PRT_COMBINE_BIND_OUT, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                out->buffer, c->out_offset, c->out_bytes);
        w[1] = (VkWriteDescriptorSet){.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = c->set,
                                      .dstBinding = PRT_COMBINE_BIND_WEIGHTS, .descriptorCount = 1,
                                      .descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER,
                                      .pTexelBufferView = &c->view};
        w[2] = w[1];
        w[2].dstBinding = PRT_COMBINE_BIND_BASIS;
        w[2].pTexelBufferView = &cb->basis_view;
        vkUpdateDescriptorSets(dev, 3, w, 0, NULL);
    }
    return true;
}

bool prt_render_combine_sets(prt_renderer *r, prt_error *err)
{
    prt_render_relight *rl = &r->state->relight;
    return combine_sets(r, &rl->diffuse_combine, &rl->diffuse_out, err) &&
           combine_sets(r, &rl->glossy_combine, &rl->glossy_out, err);
}

static void dispatch(prt_renderer *r, VkCommandBuffer cmd, const prt_render_combine *cb)
{
    VkPipelineLayout layout = r->state->relight.combine_layout;
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, cb->pipeline);
    for (uint32_t q = 0; q < cb->chunk_count; q++) {
        prt_gpu_relight_push pc = {cb->chunks[q].count};
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout, 0, 1, &cb->chunks[q].set, 0, NULL);
        vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof pc, &pc);
        vkCmdDispatch(cmd, (cb->chunks[q].count + PRT_RELIGHT_WG - 1) / PRT_RELIGHT_WG, 1, 1);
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
    if (rl->diffuse_combine.clusters)
        dispatch(r, cmd, &rl->diffuse_combine);
    if (rl->glossy_combine.clusters)
        dispatch(r, cmd, &rl->glossy_combine);
}

static void destroy(prt_renderer *r, prt_render_combine *cb)
{
    prt_render_destroy_chunks(r->gpu, cb->chunks, cb->chunk_count);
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
