/* The relight (relight.comp): per vertex sum_i T_i L_i, per glossy vertex
 * c = M L (for compressed arrays: per basis item, relight_cpca.c). Holds the plan that splits the items into chunks within one
 * storage binding, the upload of each chunk's transfer into its own buffer,
 * the output buffers, the compute layouts, pipelines and per-chunk sets, the
 * dispatches of a frame, and the read-back of the outputs. Kept apart from
 * the raster pass, which only reads the outputs. */
#include "render/renderer_internal.h"

#include <stdlib.h>
#include <string.h>

#include "prtfile/half.h"

#include "relight.comp.h"

static uint32_t gcd_u64(uint64_t a, uint64_t b)
{
    while (b) {
        uint64_t t = a % b;
        a = b;
        b = t;
    }
    return (uint32_t)a;
}

/* Splits `items` relight items (vertices, or glossy slots) into chunks
 * whose transfer (item_bytes each, whole 16-byte texels) and output
 * (out_bytes each) stay within max_bytes, the output slices starting at
 * offsets aligned for a storage binding. Each chunk's transfer gets its own
 * buffer, so none exceeds an allocation either. */
bool prt_render_plan_chunks(uint32_t items, uint64_t item_bytes, uint64_t out_bytes, uint64_t max_bytes, uint64_t align,
                        prt_render_chunk **out, uint32_t *count, const char *what, prt_error *err)
{
    *out = NULL;
    *count = 0;
    if (items == 0)
        return true;
    uint64_t step = align / gcd_u64(align, out_bytes); /* items per aligned output offset */
    uint64_t cap = max_bytes / (item_bytes > out_bytes ? item_bytes : out_bytes);
    cap -= cap % step;
    if (cap == 0)
        return prt_fail_code(err, PRT_ERROR_LIMIT,
                             "%s transfer: one vertex (%llu bytes) exceeds the storage binding limit of %llu bytes", what,
                             (unsigned long long)item_bytes, (unsigned long long)max_bytes);
    if (cap > items)
        cap = items;
    uint32_t n = (uint32_t)((items + cap - 1) / cap);
    prt_render_chunk *c = calloc(n, sizeof *c);
    if (!c)
        return prt_fail(err, "out of memory");
    for (uint32_t q = 0; q < n; q++) {
        c[q].first = (uint32_t)(q * cap);
        c[q].count = (uint32_t)((items - c[q].first) < cap ? items - c[q].first : cap);
        c[q].bytes = (VkDeviceSize)c[q].count * item_bytes;
        c[q].out_offset = (VkDeviceSize)c[q].first * out_bytes;
        c[q].out_bytes = (VkDeviceSize)c[q].count * out_bytes;
    }
    *out = c;
    *count = n;
    return true;
}

/* Values per transfer texel: 4 float32, or 8 float16 packed in pairs. */
static uint32_t texel_values(bool half)
{
    return half ? 8 : 4;
}

bool prt_render_upload_chunks(prt_gpu *gpu, prt_render_chunk *chunks, uint32_t n, prt_render_chunk_fill fill,
                              const void *user, const char *what, prt_error *err)
{
    size_t max_bytes = 0;
    for (uint32_t q = 0; q < n; q++)
        if (chunks[q].bytes > max_bytes)
            max_bytes = chunks[q].bytes;
    uint32_t *tmp = malloc(max_bytes ? max_bytes : 4);
    if (!tmp)
        return prt_fail(err, "out of memory staging %zu bytes of %s", max_bytes, what);
    bool ok = true;
    for (uint32_t q = 0; q < n && ok; q++) {
        prt_render_chunk *c = &chunks[q];
        memset(tmp, 0, c->bytes);
        fill(user, c, tmp);
        ok = prt_gpu_buffer_create(gpu, c->bytes, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT, PRT_GPU_DEVICE,
                                   &c->transfer, err) &&
             prt_gpu_buffer_upload(gpu, &c->transfer, 0, tmp, c->bytes, err);
    }
    free(tmp);
    return ok;
}

/* Transfer data: item = `rows` rows of nc floats, [item][row][k]. */
typedef struct transfer_rows {
    const float *src;
    uint32_t rows, nc;
    bool half;
} transfer_rows;

