/* The PRT renderer: resources sized from a .prt, one frame recorded into a
 * caller's command buffer (see renderer.h). */
#include "render/renderer.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "prtfile/half.h"
#include "render/light.h"

#include "background.frag.h"
#include "background.vert.h"
#include "glossy.frag.h"
#include "relight.comp.h"
#include "shade.frag.h"
#include "shade.frag_vis.h"
#include "shade.vert.h"
#include "shade.vert_vis.h"

#define TIMESTAMPS 3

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
static bool plan_chunks(uint32_t items, uint64_t item_bytes, uint64_t out_bytes, uint64_t max_bytes, uint64_t align,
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
        return prt_fail(err, "%s transfer: one vertex (%llu bytes) exceeds the storage binding limit of %llu bytes",
                        what, (unsigned long long)item_bytes, (unsigned long long)max_bytes);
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

/* Uploads transfer data (item = `rows` rows of nc floats, [item][row][k])
 * into each chunk's own buffer of SoA 16-byte texels (relight.comp): row r's
 * texel q of item i (values V q .. V q + V - 1, V = texel_values, zero past
 * nc) at texel (r KT + q) count + i; float32 bit patterns, or float16 pairs,
 * the even value in the low 16 bits. The halves of a float16 file are
 * exact. */
static bool upload_chunks(prt_gpu *gpu, prt_render_chunk *chunks, uint32_t n, const float *src, uint32_t rows,
                          uint32_t nc, bool half, prt_error *err)
{
    uint32_t tv = texel_values(half), kt = (nc + tv - 1) / tv;
    size_t max_bytes = 0;
    for (uint32_t q = 0; q < n; q++)
        if (chunks[q].bytes > max_bytes)
            max_bytes = chunks[q].bytes;
    uint32_t *tmp = malloc(max_bytes ? max_bytes : 4);
    if (!tmp)
        return prt_fail(err, "out of memory staging %zu bytes of transfer data", max_bytes);
    bool ok = true;
    for (uint32_t q = 0; q < n && ok; q++) {
        prt_render_chunk *c = &chunks[q];
        memset(tmp, 0, c->bytes); /* float16 pairs are OR-ed in */
        for (uint32_t i = 0; i < c->count; i++) {
            const float *s = src + (size_t)(c->first + i) * rows * nc;
            for (uint32_t r = 0; r < rows; r++)
                for (uint32_t k = 0; k < tv * kt; k++) {
                    float x = k < nc ? s[r * nc + k] : 0.0f;
                    size_t word = (((size_t)r * kt + k / tv) * c->count + i) * 4 + (k % tv) / (tv / 4);
                    if (half)
                        tmp[word] |= (uint32_t)prt_float_to_half(x) << (16 * (k % 2));
                    else
                        memcpy(&tmp[word], &x, 4);
                }
        }
        ok = prt_gpu_buffer_create(gpu, c->bytes, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT, PRT_GPU_DEVICE,
                                   &c->transfer, err) &&
             prt_gpu_buffer_upload(gpu, &c->transfer, 0, tmp, c->bytes, err);
    }
    free(tmp);
    return ok;
}

/* Mesh, material and relight output buffers. The shaders read them through
 * texel views (element counts checked in prt_renderer_create) or, the
 * outputs, write them chunk by chunk: the whole buffer must only fit one
 * allocation. */
static bool device_buffer(prt_renderer *r, VkDeviceSize size, prt_gpu_buffer *buf, const char *what,
                          prt_error *err)
{
    if (size > r->gpu->max_allocation)
        return prt_fail(err, "%s: %llu bytes exceed the device's largest allocation (%llu bytes)", what,
                        (unsigned long long)size, (unsigned long long)r->gpu->max_allocation);
    return prt_gpu_buffer_create(r->gpu, size,
                                 VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
                                     VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
                                 PRT_GPU_DEVICE, buf, err);
}

static bool upload_storage(prt_renderer *r, prt_gpu_buffer *buf, const void *data, VkDeviceSize size,
                           const char *what, prt_error *err)
{
    return device_buffer(r, size, buf, what, err) && prt_gpu_buffer_upload(r->gpu, buf, 0, data, size, err);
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

static bool create_textures(prt_renderer *r, const prt_scene *scene, prt_error *err)
{
    r->texture_count = scene->texture_count ? scene->texture_count : 1;
    r->textures = calloc(r->texture_count, sizeof *r->textures);
    if (!r->textures)
        return prt_fail(err, "out of memory");
    for (uint32_t i = 0; i < r->texture_count; i++) {
        static const uint8_t white[4] = {255, 255, 255, 255};
        const prt_texture *t = scene->texture_count ? &scene->textures[i] : NULL;
        uint32_t w = t ? (uint32_t)t->width : 1, h = t ? (uint32_t)t->height : 1;
        /* sRGB format: the sampler decodes base colour to linear per texel. */
        if (!prt_gpu_image_create(r->gpu, w, h, VK_FORMAT_R8G8B8A8_SRGB,
                                  VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                  VK_IMAGE_ASPECT_COLOR_BIT, &r->textures[i], err) ||
            !prt_gpu_image_upload(r->gpu, &r->textures[i], t ? t->rgba : white, 4, err))
            return false;
    }
    VkSamplerCreateInfo sci = {.sType = VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO,
                               .magFilter = VK_FILTER_LINEAR, .minFilter = VK_FILTER_LINEAR,
                               .mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST,
                               .addressModeU = VK_SAMPLER_ADDRESS_MODE_REPEAT,
                               .addressModeV = VK_SAMPLER_ADDRESS_MODE_REPEAT,
                               .addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT, .maxLod = 0};
    if (!VK_CHECK(vkCreateSampler(r->gpu->device, &sci, NULL, &r->tex_sampler)))
        return false;
    sci.magFilter = sci.minFilter = VK_FILTER_NEAREST;
    sci.addressModeU = sci.addressModeV = sci.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    return VK_CHECK(vkCreateSampler(r->gpu->device, &sci, NULL, &r->env_sampler));
}

static bool create_env_image(prt_renderer *r, const prt_image *env, prt_error *err)
{
    int w = env ? env->width : 1, h = env ? env->height : 1;
    float *rgba = malloc(sizeof(float) * 4 * (size_t)w * h);
    if (!rgba)
        return prt_fail(err, "out of memory");
    for (long p = 0; p < (long)w * h; p++)
        for (int c = 0; c < 4; c++)
            rgba[4 * p + c] = (env && c < 3) ? env->pixels[p * env->channels + (c < env->channels ? c : 0)] : 0.0f;
    prt_gpu_image img;
    bool ok = prt_gpu_image_create(r->gpu, (uint32_t)w, (uint32_t)h, VK_FORMAT_R32G32B32A32_SFLOAT,
                                   VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                   VK_IMAGE_ASPECT_COLOR_BIT, &img, err) &&
              prt_gpu_image_upload(r->gpu, &img, rgba, 16, err);
    free(rgba);
    if (!ok)
        return false;
    prt_gpu_image_destroy(r->gpu, &r->env);
    r->env = img;
    return true;
}

static bool create_layouts(prt_renderer *r, prt_error *err)
{
    VkDevice dev = r->gpu->device;
    VkDescriptorSetLayoutBinding rb[PRT_RELIGHT_BINDINGS] = {
        {PRT_RELIGHT_BIND_FRAME, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL},
        {PRT_RELIGHT_BIND_TRANSFER, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL},
        {PRT_RELIGHT_BIND_OUT, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, NULL}};
    VkDescriptorSetLayoutCreateInfo lci = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
                                           .bindingCount = PRT_RELIGHT_BINDINGS, .pBindings = rb};
    if (!VK_CHECK(vkCreateDescriptorSetLayout(dev, &lci, NULL, &r->relight_dsl)))
        return false;
    const VkShaderStageFlags vf = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    VkDescriptorSetLayoutBinding sb[PRT_SHADE_BINDINGS];
    for (uint32_t b = 0; b < PRT_SHADE_BINDINGS; b++)
        sb[b] = (VkDescriptorSetLayoutBinding){b, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, vf, NULL};
    sb[PRT_SHADE_BIND_FRAME].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    sb[PRT_SHADE_BIND_TEXTURES].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    sb[PRT_SHADE_BIND_TEXTURES].descriptorCount = r->texture_count;
    sb[PRT_SHADE_BIND_ENV].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    sb[PRT_SHADE_BIND_MATERIALS].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    lci.bindingCount = PRT_SHADE_BINDINGS;
    lci.pBindings = sb;
    if (!VK_CHECK(vkCreateDescriptorSetLayout(dev, &lci, NULL, &r->shade_dsl)))
        return false;
    VkDescriptorSetLayoutBinding tb = {PRT_TARGET_BIND_VIS, VK_DESCRIPTOR_TYPE_INPUT_ATTACHMENT, 1,
                                       VK_SHADER_STAGE_FRAGMENT_BIT, NULL};
    lci.bindingCount = 1;
    lci.pBindings = &tb;
    if (r->visibility && !VK_CHECK(vkCreateDescriptorSetLayout(dev, &lci, NULL, &r->target_dsl)))
        return false;

    VkPushConstantRange rpc = {VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(prt_gpu_relight_push)};
    VkPipelineLayoutCreateInfo plci = {.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO,
                                       .setLayoutCount = 1, .pSetLayouts = &r->relight_dsl,
                                       .pushConstantRangeCount = 1, .pPushConstantRanges = &rpc};
    if (!VK_CHECK(vkCreatePipelineLayout(dev, &plci, NULL, &r->relight_layout)))
        return false;
    VkPushConstantRange spc = {VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(prt_gpu_shade_push)};
    VkDescriptorSetLayout sets[2] = {r->shade_dsl, r->target_dsl};
    plci.setLayoutCount = r->visibility ? 2 : 1;
    plci.pSetLayouts = sets;
    plci.pPushConstantRanges = &spc;
    return VK_CHECK(vkCreatePipelineLayout(dev, &plci, NULL, &r->shade_layout));
}

/* Specialization constants 0..n-1 (PRT_SPEC_*), constant id's 32-bit value
 * at values[id]; entries is filled in. */
static VkSpecializationInfo spec_info(uint32_t n, VkSpecializationMapEntry *entries, const int32_t *values)
{
    for (uint32_t id = 0; id < n; id++)
        entries[id] = (VkSpecializationMapEntry){id, id * (uint32_t)sizeof(int32_t), sizeof(int32_t)};
    return (VkSpecializationInfo){n, entries, n * sizeof(int32_t), values};
}

static bool create_compute(prt_renderer *r, int glossy, VkPipeline *out, prt_error *err)
{
    VkShaderModule mod;
    if (!prt_gpu_shader_create(r->gpu, prt_spv_relight_comp, sizeof prt_spv_relight_comp, &mod, err))
        return false;
    int32_t values[PRT_SPEC_RELIGHT_COUNT] = {[PRT_SPEC_RELIGHT_ORDER] = r->order,
                                              [PRT_SPEC_RELIGHT_CHANNELS] = r->channels,
                                              [PRT_SPEC_RELIGHT_GLOSSY] = glossy,
                                              [PRT_SPEC_RELIGHT_HALF] = r->half};
    VkSpecializationMapEntry entries[PRT_SPEC_RELIGHT_COUNT];
    VkSpecializationInfo spec = spec_info(PRT_SPEC_RELIGHT_COUNT, entries, values);
    VkComputePipelineCreateInfo ci = {
        .sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO,
        .stage = {.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO,
                  .stage = VK_SHADER_STAGE_COMPUTE_BIT, .module = mod, .pName = "main",
                  .pSpecializationInfo = &spec},
        .layout = r->relight_layout};
    bool ok = VK_CHECK(vkCreateComputePipelines(r->gpu->device, VK_NULL_HANDLE, 1, &ci, NULL, out));
    vkDestroyShaderModule(r->gpu->device, mod, NULL);
    return ok;
}

/* Attachments: 0 colour, 1 depth (+ stencil in glossy scenes), 2 visibility
 * (glossy scenes). Without glossy materials one subpass draws the background
 * and the mesh. With them, subpass 0 draws the mesh (colour, visibility,
 * depth, stencil = what each pixel shows) and subpass 1 adds the glossy term
 * where the stencil says glossy (reads visibility, blends colour) and the
 * background where it says nothing. */
static bool create_render_pass(prt_renderer *r, prt_error *err)
{
    VkImageLayout final = r->params.final_layout;
    VkAttachmentDescription att[3] = {
        {0, r->params.color_format, VK_SAMPLE_COUNT_1_BIT, VK_ATTACHMENT_LOAD_OP_CLEAR,
         VK_ATTACHMENT_STORE_OP_STORE, VK_ATTACHMENT_LOAD_OP_DONT_CARE, VK_ATTACHMENT_STORE_OP_DONT_CARE,
         VK_IMAGE_LAYOUT_UNDEFINED, final},
        {0, r->depth_format, VK_SAMPLE_COUNT_1_BIT, VK_ATTACHMENT_LOAD_OP_CLEAR, VK_ATTACHMENT_STORE_OP_DONT_CARE,
         r->visibility ? VK_ATTACHMENT_LOAD_OP_CLEAR : VK_ATTACHMENT_LOAD_OP_DONT_CARE,
         VK_ATTACHMENT_STORE_OP_DONT_CARE, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL},
        {0, VK_FORMAT_R32_UINT, VK_SAMPLE_COUNT_1_BIT, VK_ATTACHMENT_LOAD_OP_CLEAR,
         VK_ATTACHMENT_STORE_OP_DONT_CARE, VK_ATTACHMENT_LOAD_OP_DONT_CARE, VK_ATTACHMENT_STORE_OP_DONT_CARE,
         VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL}};
    VkAttachmentReference cref[2] = {{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL},
                                     {2, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL}};
    VkAttachmentReference dref = {1, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
    VkAttachmentReference vref = {2, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkSubpassDescription sub[2] = {
        {.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS, .colorAttachmentCount = r->visibility ? 2 : 1,
         .pColorAttachments = cref, .pDepthStencilAttachment = &dref},
        {.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS, .inputAttachmentCount = 1,
         .pInputAttachments = &vref, .colorAttachmentCount = 1, .pColorAttachments = cref,
         .pDepthStencilAttachment = &dref}};
    uint32_t last = r->visibility ? 1 : 0;
    const VkPipelineStageFlags frag_tests = VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                                            VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT;
    const VkAccessFlags color_rw = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_COLOR_ATTACHMENT_READ_BIT;
    bool to_transfer = final == VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    VkSubpassDependency deps[3] = {
        /* Previous use of the images (earlier frames, the presentation
         * engine through the caller's semaphore, the glossy subpass's
         * reads of the visibility attachment). */
        {VK_SUBPASS_EXTERNAL, 0,
         VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | frag_tests | VK_PIPELINE_STAGE_TRANSFER_BIT |
             VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
         VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | frag_tests,
         VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
         color_rw | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT, 0},
        {last, VK_SUBPASS_EXTERNAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
         to_transfer ? VK_PIPELINE_STAGE_TRANSFER_BIT : VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT,
         VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, to_transfer ? VK_ACCESS_TRANSFER_READ_BIT : 0, 0},
        /* Subpass 1 tests the stencil, reads the visibility its pixel was
         * given and blends onto the colour written there. */
        {0, 1, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | frag_tests,
         VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT | VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | frag_tests,
         VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT,
         VK_ACCESS_INPUT_ATTACHMENT_READ_BIT | color_rw | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT,
         VK_DEPENDENCY_BY_REGION_BIT}};
    VkRenderPassCreateInfo rci = {.sType = VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO,
                                  .attachmentCount = r->visibility ? 3 : 2, .pAttachments = att,
                                  .subpassCount = last + 1, .pSubpasses = sub,
                                  .dependencyCount = r->visibility ? 3 : 2, .pDependencies = deps};
    return VK_CHECK(vkCreateRenderPass(r->gpu->device, &rci, NULL, &r->render_pass));
}

typedef enum pipeline_kind { PIPE_BACKGROUND, PIPE_MESH, PIPE_GLOSSY } pipeline_kind;

static bool create_graphics(prt_renderer *r, pipeline_kind kind, VkCullModeFlags cull, VkPipeline *out,
                            prt_error *err)
{
    VkShaderModule vs = VK_NULL_HANDLE, fs = VK_NULL_HANDLE;
    bool vis = r->visibility, ok;
    if (kind == PIPE_MESH)
        ok = prt_gpu_shader_create(r->gpu, vis ? prt_spv_shade_vert_vis : prt_spv_shade_vert,
                                   vis ? sizeof prt_spv_shade_vert_vis : sizeof prt_spv_shade_vert, &vs, err) &&
             prt_gpu_shader_create(r->gpu, vis ? prt_spv_shade_frag_vis : prt_spv_shade_frag,
                                   vis ? sizeof prt_spv_shade_frag_vis : sizeof prt_spv_shade_frag, &fs, err);
    else
        ok = prt_gpu_shader_create(r->gpu, prt_spv_background_vert, sizeof prt_spv_background_vert, &vs, err) &&
             (kind == PIPE_GLOSSY
                  ? prt_gpu_shader_create(r->gpu, prt_spv_glossy_frag, sizeof prt_spv_glossy_frag, &fs, err)
                  : prt_gpu_shader_create(r->gpu, prt_spv_background_frag, sizeof prt_spv_background_frag, &fs,
                                          err));
    if (ok) {
        int32_t values[PRT_SPEC_SHADE_COUNT] = {[PRT_SPEC_SHADE_TEXTURES] = (int32_t)r->texture_count,
                                                [PRT_SPEC_SHADE_ORDER] = r->order,
                                                [PRT_SPEC_SHADE_HAS_UVS] = r->has_uvs,
                                                [PRT_SPEC_SHADE_HAS_COLORS] = r->has_colors};
        VkSpecializationMapEntry entries[PRT_SPEC_SHADE_COUNT];
        VkSpecializationInfo spec = spec_info(PRT_SPEC_SHADE_COUNT, entries, values);
        /* Subpass 0 of a glossy scene also writes the visibility attachment.
         * Subpass 1 adds the glossy term onto the colour, alpha kept. */
        VkPipelineColorBlendAttachmentState blend[2] = {{.colorWriteMask = 0xf}, {.colorWriteMask = 0xf}};
        if (kind == PIPE_GLOSSY)
            blend[0] = (VkPipelineColorBlendAttachmentState){
                .blendEnable = VK_TRUE, .srcColorBlendFactor = VK_BLEND_FACTOR_ONE,
                .dstColorBlendFactor = VK_BLEND_FACTOR_ONE, .colorBlendOp = VK_BLEND_OP_ADD,
                .srcAlphaBlendFactor = VK_BLEND_FACTOR_ZERO, .dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE,
                .alphaBlendOp = VK_BLEND_OP_ADD, .colorWriteMask = 0xf};
        /* Glossy scenes: the mesh stamps each pixel it covers with its
         * draw's PRT_STENCIL_* (dynamic reference); subpass 1 shades only
         * the pixels stamped glossy (glossy.frag) or never stamped
         * (background), which lavapipe rejects block by block before the
         * shader runs. */
        VkStencilOpState stencil = {.failOp = VK_STENCIL_OP_KEEP, .passOp = VK_STENCIL_OP_KEEP,
                                    .depthFailOp = VK_STENCIL_OP_KEEP, .compareOp = VK_COMPARE_OP_EQUAL,
                                    .compareMask = 0xff, .writeMask = 0,
                                    .reference = kind == PIPE_GLOSSY ? PRT_STENCIL_GLOSSY : PRT_STENCIL_NOTHING};
        if (kind == PIPE_MESH) {
            stencil.passOp = VK_STENCIL_OP_REPLACE;
            stencil.compareOp = VK_COMPARE_OP_ALWAYS;
            stencil.writeMask = 0xff;
        }
        bool subpass1 = vis && kind != PIPE_MESH;
        /* The projection flips y (Vulkan clip space), which keeps glTF's
         * counter-clockwise front faces counter-clockwise here. */
        prt_gpu_raster_desc rd = {.vs = vs, .fs = fs, .vs_spec = &spec, .fs_spec = &spec, .cull = cull,
                                  .depth = kind == PIPE_MESH, .stencil = vis ? &stencil : NULL,
                                  .stencil_ref_dynamic = vis && kind == PIPE_MESH, .layout = r->shade_layout,
                                  .render_pass = r->render_pass, .subpass = subpass1 ? 1 : 0,
                                  .blend = blend, .blend_count = (vis && !subpass1) ? 2 : 1};
        ok = prt_gpu_raster_pipeline_create(r->gpu, &rd, out, err);
    }
    if (vs)
        vkDestroyShaderModule(r->gpu->device, vs, NULL);
    if (fs)
        vkDestroyShaderModule(r->gpu->device, fs, NULL);
    return ok;
}

static void write_buffer(VkWriteDescriptorSet *w, VkDescriptorBufferInfo *bi, VkDescriptorSet set,
                         uint32_t binding, VkDescriptorType type, VkBuffer buf, VkDeviceSize offset,
                         VkDeviceSize range)
{
    *bi = (VkDescriptorBufferInfo){buf, offset, range};
    *w = (VkWriteDescriptorSet){.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = set,
                                .dstBinding = binding, .descriptorCount = 1, .descriptorType = type,
                                .pBufferInfo = bi};
}

static void write_env_descriptor(prt_renderer *r)
{
    VkDescriptorImageInfo ii = {r->env_sampler, r->env.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkWriteDescriptorSet w = {.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->shade_set,
                              .dstBinding = PRT_SHADE_BIND_ENV, .descriptorCount = 1,
                              .descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, .pImageInfo = &ii};
    vkUpdateDescriptorSets(r->gpu->device, 1, &w, 0, NULL);
}

static bool create_descriptors(prt_renderer *r, prt_error *err)
{
    VkDevice dev = r->gpu->device;
    uint32_t relight_sets = r->diffuse_chunk_count + r->glossy_chunk_count;
    VkDescriptorPoolSize sizes[4] = {
        {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, relight_sets + 1},
        {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, relight_sets + 1},
        {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, relight_sets + 7},
        {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, r->texture_count + 1}};
    VkDescriptorPoolCreateInfo pci = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO,
                                      .maxSets = relight_sets + 1, .poolSizeCount = 4, .pPoolSizes = sizes};
    if (!VK_CHECK(vkCreateDescriptorPool(dev, &pci, NULL, &r->pool)))
        return false;
    VkDescriptorSetAllocateInfo ai = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO,
                                      .descriptorPool = r->pool, .descriptorSetCount = 1};
    for (uint32_t k = 0; k < relight_sets; k++) {
        bool glossy = k >= r->diffuse_chunk_count;
        prt_render_chunk *c = glossy ? &r->glossy_chunks[k - r->diffuse_chunk_count] : &r->diffuse_chunks[k];
        VkBufferViewCreateInfo vci = {.sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO,
                                      .buffer = c->transfer.buffer, .format = VK_FORMAT_R32G32B32A32_UINT,
                                      .range = c->bytes};
        if (!VK_CHECK(vkCreateBufferView(dev, &vci, NULL, &c->view)))
            return false;
        ai.pSetLayouts = &r->relight_dsl;
        if (!VK_CHECK(vkAllocateDescriptorSets(dev, &ai, &c->set)))
            return false;
        VkWriteDescriptorSet w[3];
        VkDescriptorBufferInfo bi[2];
        write_buffer(&w[0], &bi[0], c->set, PRT_RELIGHT_BIND_FRAME, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,
                     r->frame_ubo.buffer, 0, VK_WHOLE_SIZE);
        prt_gpu_buffer *out = glossy ? &r->glossy_out : &r->diffuse_out;
        write_buffer(&w[1], &bi[1], c->set, PRT_RELIGHT_BIND_OUT, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                     out->buffer, c->out_offset, c->out_bytes);
        w[2] = (VkWriteDescriptorSet){.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = c->set,
                                      .dstBinding = PRT_RELIGHT_BIND_TRANSFER, .descriptorCount = 1,
                                      .descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER,
                                      .pTexelBufferView = &c->view};
        vkUpdateDescriptorSets(dev, 3, w, 0, NULL);
    }
    ai.pSetLayouts = &r->shade_dsl;
    if (!VK_CHECK(vkAllocateDescriptorSets(dev, &ai, &r->shade_set)))
        return false;
    /* Texel views, in the order of renderer.h's shade_views. */
    const struct {
        prt_gpu_buffer *buf;
        VkFormat format;
        uint32_t binding;
    } tv[7] = {{&r->triangles, VK_FORMAT_R32G32B32A32_UINT, PRT_SHADE_BIND_TRIANGLES},
               {&r->positions4, VK_FORMAT_R32G32B32A32_SFLOAT, PRT_SHADE_BIND_POSITIONS},
               {&r->normals4, VK_FORMAT_R32G32B32A32_SFLOAT, PRT_SHADE_BIND_NORMALS},
               {&r->uvs, VK_FORMAT_R32G32_SFLOAT, PRT_SHADE_BIND_UVS},
               {&r->colors, VK_FORMAT_R32G32B32A32_SFLOAT, PRT_SHADE_BIND_COLORS},
               {&r->diffuse_out, VK_FORMAT_R32G32B32A32_SFLOAT, PRT_SHADE_BIND_DIFFUSE},
               {&r->glossy_out, VK_FORMAT_R32G32B32A32_SFLOAT, PRT_SHADE_BIND_GLOSSY}};
    VkWriteDescriptorSet w[10];
    VkDescriptorBufferInfo bi[2];
    for (int k = 0; k < 7; k++) {
        VkBufferViewCreateInfo vci = {.sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO,
                                      .buffer = tv[k].buf->buffer, .format = tv[k].format, .range = VK_WHOLE_SIZE};
        if (!VK_CHECK(vkCreateBufferView(dev, &vci, NULL, &r->shade_views[k])))
            return false;
        w[3 + k] = (VkWriteDescriptorSet){.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->shade_set,
                                          .dstBinding = tv[k].binding, .descriptorCount = 1,
                                          .descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER,
                                          .pTexelBufferView = &r->shade_views[k]};
    }
    write_buffer(&w[0], &bi[0], r->shade_set, PRT_SHADE_BIND_FRAME, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,
                 r->frame_ubo.buffer, 0, VK_WHOLE_SIZE);
    write_buffer(&w[1], &bi[1], r->shade_set, PRT_SHADE_BIND_MATERIALS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                 r->material_buf.buffer, 0, VK_WHOLE_SIZE);
    VkDescriptorImageInfo *ii = calloc(r->texture_count, sizeof *ii);
    if (!ii)
        return prt_fail(err, "out of memory");
    for (uint32_t t = 0; t < r->texture_count; t++)
        ii[t] = (VkDescriptorImageInfo){r->tex_sampler, r->textures[t].view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    w[2] = (VkWriteDescriptorSet){.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->shade_set,
                                  .dstBinding = PRT_SHADE_BIND_TEXTURES, .descriptorCount = r->texture_count,
                                  .descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, .pImageInfo = ii};
    vkUpdateDescriptorSets(dev, 10, w, 0, NULL);
    free(ii);
    write_env_descriptor(r);
    return true;
}

/* Triangles grouped by material (one draw each), as records of 4 uints:
 * the corners' vertex indices and the material. */
static bool build_draws(prt_renderer *r, const prt_scene *s, uint32_t **out_records, prt_error *err)
{
    uint32_t nm = s->material_count ? s->material_count : 1;
    uint32_t *counts = calloc(nm + 1, sizeof *counts);
    uint32_t *records = malloc(sizeof *records * 4 * (size_t)(s->triangle_count ? s->triangle_count : 1));
    r->draws = calloc(nm, sizeof *r->draws);
    if (!counts || !records || !r->draws) {
        free(counts);
        free(records);
        return prt_fail(err, "out of memory");
    }
    for (uint32_t t = 0; t < s->triangle_count; t++) {
        uint32_t m = s->vertex_material ? s->vertex_material[s->indices[3 * t]] : 0;
        counts[(m < nm ? m : 0) + 1]++;
    }
    for (uint32_t m = 0; m < nm; m++)
        counts[m + 1] += counts[m]; /* prefix sums: first triangle of material m */
    uint32_t *next = calloc(nm, sizeof *next);
    if (!next) {
        free(counts);
        free(records);
        return prt_fail(err, "out of memory");
    }
    memcpy(next, counts, sizeof *next * nm);
    for (uint32_t t = 0; t < s->triangle_count; t++) {
        uint32_t m = s->vertex_material ? s->vertex_material[s->indices[3 * t]] : 0;
        m = m < nm ? m : 0;
        uint32_t d = next[m]++;
        memcpy(&records[4 * d], &s->indices[3 * t], 3 * sizeof *records);
        records[4 * d + 3] = m;
    }
    r->draw_count = 0;
    for (uint32_t m = 0; m < nm; m++) {
        uint32_t n = counts[m + 1] - counts[m];
        if (!n)
            continue;
        bool ds = s->material_count ? s->materials[m].double_sided != 0 : false;
        r->draws[r->draw_count++] = (prt_render_draw){3 * counts[m], 3 * n, m, ds};
    }
    free(next);
    free(counts);
    *out_records = records;
    return true;
}

/* Scenes without glossy materials draw indexed (the records of the triangle
 * records): lavapipe's vertex cache then shades each shared vertex once. */
static bool upload_indices(prt_renderer *r, const uint32_t *records, uint32_t triangles, prt_error *err)
{
    if (r->visibility)
        return true;
    uint32_t *idx = malloc(12ull * triangles);
    if (!idx)
        return prt_fail(err, "out of memory");
    for (uint32_t t = 0; t < triangles; t++)
        memcpy(&idx[3 * t], &records[4 * t], 12);
    bool ok = upload_storage(r, &r->indices, idx, 12ull * triangles, "indices", err);
    free(idx);
    return ok;
}

static bool upload_materials(prt_renderer *r, const prt_scene *s, const prt_transfer *t, prt_error *err)
{
    uint32_t nm = s->material_count ? s->material_count : 1;
    prt_gpu_material *gm = calloc(nm, sizeof *gm);
    if (!gm)
        return prt_fail(err, "out of memory");
    for (uint32_t m = 0; m < nm; m++) {
        const prt_material *mat = s->material_count ? &s->materials[m] : NULL;
        double f[PRT_GPU_MAX_ORDER];
        prt_render_phong_factors(r->order, mat ? mat->phong_s : 0, f);
        bool glossy = mat && prt_material_is_glossy(mat);
        for (int c = 0; c < 3; c++) {
            gm[m].rho_d[c] = mat ? mat->rho_d[c] : 1.0f;
            gm[m].k_s[c] = mat ? mat->k_s[c] : 0.0f;
        }
        for (int l = 0; l < r->order; l++)
            gm[m].phong[l] = (float)f[l];
        gm[m].info[0] = (mat && mat->texture >= 0 && (uint32_t)mat->texture < s->texture_count) ? mat->texture : -1;
        gm[m].info[1] = mat ? mat->double_sided : 0;
        gm[m].info[2] = glossy && t->glossy_count > 0;
    }
    r->materials = gm;
    return true;
}

bool prt_renderer_create(prt_renderer *r, prt_gpu *gpu, const prt_file *file,
                         const prt_render_params *params, prt_error *err)
{
    memset(r, 0, sizeof *r);
    r->gpu = gpu;
    if (params)
        r->params = *params;
    if (!r->params.color_format)
        r->params.color_format = VK_FORMAT_R32G32B32A32_SFLOAT;
    if (!r->params.final_layout)
        r->params.final_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    uint64_t max_binding = r->params.max_binding_bytes ? r->params.max_binding_bytes : gpu->max_storage_range;
    if (max_binding > gpu->max_storage_range)
        max_binding = gpu->max_storage_range;
    if (max_binding > gpu->max_allocation) /* each chunk's transfer is one buffer */
        max_binding = gpu->max_allocation;

    const prt_scene *s = &file->scene;
    const prt_transfer *t = prt_file_find(file, r->params.policy);
    if (!t)
        return prt_fail(err, "%s: no %s transfer in this file", file->source[0] ? file->source : "scene",
                        prt_policy_name(r->params.policy));
    if (t->order < 1 || t->order > PRT_GPU_MAX_ORDER)
        return prt_fail(err, "transfer order %d: the renderer supports orders 1 to %d", t->order, PRT_GPU_MAX_ORDER);
    if (t->channels != 1 && t->channels != 3)
        return prt_fail(err, "transfer has %d channels (expected 1 or 3)", t->channels);
    if (t->vertex_count != s->vertex_count)
        return prt_fail(err, "transfer covers %u vertices, the mesh has %u", t->vertex_count, s->vertex_count);
    if (s->vertex_count == 0 || s->triangle_count == 0)
        return prt_fail(err, "the scene has no triangles");
    r->order = t->order;
    r->channels = t->channels;
    r->vertex_count = s->vertex_count;
    r->glossy_count = t->glossy_count;
    r->visibility = t->glossy_count > 0; /* glossy matrices exist only for glossy materials */
    if (r->visibility && s->triangle_count > PRT_VIS_MAX_TRIANGLES)
        return prt_fail(err, "%u triangles: glossy scenes are limited to %u", s->triangle_count,
                        PRT_VIS_MAX_TRIANGLES);
    if (t->glossy_count > PRT_GPU_MAX_GLOSSY)
        return prt_fail(err, "%u glossy vertices: the renderer takes at most %u", t->glossy_count,
                        PRT_GPU_MAX_GLOSSY);
    r->depth_format = VK_FORMAT_D32_SFLOAT;
    if (r->visibility) { /* a stencil too; D32S8 or D24S8, whichever the device has */
        const VkFormat candidates[2] = {VK_FORMAT_D32_SFLOAT_S8_UINT, VK_FORMAT_D24_UNORM_S8_UINT};
        r->depth_format = VK_FORMAT_UNDEFINED;
        for (int k = 1; k >= 0; k--) {
            VkFormatProperties fp;
            vkGetPhysicalDeviceFormatProperties(gpu->physical, candidates[k], &fp);
            if (fp.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT)
                r->depth_format = candidates[k];
        }
        if (r->depth_format == VK_FORMAT_UNDEFINED)
            return prt_fail(err, "%s: no depth-stencil attachment format (D32S8 or D24S8) for glossy shading",
                            gpu->props.deviceName);
    }
    r->material_count = s->material_count;
    /* glossy.frag reads the materials as one storage binding */
    if (sizeof(prt_gpu_material) * (uint64_t)s->material_count > gpu->max_storage_range)
        return prt_fail(err, "%u materials exceed the device's storage binding limit", s->material_count);
    for (int i = 0; i < 3; i++) {
        r->bounds_min[i] = s->bounds_min[i];
        r->bounds_max[i] = s->bounds_max[i];
        r->center[i] = 0.5f * (s->bounds_min[i] + s->bounds_max[i]);
    }
    int nc = r->order * r->order;
    uint64_t align = gpu->props.limits.minStorageBufferOffsetAlignment;
    uint64_t texel_limit = (uint64_t)gpu->props.limits.maxTexelBufferElements * 16;
    if (max_binding > texel_limit)
        max_binding = texel_limit;
    /* The mesh and the relight outputs are one texel view each for the
     * raster pass (the relight works chunk by chunk): their element counts
     * must fit. */
    uint64_t max_texels = gpu->props.limits.maxTexelBufferElements;
    uint64_t gv4 = PRT_GPU_GLOSSY_VEC4(t->order), glossy_texels = (uint64_t)t->glossy_count * gv4;
    if (s->vertex_count > max_texels || s->triangle_count > max_texels || glossy_texels > max_texels)
        return prt_fail(err, "%s: %u vertices, %u triangles (%llu glossy output texels) exceed the device's %llu "
                             "texel-buffer elements",
                        gpu->props.deviceName, s->vertex_count, s->triangle_count,
                        (unsigned long long)glossy_texels, (unsigned long long)max_texels);

    uint32_t *records = NULL;
    for (uint32_t v = 0; t->glossy_slot && v < s->vertex_count; v++)
        if (t->glossy_slot[v] >= (int32_t)t->glossy_count)
            return prt_fail(err, "vertex %u has glossy slot %d of %u", v, t->glossy_slot[v], t->glossy_count);

    /* Float16 files stay float16 here: half the memory and fetches. */
    r->half = file->stored_half != 0;
    uint32_t kt = ((uint32_t)nc + texel_values(r->half) - 1) / texel_values(r->half);
    uint64_t ditem = 16ull * t->channels * kt, gitem = 16ull * t->channels * nc * kt;
    if (!plan_chunks(s->vertex_count, ditem, 16, max_binding, align, &r->diffuse_chunks, &r->diffuse_chunk_count,
                     "diffuse", err) ||
        !plan_chunks(t->glossy_count, gitem, 16 * gv4, max_binding, align, &r->glossy_chunks,
                     &r->glossy_chunk_count, "glossy", err))
        goto fail;
    r->transfer_bytes = ditem * s->vertex_count + gitem * t->glossy_count;
    if (!upload_chunks(gpu, r->diffuse_chunks, r->diffuse_chunk_count, t->diffuse, (uint32_t)t->channels,
                       (uint32_t)nc, r->half, err) ||
        !upload_chunks(gpu, r->glossy_chunks, r->glossy_chunk_count, t->glossy, (uint32_t)(t->channels * nc),
                       (uint32_t)nc, r->half, err))
        goto fail;

    /* Outputs: one vec4 per vertex, GV4 per glossy slot. */
    if (!device_buffer(r, 16ull * s->vertex_count, &r->diffuse_out, "per-vertex diffuse output", err) ||
        !device_buffer(r, 16 * gv4 * (t->glossy_count ? t->glossy_count : 1), &r->glossy_out,
                       "glossy output", err) ||
        !zero_buffer(gpu, &r->glossy_out, err))
        goto fail;
    /* Positions (and normals, read only by glossy.frag, with the glossy
     * slot in w) padded to RGBA32F: texel buffers need no RGB32F support. */
    for (int k = 0; k < 2; k++) {
        const float *src = k ? s->normals : s->positions;
        bool used = k == 0 || r->visibility; /* else one zero texel */
        uint32_t n = used ? s->vertex_count : 1;
        float *p4 = calloc(n, 16);
        if (!p4) {
            prt_fail(err, "out of memory");
            goto fail;
        }
        for (uint32_t v = 0; used && v < n; v++) {
            for (int c = 0; c < 3; c++)
                p4[4 * v + c] = src[3 * v + c];
            if (k)
                p4[4 * v + 3] = t->glossy_slot ? (float)t->glossy_slot[v] : -1.0f;
        }
        bool ok4 = upload_storage(r, k ? &r->normals4 : &r->positions4, p4, 16ull * n, k ? "normals" : "positions",
                                  err);
        free(p4);
        if (!ok4)
            goto fail;
    }
    static const float default_uv[2] = {0, 0}, default_color[4] = {1, 1, 1, 1};
    r->has_uvs = s->uvs != NULL;
    r->has_colors = s->colors != NULL;
    if (!upload_storage(r, &r->uvs, s->uvs ? (const void *)s->uvs : default_uv,
                        s->uvs ? 8ull * s->vertex_count : sizeof default_uv, "uvs", err) ||
        !upload_storage(r, &r->colors, s->colors ? (const void *)s->colors : default_color,
                        s->colors ? 16ull * s->vertex_count : sizeof default_color, "colours", err))
        goto fail;
    uint32_t nm = s->material_count ? s->material_count : 1;
    if (!build_draws(r, s, &records, err) ||
        !upload_storage(r, &r->triangles, records, 16ull * s->triangle_count, "triangles", err) ||
        !upload_indices(r, records, s->triangle_count, err) ||
        !upload_materials(r, s, t, err) ||
        !upload_storage(r, &r->material_buf, r->materials, sizeof *r->materials * nm, "materials", err))
        goto fail;
    if (!prt_gpu_buffer_create(gpu, sizeof(prt_gpu_frame), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, PRT_GPU_DEVICE,
                               &r->frame_ubo, err) ||
        !create_textures(r, s, err) || !create_env_image(r, NULL, err) || !create_layouts(r, err) ||
        !create_compute(r, 0, &r->relight_diffuse, err) ||
        (t->glossy_count && !create_compute(r, 1, &r->relight_glossy, err)) || !create_render_pass(r, err) ||
        !create_graphics(r, PIPE_MESH, VK_CULL_MODE_BACK_BIT, &r->shade_cull, err) ||
        !create_graphics(r, PIPE_MESH, VK_CULL_MODE_NONE, &r->shade_nocull, err) ||
        (r->visibility && !create_graphics(r, PIPE_GLOSSY, VK_CULL_MODE_NONE, &r->glossy, err)) ||
        !create_graphics(r, PIPE_BACKGROUND, VK_CULL_MODE_NONE, &r->background, err) || !create_descriptors(r, err))
        goto fail;
    if (r->params.timestamps) {
        VkQueryPoolCreateInfo qci = {.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO,
                                     .queryType = VK_QUERY_TYPE_TIMESTAMP, .queryCount = TIMESTAMPS};
        if (!VK_CHECK(vkCreateQueryPool(gpu->device, &qci, NULL, &r->queries)))
            goto fail;
    }
    free(records);
    return true;
fail:
    free(records);
    prt_renderer_destroy(r);
    return false;
}

static void destroy_chunks(prt_gpu *gpu, prt_render_chunk *chunks, uint32_t n)
{
    for (uint32_t q = 0; chunks && q < n; q++) {
        if (chunks[q].view)
            vkDestroyBufferView(gpu->device, chunks[q].view, NULL);
        prt_gpu_buffer_destroy(gpu, &chunks[q].transfer);
    }
    free(chunks);
}

void prt_renderer_destroy(prt_renderer *r)
{
    if (!r || !r->gpu || !r->gpu->device)
        return;
    prt_gpu *gpu = r->gpu;
    VkDevice dev = gpu->device;
    vkDeviceWaitIdle(dev);
    prt_gpu_buffer *bufs[] = {&r->frame_ubo, &r->diffuse_out, &r->glossy_out, &r->triangles, &r->indices,
                              &r->positions4, &r->normals4, &r->uvs, &r->colors, &r->material_buf};
    for (int k = 0; k < 7; k++)
        if (r->shade_views[k])
            vkDestroyBufferView(dev, r->shade_views[k], NULL);
    for (size_t i = 0; i < sizeof bufs / sizeof bufs[0]; i++)
        prt_gpu_buffer_destroy(gpu, bufs[i]);
    if (r->textures)
        for (uint32_t i = 0; i < r->texture_count; i++)
            prt_gpu_image_destroy(gpu, &r->textures[i]);
    free(r->textures);
    prt_gpu_image_destroy(gpu, &r->env);
    if (r->tex_sampler)
        vkDestroySampler(dev, r->tex_sampler, NULL);
    if (r->env_sampler)
        vkDestroySampler(dev, r->env_sampler, NULL);
    VkPipeline pipes[] = {r->relight_diffuse, r->relight_glossy, r->shade_cull, r->shade_nocull, r->glossy,
                          r->background};
    for (size_t i = 0; i < sizeof pipes / sizeof pipes[0]; i++)
        if (pipes[i])
            vkDestroyPipeline(dev, pipes[i], NULL);
    if (r->relight_layout)
        vkDestroyPipelineLayout(dev, r->relight_layout, NULL);
    if (r->shade_layout)
        vkDestroyPipelineLayout(dev, r->shade_layout, NULL);
    if (r->relight_dsl)
        vkDestroyDescriptorSetLayout(dev, r->relight_dsl, NULL);
    if (r->shade_dsl)
        vkDestroyDescriptorSetLayout(dev, r->shade_dsl, NULL);
    if (r->target_dsl)
        vkDestroyDescriptorSetLayout(dev, r->target_dsl, NULL);
    if (r->render_pass)
        vkDestroyRenderPass(dev, r->render_pass, NULL);
    if (r->pool)
        vkDestroyDescriptorPool(dev, r->pool, NULL);
    if (r->queries)
        vkDestroyQueryPool(dev, r->queries, NULL);
    destroy_chunks(gpu, r->diffuse_chunks, r->diffuse_chunk_count);
    destroy_chunks(gpu, r->glossy_chunks, r->glossy_chunk_count);
    free(r->materials);
    free(r->draws);
    memset(r, 0, sizeof *r);
}

bool prt_renderer_set_env_map(prt_renderer *r, const prt_image *env, prt_error *err)
{
    if (!VK_CHECK(vkDeviceWaitIdle(r->gpu->device)) || !create_env_image(r, env, err))
        return false;
    write_env_descriptor(r);
    return true;
}

bool prt_render_target_create(prt_renderer *r, VkImage color, VkImageView color_view, uint32_t width,
                              uint32_t height, prt_render_target *t, prt_error *err)
{
    memset(t, 0, sizeof *t);
    t->color = color;
    t->color_view = color_view;
    t->width = width;
    t->height = height;
    t->visibility = r->visibility;
    VkDevice dev = r->gpu->device;
    VkImageAspectFlags zs = VK_IMAGE_ASPECT_DEPTH_BIT | (r->visibility ? VK_IMAGE_ASPECT_STENCIL_BIT : 0);
    bool ok = prt_gpu_image_create(r->gpu, width, height, r->depth_format,
                                   VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, zs, &t->depth, err);
    if (ok && r->visibility) {
        VkDescriptorPoolSize size = {VK_DESCRIPTOR_TYPE_INPUT_ATTACHMENT, 1};
        VkDescriptorPoolCreateInfo pci = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO, .maxSets = 1,
                                          .poolSizeCount = 1, .pPoolSizes = &size};
        VkDescriptorSetAllocateInfo ai = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO,
                                          .descriptorSetCount = 1, .pSetLayouts = &r->target_dsl};
        ok = prt_gpu_image_create(r->gpu, width, height, VK_FORMAT_R32_UINT,
                                  VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_INPUT_ATTACHMENT_BIT,
                                  VK_IMAGE_ASPECT_COLOR_BIT, &t->vis, err) &&
             VK_CHECK(vkCreateDescriptorPool(dev, &pci, NULL, &t->pool));
        ai.descriptorPool = t->pool;
        ok = ok && VK_CHECK(vkAllocateDescriptorSets(dev, &ai, &t->set));
        if (ok) {
            VkDescriptorImageInfo ii = {VK_NULL_HANDLE, t->vis.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
            VkWriteDescriptorSet w = {.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = t->set,
                                      .dstBinding = PRT_TARGET_BIND_VIS, .descriptorCount = 1,
                                      .descriptorType = VK_DESCRIPTOR_TYPE_INPUT_ATTACHMENT, .pImageInfo = &ii};
            vkUpdateDescriptorSets(dev, 1, &w, 0, NULL);
        }
    }
    VkImageView views[3] = {color_view, t->depth.view, t->vis.view};
    VkFramebufferCreateInfo fci = {.sType = VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO,
                                   .renderPass = r->render_pass, .attachmentCount = r->visibility ? 3 : 2,
                                   .pAttachments = views, .width = width, .height = height, .layers = 1};
    if (!ok || !VK_CHECK(vkCreateFramebuffer(dev, &fci, NULL, &t->framebuffer))) {
        prt_render_target_destroy(r, t);
        return false;
    }
    return true;
}

void prt_render_target_destroy(prt_renderer *r, prt_render_target *t)
{
    if (!t || !r || !r->gpu)
        return;
    if (t->framebuffer)
        vkDestroyFramebuffer(r->gpu->device, t->framebuffer, NULL);
    if (t->pool)
        vkDestroyDescriptorPool(r->gpu->device, t->pool, NULL);
    prt_gpu_image_destroy(r->gpu, &t->depth);
    prt_gpu_image_destroy(r->gpu, &t->vis);
    memset(t, 0, sizeof *t);
}

static void mat3_to_mat4(const double r[9], float m[16])
{
    for (int i = 0; i < 16; i++)
        m[i] = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            m[j * 4 + i] = (float)r[3 * i + j];
    m[15] = 1;
}

static void transpose3(const double a[9], double out[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out[3 * i + j] = a[3 * j + i];
}

static void mul3(const double a[9], const double b[9], double out[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            out[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
}

bool prt_renderer_object_light(const prt_renderer *r, const prt_render_view *view, double *out, prt_error *err)
{
    if (!view->env_coeffs && !r->have_light)
        return prt_fail(err, "no environment coefficients given");
    /* In object space the light is the world light rotated by R_obj^-1:
     * L_obj(w) = L(R_env^-1 R_obj w), so Q = R_obj^T R_env. */
    double rt[9], q[9];
    transpose3(view->object_rotation, rt);
    mul3(rt, view->env_rotation, q);
    return prt_render_rotate_light(r->order, q, view->env_coeffs ? view->env_coeffs : r->light, out, err);
}

static void fill_frame(prt_renderer *r, const prt_render_view *view, const double *light, prt_gpu_frame *f)
{
    memset(f, 0, sizeof *f);
    const prt_camera *cam = &view->camera;
    prt_camera_view_matrix(cam, f->view);
    double c[3] = {r->center[0], r->center[1], r->center[2]}, rad = 0, dist = 0;
    for (int i = 0; i < 3; i++) {
        double h = 0.5 * ((double)r->bounds_max[i] - r->bounds_min[i]);
        rad += h * h;
        dist += (cam->pos[i] - c[i]) * (cam->pos[i] - c[i]);
    }
    rad = sqrt(rad) * 1.01 + 1e-6;
    dist = sqrt(dist);
    double zfar = dist + rad, znear = dist - rad;
    if (znear < zfar * 1e-4)
        znear = zfar * 1e-4;
    prt_camera_proj_matrix(cam, znear, zfar, f->proj);
    /* model: p' = R (p - c) + c */
    const double *ro = view->object_rotation;
    mat3_to_mat4(ro, f->model);
    double rc[3];
    for (int i = 0; i < 3; i++)
        rc[i] = ro[3 * i] * c[0] + ro[3 * i + 1] * c[1] + ro[3 * i + 2] * c[2];
    for (int i = 0; i < 3; i++)
        f->model[12 + i] = (float)(c[i] - rc[i]);
    double d[3] = {cam->pos[0] - c[0], cam->pos[1] - c[1], cam->pos[2] - c[2]};
    for (int i = 0; i < 3; i++) /* R^T (pos - c) + c */
        f->cam_pos_obj[i] = (float)(ro[i] * d[0] + ro[3 + i] * d[1] + ro[6 + i] * d[2] + c[i]);
    double aspect = (double)cam->width / cam->height;
    for (int i = 0; i < 3; i++) {
        f->cam_u[i] = (float)cam->u[i];
        f->cam_v[i] = (float)cam->v[i];
        f->cam_w[i] = (float)cam->w[i];
    }
    f->cam_u[3] = (float)(cam->tan_half_fov * aspect);
    f->cam_v[3] = (float)cam->tan_half_fov;
    double rinv[9];
    transpose3(view->env_rotation, rinv);
    mat3_to_mat4(rinv, f->env_inv);
    f->viewport[0] = (float)cam->width;
    f->viewport[1] = (float)cam->height;
    for (int k = 0; k < r->order * r->order; k++)
        for (int ch = 0; ch < 3; ch++)
            f->light[ch * PRT_GPU_MAX_COEFFS + k] = (float)light[3 * k + ch];
    f->weights[0] = view->weighted ? view->diffuse_weight : 1.0f;
    f->weights[1] = view->weighted ? view->glossy_weight : 1.0f;
}

static void dispatch_chunks(prt_renderer *r, VkCommandBuffer cmd, VkPipeline pipe, const prt_render_chunk *chunks,
                            uint32_t n)
{
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipe);
    for (uint32_t q = 0; q < n; q++) {
        prt_gpu_relight_push pc = {chunks[q].count};
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, r->relight_layout, 0, 1, &chunks[q].set, 0, NULL);
        vkCmdPushConstants(cmd, r->relight_layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof pc, &pc);
        vkCmdDispatch(cmd, (chunks[q].count + PRT_RELIGHT_WG - 1) / PRT_RELIGHT_WG, 1, 1);
    }
}

static void memory_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags src_access,
                           VkPipelineStageFlags dst, VkAccessFlags dst_access)
{
    VkMemoryBarrier b = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER, .srcAccessMask = src_access,
                         .dstAccessMask = dst_access};
    vkCmdPipelineBarrier(cmd, src, dst, 0, 1, &b, 0, NULL, 0, NULL);
}

bool prt_renderer_record(prt_renderer *r, VkCommandBuffer cmd, const prt_render_target *t,
                         const prt_render_view *view, prt_error *err)
{
    if ((uint32_t)view->camera.width != t->width || (uint32_t)view->camera.height != t->height)
        return prt_fail(err, "camera is %dx%d but the target is %ux%u", view->camera.width, view->camera.height,
                        t->width, t->height);
    if (t->visibility != r->visibility)
        return prt_fail(err, "internal: the render target was made for a renderer %s glossy materials",
                        t->visibility ? "with" : "without");
    if (view->env_coeffs) {
        memcpy(r->light, view->env_coeffs, sizeof(double) * 3 * (size_t)(r->order * r->order));
        r->have_light = true;
    }
    double light[3 * PRT_GPU_MAX_COEFFS];
    if (!prt_renderer_object_light(r, view, light, err))
        return false;
    prt_gpu_frame frame;
    fill_frame(r, view, light, &frame);

    const VkPipelineStageFlags shaders = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT |
                                         VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
    /* The previous frame's shaders and vertex fetch read the uniform and
     * output buffers this frame rewrites (write-after-read: execution only). */
    memory_barrier(cmd, shaders, 0,
                   VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0);
    vkCmdUpdateBuffer(cmd, r->frame_ubo.buffer, 0, sizeof frame, &frame);
    memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, shaders,
                   VK_ACCESS_UNIFORM_READ_BIT);
    unsigned passes = view->passes ? view->passes : PRT_RENDER_RELIGHT | PRT_RENDER_RASTER;
    if (r->queries) {
        vkCmdResetQueryPool(cmd, r->queries, 0, TIMESTAMPS);
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, r->queries, 0);
    }
    if (passes & PRT_RENDER_RELIGHT) {
        dispatch_chunks(r, cmd, r->relight_diffuse, r->diffuse_chunks, r->diffuse_chunk_count);
        if (r->glossy_count)
            dispatch_chunks(r, cmd, r->relight_glossy, r->glossy_chunks, r->glossy_chunk_count);
    }
    if (r->queries)
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, r->queries, 1);
    /* Diffuse exit: texel fetches in shade.vert; glossy c: in glossy.frag. */
    memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                   VK_PIPELINE_STAGE_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                   VK_ACCESS_SHADER_READ_BIT);
    if (!(passes & PRT_RENDER_RASTER)) {
        if (r->queries)
            vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, r->queries, 2);
        return true;
    }

    VkClearValue clears[3] = {{.color = {{0, 0, 0, 0}}}, {.depthStencil = {1.0f, 0}}, {.color = {.uint32 = {0}}}};
    VkRenderPassBeginInfo rbi = {.sType = VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO, .renderPass = r->render_pass,
                                 .framebuffer = t->framebuffer, .renderArea = {{0, 0}, {t->width, t->height}},
                                 .clearValueCount = r->visibility ? 3 : 2, .pClearValues = clears};
    vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
    VkViewport vp = {0, 0, (float)t->width, (float)t->height, 0, 1};
    VkRect2D sc = {{0, 0}, {t->width, t->height}};
    vkCmdSetViewport(cmd, 0, 1, &vp);
    vkCmdSetScissor(cmd, 0, 1, &sc);
    VkDescriptorSet sets[2] = {r->shade_set, t->set};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r->shade_layout, 0, r->visibility ? 2 : 1, sets,
                            0, NULL);
    VkPipeline bound = VK_NULL_HANDLE;
    if (!r->visibility) { /* else after the mesh, where the stencil says uncovered */
        vkCmdBindIndexBuffer(cmd, r->indices.buffer, 0, VK_INDEX_TYPE_UINT32);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r->background);
        vkCmdDraw(cmd, 3, 1, 0, 0);
        bound = r->background;
    }
    for (uint32_t d = 0; d < r->draw_count; d++) {
        const prt_render_draw *dr = &r->draws[d];
        VkPipeline p = dr->double_sided ? r->shade_nocull : r->shade_cull;
        if (p != bound)
            vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p);
        bound = p;
        prt_gpu_shade_push pc = {.material = r->materials[dr->material]};
        vkCmdPushConstants(cmd, r->shade_layout, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof pc, &pc);
        if (r->visibility)
            vkCmdSetStencilReference(cmd, VK_STENCIL_FACE_FRONT_AND_BACK,
                                     pc.material.info[2] ? PRT_STENCIL_GLOSSY : PRT_STENCIL_OTHER);
        if (r->visibility)
            vkCmdDraw(cmd, dr->vertex_count, 1, dr->first_vertex, 0);
        else
            vkCmdDrawIndexed(cmd, dr->vertex_count, 1, dr->first_vertex, 0, 0);
    }
    if (r->visibility) {
        vkCmdNextSubpass(cmd, VK_SUBPASS_CONTENTS_INLINE);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r->glossy);
        vkCmdDraw(cmd, 3, 1, 0, 0);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r->background);
        vkCmdDraw(cmd, 3, 1, 0, 0);
    }
    vkCmdEndRenderPass(cmd);
    if (r->queries)
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, r->queries, 2);
    return true;
}