/* One chunk of transfer_rows as SoA 16-byte texels (relight.comp): row r's
 * texel q of item i (values V q .. V q + V - 1, V = texel_values, zero past
 * nc) at texel (r KT + q) count + i; float32 bit patterns, or float16 pairs,
 * the even value in the low 16 bits (OR-ed into the zeroed words). The
 * halves of a float16 file are exact. */
static void fill_transfer_rows(const void *user, const prt_render_chunk *c, uint32_t *tmp)
{
    const transfer_rows *t = user;
    const uint32_t tv = texel_values(t->half), kt = (t->nc + tv - 1) / tv, nc = t->nc;
    for (uint32_t i = 0; i < c->count; i++) {
        const float *s = t->src + (size_t)(c->first + i) * t->rows * nc;
        for (uint32_t r = 0; r < t->rows; r++)
            for (uint32_t k = 0; k < tv * kt; k++) {
                float x = k < nc ? s[r * nc + k] : 0.0f;
                size_t word = (((size_t)r * kt + k / tv) * c->count + i) * 4 + (k % tv) / (tv / 4);
                if (t->half)
                    tmp[word] |= (uint32_t)prt_float_to_half(x) << (16 * (k % 2));
                else
                    memcpy(&tmp[word], &x, 4);
            }
    }
}

/* Zero-fills a buffer once (the glossy output, until the first relight). */
static bool zero_buffer(prt_gpu *gpu, prt_gpu_buffer *buf, prt_error *err)
{
    VkCommandBuffer cmd;
    if (!prt_gpu_cmd_begin(gpu, &cmd, err))
        return false;
    vkCmdFillBuffer(cmd, buf->buffer, 0, VK_WHOLE_SIZE, 0);
    return prt_gpu_cmd_submit_wait(gpu, cmd, err);
}

bool prt_render_relight_upload(prt_renderer *r, const prt_transfer *t, uint64_t max_binding, uint64_t align,
                               prt_error *err)
{
    prt_render_relight *rl = &r->state->relight;
    int nc = r->order * r->order;
    uint64_t gv4 = PRT_GPU_GLOSSY_VEC4(r->order);
    uint32_t kt = ((uint32_t)nc + texel_values(r->half) - 1) / texel_values(r->half);
    uint64_t ditem = 16ull * t->channels * kt, gitem = 16ull * t->channels * nc * kt;
    /* Compressed arrays: relight.comp runs over the clusters' basis items
     * (relight_cpca.c adds the second stage). Back sides are stored dense,
     * with no cluster: a transfer with both is relit dense, its glossy
     * matrices expanded here (the diffuse rows are always read dense). */
    const prt_cpca *dc = t->diffuse_cpca, *gc = t->glossy_cpca;
    const float *front_glossy = t->glossy;
    float *expanded = NULL;
    if (r->back_count && (dc || gc)) {
        if (gc) {
            if (!(expanded = malloc(sizeof(float) * (size_t)gc->items * gc->dim)))
                return prt_fail(err, "out of memory");
            prt_cpca_reconstruct_all(gc, expanded);
            front_glossy = expanded;
        }
        dc = gc = NULL;
    }
    /* The back sides' rows follow the vertices' (one upload of both). */
    const uint32_t rows = dc ? dc->clusters * (dc->pca + 1) : r->vertex_count + r->back_count;
    const float *diffuse = dc ? dc->basis : t->diffuse;
    float *merged = NULL;
    bool ok = true;
    if (r->back_count) {
        size_t front = (size_t)r->vertex_count * t->channels * nc, back = (size_t)r->back_count * t->channels * nc;
        if ((ok = (merged = malloc(sizeof(float) * (front + back))) != NULL)) {
            memcpy(merged, t->diffuse, sizeof(float) * front);
            memcpy(merged + front, t->back_diffuse, sizeof(float) * back);
            diffuse = merged;
        } else {
            prt_fail(err, "out of memory");
        }
    }
    ok = ok &&
         prt_render_plan_chunks(rows, ditem, 16, max_binding, align, &rl->diffuse_chunks, &r->diffuse_chunk_count,
                                "diffuse", err) &&
         prt_render_upload_chunks(r->gpu, rl->diffuse_chunks, r->diffuse_chunk_count, fill_transfer_rows,
                                  &(transfer_rows){diffuse, (uint32_t)t->channels, (uint32_t)nc, r->half},
                                  "transfer data", err);
    free(merged);
    const uint32_t gitems = gc ? gc->clusters * (gc->pca + 1) : t->glossy_count + r->back_glossy_offset;
    if (!ok || !prt_render_plan_chunks(gitems, gitem, 16 * gv4, max_binding, align, &rl->glossy_chunks,
                                       &r->glossy_chunk_count, "glossy", err)) {
        free(expanded);
        return false;
    }
    /* Back sides' matrices: slot g + G holds the back side of front slot g's
     * vertex, or a copy of the front's where it has none. */
    const float *gsrc = gc ? gc->basis : front_glossy;
    float *gmerged = NULL;
    if (r->back_glossy_offset) {
        const size_t per = (size_t)t->channels * nc * nc, G = t->glossy_count;
        if (!(gmerged = malloc(sizeof(float) * 2 * G * per))) {
            free(expanded);
            return prt_fail(err, "out of memory");
        }
        memcpy(gmerged, front_glossy, sizeof(float) * G * per);
        memcpy(gmerged + G * per, front_glossy, sizeof(float) * G * per);
        for (uint32_t b = 0; b < t->back_count; b++) {
            int32_t fs = t->glossy_slot[t->back_vertex[b]], bs = t->back_glossy_slot[b];
            if (fs >= 0 && bs >= 0)
                memcpy(gmerged + (G + (size_t)fs) * per, t->back_glossy + (size_t)bs * per, sizeof(float) * per);
        }
        gsrc = gmerged;
    }
    r->transfer_bytes = ditem * rows + gitem * gitems;
    ok = prt_render_upload_chunks(r->gpu, rl->glossy_chunks, r->glossy_chunk_count, fill_transfer_rows,
                                  &(transfer_rows){gsrc, (uint32_t)(t->channels * nc), (uint32_t)nc, r->half},
                                  "transfer data", err);
    free(gmerged);
    free(expanded);
    if (!ok || !prt_render_combine_upload(r, t, dc, gc, max_binding, align, err))
        return false;

    /* Outputs: one vec4 per vertex, GV4 per glossy slot. */
    return prt_render_device_buffer(r, 16ull * (r->vertex_count + r->back_count), &rl->diffuse_out, "per-vertex diffuse output",
                                    err) &&
           prt_render_device_buffer(r, 16 * gv4 * (t->glossy_count ? t->glossy_count + r->back_glossy_offset : 1),
                                    &rl->glossy_out,
                                    "glossy output", err) &&
           zero_buffer(r->gpu, &rl->glossy_out, err);
}

bool prt_render_compute_pipeline(prt_renderer *r, const uint32_t *spv, size_t spv_size, const int32_t *values,
                                 uint32_t value_count, VkPipelineLayout layout, VkPipeline *out, prt_error *err)
{
    VkSpecializationMapEntry entries[16];
    if (value_count > sizeof entries / sizeof *entries)
        return prt_fail(err, "compute pipeline: %u specialisation constants (at most 16)", value_count);
    VkShaderModule mod;
    if (!prt_gpu_shader_create(r->gpu, spv, spv_size, &mod, err))
        return false;
    VkSpecializationInfo spec = prt_render_spec_info(value_count, entries, values);
    VkComputePipelineCreateInfo ci = {
        .sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO,
        .stage = {.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
                  .stage = VK_SHADER_STAGE_COMPUTE_BIT, .module = mod, .pName = "main",
                  .pSpecializationInfo = &spec},
        .layout = layout};
    bool ok = VK_CHECK(vkCreateComputePipelines(r->gpu->device, VK_NULL_HANDLE, 1, &ci, NULL, out));
    vkDestroyShaderModule(r->gpu->device, mod, NULL);
    return ok;
}