bool prt_renderer_timings(prt_renderer *r, double *compute_ms, double *raster_ms, prt_error *err)
{
    if (!r->queries)
        return prt_fail(err, "renderer was created without timestamps");
    uint64_t ts[TIMESTAMPS];
    if (!VK_CHECK(vkGetQueryPoolResults(r->gpu->device, r->queries, 0, TIMESTAMPS, sizeof ts, ts, sizeof ts[0],
                                        VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT)))
        return false;
    double period_ms = r->gpu->props.limits.timestampPeriod * 1e-6;
    *compute_ms = (double)(ts[1] - ts[0]) * period_ms;
    *raster_ms = (double)(ts[2] - ts[1]) * period_ms;
    return true;
}

bool prt_renderer_read_relight(prt_renderer *r, float *diffuse, float *glossy, prt_error *err)
{
    int nc = r->order * r->order;
    if (diffuse && !prt_gpu_buffer_download(r->gpu, &r->diffuse_out, 0, diffuse, 16ull * r->vertex_count, err))
        return false;
    if (!glossy || !r->glossy_count)
        return true;
    size_t stride = 4 * (size_t)PRT_GPU_GLOSSY_VEC4(r->order);
    float *all = malloc(sizeof(float) * stride * r->glossy_count);
    if (!all)
        return prt_fail(err, "out of memory");
    bool ok = prt_gpu_buffer_download(r->gpu, &r->glossy_out, 0, all, sizeof(float) * stride * r->glossy_count, err);
    for (uint32_t g = 0; ok && g < r->glossy_count; g++)
        memcpy(glossy + (size_t)g * 3 * nc, all + g * stride, sizeof(float) * 3 * (size_t)nc);
    free(all);
    return ok;
}

bool prt_offscreen_create(prt_renderer *r, uint32_t width, uint32_t height, prt_offscreen *o, prt_error *err)
{
    memset(o, 0, sizeof *o);
    if (r->params.color_format != VK_FORMAT_R32G32B32A32_SFLOAT ||
        r->params.final_layout != VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL)
        return prt_fail(err, "internal: offscreen rendering needs the default colour format and layout");
    if (!prt_gpu_image_create(r->gpu, width, height, VK_FORMAT_R32G32B32A32_SFLOAT,
                              VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT,
                              VK_IMAGE_ASPECT_COLOR_BIT, &o->color, err) ||
        !prt_render_target_create(r, o->color.image, o->color.view, width, height, &o->target, err) ||
        !prt_gpu_buffer_create(r->gpu, 16ull * width * height, 0, PRT_GPU_HOST_READ, &o->readback, err)) {
        prt_offscreen_destroy(r, o);
        return false;
    }
    return true;
}

void prt_offscreen_destroy(prt_renderer *r, prt_offscreen *o)
{
    if (!o || !r || !r->gpu)
        return;
    prt_render_target_destroy(r, &o->target);
    prt_gpu_image_destroy(r->gpu, &o->color);
    prt_gpu_buffer_destroy(r->gpu, &o->readback);
}