bool prt_render_compute_layout(prt_renderer *r, const VkDescriptorSetLayoutBinding *bindings, uint32_t count,
                               uint32_t push_bytes, VkDescriptorSetLayout *set_layout, VkPipelineLayout *layout,
                               prt_error *err)
{
    VkDevice dev = r->gpu->device;
    VkDescriptorSetLayoutCreateInfo lci = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
                                           .bindingCount = count, .pBindings = bindings};
    if (!VK_CHECK(vkCreateDescriptorSetLayout(dev, &lci, NULL, set_layout)))
        return false;
    VkPushConstantRange pc = {VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes};
    VkPipelineLayoutCreateInfo plci = {.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO,
                                       .setLayoutCount = 1, .pSetLayouts = set_layout,
                                       .pushConstantRangeCount = 1, .pPushConstantRanges = &pc};
    return VK_CHECK(vkCreatePipelineLayout(dev, &plci, NULL, layout));
}

static bool create_compute(prt_renderer *r, int glossy, VkPipeline *out, prt_error *err)
{
    int32_t values[PRT_SPEC_RELIGHT_COUNT] = {[PRT_SPEC_RELIGHT_ORDER] = r->order,
                                              [PRT_SPEC_RELIGHT_CHANNELS] = r->channels,
                                              [PRT_SPEC_RELIGHT_GLOSSY] = glossy,
                                              [PRT_SPEC_RELIGHT_HALF] = r->half};
    return prt_render_compute_pipeline(r, prt_spv_relight_comp, sizeof prt_spv_relight_comp, values,
                                       PRT_SPEC_RELIGHT_COUNT, r->state->relight.layout, out, err);
}

bool prt_render_relight_pipelines(prt_renderer *r, prt_error *err)
{
    prt_render_relight *rl = &r->state->relight;
    const VkDescriptorSetLayoutBinding rb[PRT_RELIGHT_BINDINGS] = {
        {PRT_RELIGHT_BIND_FRAME, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL},
        {PRT_RELIGHT_BIND_TRANSFER, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL},
        {PRT_RELIGHT_BIND_OUT, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL}};
    return prt_render_compute_layout(r, rb, PRT_RELIGHT_BINDINGS, sizeof(prt_gpu_relight_push), &rl->set_layout,
                                     &rl->layout, err) &&
           create_compute(r, 0, &rl->diffuse, err) && (!r->glossy_count || create_compute(r, 1, &rl->glossy, err)) &&
           prt_render_combine_pipelines(r, err);
}

bool prt_render_relight_sets(prt_renderer *r, prt_error *err)
{
    VkDevice dev = r->gpu->device;
    prt_render_relight *rl = &r->state->relight;
    uint32_t relight_sets = r->diffuse_chunk_count + r->glossy_chunk_count;
    VkDescriptorSetAllocateInfo ai = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO,
                                      .descriptorPool = r->state->pool, .descriptorSetCount = 1,
                                      .pSetLayouts = &rl->set_layout};
    for (uint32_t k = 0; k < relight_sets; k++) {
        bool glossy = k >= r->diffuse_chunk_count;
        prt_render_chunk *c = glossy ? &rl->glossy_chunks[k - r->diffuse_chunk_count] : &rl->diffuse_chunks[k];
        VkBufferViewCreateInfo vci = {.sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO,
                                      .buffer = c->transfer.buffer, .format = VK_FORMAT_R32G32B32A32_UINT,
                                      .range = c->bytes};
        if (!VK_CHECK(vkCreateBufferView(dev, &vci, NULL, &c->view)))
            return false;
        if (!VK_CHECK(vkAllocateDescriptorSets(dev, &ai, &c->set)))
            return false;
        VkWriteDescriptorSet w[3];
        VkDescriptorBufferInfo bi[2];
        prt_render_write_buffer(&w[0], &bi[0], c->set, PRT_RELIGHT_BIND_FRAME, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,
                                r->state->frame_ubo.buffer, 0, VK_WHOLE_SIZE);
        prt_render_combine *cb = glossy ? &rl->glossy_combine : &rl->diffuse_combine;
        prt_gpu_buffer *out = cb->clusters ? &cb->basis_out : glossy ? &rl->glossy_out : &rl->diffuse_out;
        prt_render_write_buffer(&w[1], &bi[1], c->set, PRT_RELIGHT_BIND_OUT, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                                out->buffer, c->out_offset, c->out_bytes);
        w[2] = (VkWriteDescriptorSet){.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = c->set,
                                      .dstBinding = PRT_RELIGHT_BIND_TRANSFER, .descriptorCount = 1,
                                      .descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER,
                                      .pTexelBufferView = &c->view};
        vkUpdateDescriptorSets(dev, 3, w, 0, NULL);
    }
    return prt_render_combine_sets(r, err);
}