bool prt_offscreen_render(prt_renderer *r, prt_offscreen *o, const prt_render_view *view, prt_image *img,
                          prt_error *err)
{
    VkCommandBuffer cmd;
    if (!prt_gpu_cmd_begin(r->gpu, &cmd, err))
        return false;
    if (!prt_renderer_record(r, cmd, &o->target, view, err)) {
        vkEndCommandBuffer(cmd);
        vkFreeCommandBuffers(r->gpu->device, r->gpu->pool, 1, &cmd);
        return false;
    }
    VkBufferImageCopy region = {.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
                                .imageExtent = {o->target.width, o->target.height, 1}};
    vkCmdCopyImageToBuffer(cmd, o->color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, o->readback.buffer, 1, &region);
    memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, VK_PIPELINE_STAGE_HOST_BIT,
                   VK_ACCESS_HOST_READ_BIT);
    if (!prt_gpu_cmd_submit_wait(r->gpu, cmd, err))
        return false;
    if (!prt_image_create(img, (int)o->target.width, (int)o->target.height, 4, err))
        return false;
    VkMappedMemoryRange range = {.sType = VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE, .memory = o->readback.memory,
                                 .size = VK_WHOLE_SIZE};
    vkInvalidateMappedMemoryRanges(r->gpu->device, 1, &range);
    memcpy(img->pixels, o->readback.mapped, 16ull * o->target.width * o->target.height);
    return true;
}

void prt_render_view_default(const prt_renderer *r, int width, int height, prt_render_view *view)
{
    memset(view, 0, sizeof *view);
    view->camera.width = width;
    view->camera.height = height;
    prt_camera_frame_bounds(&view->camera, r->bounds_min, r->bounds_max);
    for (int i = 0; i < 9; i++)
        view->env_rotation[i] = view->object_rotation[i] = (i % 4 == 0) ? 1.0 : 0.0;
}