static void dispatch_chunks(prt_renderer *r, VkCommandBuffer cmd, VkPipeline pipe, const prt_render_chunk *chunks,
                            uint32_t n)
{
    VkPipelineLayout layout = r->state->relight.layout;
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipe);
    for (uint32_t q = 0; q < n; q++) {
        prt_gpu_relight_push pc = {chunks[q].count};
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, layout, 0, 1, &chunks[q].set, 0, NULL);
        vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof pc, &pc);
        vkCmdDispatch(cmd, (chunks[q].count + PRT_RELIGHT_WG - 1) / PRT_RELIGHT_WG, 1, 1);
    }
}

void prt_render_relight_dispatch(prt_renderer *r, VkCommandBuffer cmd)
{
    prt_render_relight *rl = &r->state->relight;
    dispatch_chunks(r, cmd, rl->diffuse, rl->diffuse_chunks, r->diffuse_chunk_count);
    if (r->glossy_count)
        dispatch_chunks(r, cmd, rl->glossy, rl->glossy_chunks, r->glossy_chunk_count);
    prt_render_combine_dispatch(r, cmd);
}

bool prt_renderer_read_relight(prt_renderer *r, float *diffuse, float *glossy, prt_error *err)
{
    prt_render_relight *rl = &r->state->relight;
    int nc = r->order * r->order;
    if (diffuse && !prt_gpu_buffer_download(r->gpu, &rl->diffuse_out, 0, diffuse, 16ull * r->vertex_count, err))
        return false;
    if (!glossy || !r->glossy_count)
        return true;
    size_t stride = 4 * (size_t)PRT_GPU_GLOSSY_VEC4(r->order);
    float *all = malloc(sizeof(float) * stride * r->glossy_count);
    if (!all)
        return prt_fail(err, "out of memory");
    bool ok = prt_gpu_buffer_download(r->gpu, &rl->glossy_out, 0, all, sizeof(float) * stride * r->glossy_count,
                                      err);
    for (uint32_t g = 0; ok && g < r->glossy_count; g++)
        memcpy(glossy + (size_t)g * 3 * nc, all + g * stride, sizeof(float) * 3 * (size_t)nc);
    free(all);
    return ok;
}

void prt_render_destroy_chunks(prt_gpu *gpu, prt_render_chunk *chunks, uint32_t n)
{
    for (uint32_t q = 0; chunks && q < n; q++) {
        if (chunks[q].view)
            vkDestroyBufferView(gpu->device, chunks[q].view, NULL);
        prt_gpu_buffer_destroy(gpu, &chunks[q].transfer);
    }
    free(chunks);
}

void prt_render_relight_destroy(prt_renderer *r)
{
    VkDevice dev = r->gpu->device;
    prt_render_relight *rl = &r->state->relight;
    prt_gpu_buffer_destroy(r->gpu, &rl->diffuse_out);
    prt_gpu_buffer_destroy(r->gpu, &rl->glossy_out);
    if (rl->diffuse)
        vkDestroyPipeline(dev, rl->diffuse, NULL);
    if (rl->glossy)
        vkDestroyPipeline(dev, rl->glossy, NULL);
    if (rl->layout)
        vkDestroyPipelineLayout(dev, rl->layout, NULL);
    if (rl->set_layout)
        vkDestroyDescriptorSetLayout(dev, rl->set_layout, NULL);
    prt_render_destroy_chunks(r->gpu, rl->diffuse_chunks, r->diffuse_chunk_count);
    prt_render_destroy_chunks(r->gpu, rl->glossy_chunks, r->glossy_chunk_count);
    prt_render_combine_destroy(r);
}
