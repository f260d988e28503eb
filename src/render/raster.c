/* The raster passes: the depth(-stencil) format, the render pass (one
 * subpass, or in scenes with glossy materials a second one for the glossy
 * term and the background), the shade and target descriptor-set layouts
 * and the pipeline layout they make, the four graphics pipelines
 * (background, mesh culled and not, glossy), the shade set with its texel
 * views, and the commands that draw a frame into a target. The relight
 * (relight.c) runs before and only hands over its output buffers. */
#include "render/renderer_internal.h"

#include <stdlib.h>

#include "background.frag.h"
#include "background.vert.h"
#include "glossy.frag.h"
#include "shade.frag.h"
#include "shade.frag_vis.h"
#include "shade.vert.h"
#include "shade.vert_vis.h"

bool prt_render_raster_depth_format(prt_renderer *r, prt_error *err)
{
    prt_render_raster *ra = &r->state->raster;
    ra->depth_format = VK_FORMAT_D32_SFLOAT;
    if (r->visibility) { /* a stencil too; D32S8 or D24S8, whichever the device has */
        const VkFormat candidates[2] = {VK_FORMAT_D32_SFLOAT_S8_UINT, VK_FORMAT_D24_UNORM_S8_UINT};
        ra->depth_format = VK_FORMAT_UNDEFINED;
        for (int k = 1; k >= 0; k--) {
            VkFormatProperties fp;
            vkGetPhysicalDeviceFormatProperties(r->gpu->physical, candidates[k], &fp);
            if (fp.optimalTilingFeatures & VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT)
                ra->depth_format = candidates[k];
        }
        if (ra->depth_format == VK_FORMAT_UNDEFINED)
            return prt_fail(err, "%s: no depth-stencil attachment format (D32S8 or D24S8) for glossy shading",
                            r->gpu->props.deviceName);
    }
    return true;
}

static bool create_layouts(prt_renderer *r, prt_error *err)
{
    VkDevice dev = r->gpu->device;
    prt_render_raster *ra = &r->state->raster;
    const VkShaderStageFlags vf = VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT;
    VkDescriptorSetLayoutBinding sb[PRT_SHADE_BINDINGS];
    for (uint32_t b = 0; b < PRT_SHADE_BINDINGS; b++)
        sb[b] = (VkDescriptorSetLayoutBinding){b, VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, 1, vf, NULL};
    sb[PRT_SHADE_BIND_FRAME].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
    sb[PRT_SHADE_BIND_TEXTURES].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    sb[PRT_SHADE_BIND_TEXTURES].descriptorCount = r->texture_count;
    sb[PRT_SHADE_BIND_ENV].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
    sb[PRT_SHADE_BIND_MATERIALS].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    VkDescriptorSetLayoutCreateInfo lci = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
                                           .bindingCount = PRT_SHADE_BINDINGS, .pBindings = sb};
    if (!VK_CHECK(vkCreateDescriptorSetLayout(dev, &lci, NULL, &ra->shade_set_layout)))
        return false;
    VkDescriptorSetLayoutBinding tb = {PRT_TARGET_BIND_VIS, VK_DESCRIPTOR_TYPE_INPUT_ATTACHMENT, 1,
                                       VK_SHADER_STAGE_FRAGMENT_BIT, NULL};
    lci.bindingCount = 1;
    lci.pBindings = &tb;
    if (r->visibility && !VK_CHECK(vkCreateDescriptorSetLayout(dev, &lci, NULL, &ra->target_set_layout)))
        return false;

    VkPushConstantRange spc = {VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(prt_gpu_shade_push)};
    VkDescriptorSetLayout sets[2] = {ra->shade_set_layout, ra->target_set_layout};
    VkPipelineLayoutCreateInfo plci = {.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO,
                                       .setLayoutCount = r->visibility ? 2 : 1, .pSetLayouts = sets,
                                       .pushConstantRangeCount = 1, .pPushConstantRanges = &spc};
    return VK_CHECK(vkCreatePipelineLayout(dev, &plci, NULL, &ra->layout));
}

VkSpecializationInfo prt_render_spec_info(uint32_t n, VkSpecializationMapEntry *entries, const int32_t *values)
{
    for (uint32_t id = 0; id < n; id++)
        entries[id] = (VkSpecializationMapEntry){id, id * (uint32_t)sizeof(int32_t), sizeof(int32_t)};
    return (VkSpecializationInfo){n, entries, n * sizeof(int32_t), values};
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
        {0, r->state->raster.depth_format, VK_SAMPLE_COUNT_1_BIT, VK_ATTACHMENT_LOAD_OP_CLEAR,
         VK_ATTACHMENT_STORE_OP_DONT_CARE,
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
    return VK_CHECK(vkCreateRenderPass(r->gpu->device, &rci, NULL, &r->state->raster.pass));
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
                                                [PRT_SPEC_SHADE_HAS_UVS] = r->state->mesh.has_uvs,
                                                [PRT_SPEC_SHADE_HAS_COLORS] = r->state->mesh.has_colors,
                                                [PRT_SPEC_SHADE_BACK_GLOSSY] = (int32_t)r->back_glossy_offset};
        VkSpecializationMapEntry entries[PRT_SPEC_SHADE_COUNT];
        VkSpecializationInfo spec = prt_render_spec_info(PRT_SPEC_SHADE_COUNT, entries, values);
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
                                  .stencil_ref_dynamic = vis && kind == PIPE_MESH,
                                  .layout = r->state->raster.layout, .render_pass = r->state->raster.pass,
                                  .subpass = subpass1 ? 1 : 0, .blend = blend,
                                  .blend_count = (vis && !subpass1) ? 2 : 1};
        ok = prt_gpu_raster_pipeline_create(r->gpu, &rd, out, err);
    }
    if (vs)
        vkDestroyShaderModule(r->gpu->device, vs, NULL);
    if (fs)
        vkDestroyShaderModule(r->gpu->device, fs, NULL);
    return ok;
}

bool prt_render_raster_pipelines(prt_renderer *r, prt_error *err)
{
    prt_render_raster *ra = &r->state->raster;
    return create_layouts(r, err) && create_render_pass(r, err) &&
           create_graphics(r, PIPE_MESH, VK_CULL_MODE_BACK_BIT, &ra->shade_cull, err) &&
           create_graphics(r, PIPE_MESH, VK_CULL_MODE_NONE, &ra->shade_nocull, err) &&
           (!r->visibility || create_graphics(r, PIPE_GLOSSY, VK_CULL_MODE_NONE, &ra->glossy, err)) &&
           create_graphics(r, PIPE_BACKGROUND, VK_CULL_MODE_NONE, &ra->background, err);
}

void prt_render_write_buffer(VkWriteDescriptorSet *w, VkDescriptorBufferInfo *bi, VkDescriptorSet set,
                             uint32_t binding, VkDescriptorType type, VkBuffer buf, VkDeviceSize offset,
                             VkDeviceSize range)
{
    *bi = (VkDescriptorBufferInfo){buf, offset, range};
    *w = (VkWriteDescriptorSet){.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = set,
                                .dstBinding = binding, .descriptorCount = 1, .descriptorType = type,
                                .pBufferInfo = bi};
}

void prt_render_raster_write_env(prt_renderer *r)
{
    const prt_render_mesh *m = &r->state->mesh;
    VkDescriptorImageInfo ii = {m->env_sampler, m->env.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkWriteDescriptorSet w = {.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = r->state->raster.set,
                              .dstBinding = PRT_SHADE_BIND_ENV, .descriptorCount = 1,
                              .descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, .pImageInfo = &ii};
    vkUpdateDescriptorSets(r->gpu->device, 1, &w, 0, NULL);
}

bool prt_render_raster_set(prt_renderer *r, prt_error *err)
{
    VkDevice dev = r->gpu->device;
    prt_render_state *st = r->state;
    prt_render_mesh *m = &st->mesh;
    prt_render_raster *ra = &st->raster;
    VkDescriptorSetAllocateInfo ai = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO,
                                      .descriptorPool = st->pool, .descriptorSetCount = 1,
                                      .pSetLayouts = &ra->shade_set_layout};
    if (!VK_CHECK(vkAllocateDescriptorSets(dev, &ai, &ra->set)))
        return false;
    /* Texel views, in the order of prt_render_raster's views. */
    const struct {
        prt_gpu_buffer *buf;
        VkFormat format;
        uint32_t binding;
    } tv[7] = {{&m->triangles, VK_FORMAT_R32G32B32A32_UINT, PRT_SHADE_BIND_TRIANGLES},
               {&m->positions4, VK_FORMAT_R32G32B32A32_SFLOAT, PRT_SHADE_BIND_POSITIONS},
               {&m->normals4, VK_FORMAT_R32G32B32A32_SFLOAT, PRT_SHADE_BIND_NORMALS},
               {&m->uvs, VK_FORMAT_R32G32_SFLOAT, PRT_SHADE_BIND_UVS},
               {&m->colors, VK_FORMAT_R32G32B32A32_SFLOAT, PRT_SHADE_BIND_COLORS},
               {&st->relight.diffuse_out, VK_FORMAT_R32G32B32A32_SFLOAT, PRT_SHADE_BIND_DIFFUSE},
               {&st->relight.glossy_out, VK_FORMAT_R32G32B32A32_SFLOAT, PRT_SHADE_BIND_GLOSSY}};
    VkWriteDescriptorSet w[10];
    VkDescriptorBufferInfo bi[2];
    for (int k = 0; k < 7; k++) {
        VkBufferViewCreateInfo vci = {.sType = VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO,
                                      .buffer = tv[k].buf->buffer, .format = tv[k].format, .range = VK_WHOLE_SIZE};
        if (!VK_CHECK(vkCreateBufferView(dev, &vci, NULL, &ra->views[k])))
            return false;
        w[3 + k] = (VkWriteDescriptorSet){.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = ra->set,
                                          .dstBinding = tv[k].binding, .descriptorCount = 1,
                                          .descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER,
                                          .pTexelBufferView = &ra->views[k]};
    }
    prt_render_write_buffer(&w[0], &bi[0], ra->set, PRT_SHADE_BIND_FRAME, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER,
                            st->frame_ubo.buffer, 0, VK_WHOLE_SIZE);
    prt_render_write_buffer(&w[1], &bi[1], ra->set, PRT_SHADE_BIND_MATERIALS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER,
                            m->material_buf.buffer, 0, VK_WHOLE_SIZE);
    VkDescriptorImageInfo *ii = calloc(r->texture_count, sizeof *ii);
    if (!ii)
        return prt_fail(err, "out of memory");
    for (uint32_t t = 0; t < r->texture_count; t++)
        ii[t] = (VkDescriptorImageInfo){m->tex_sampler, m->textures[t].view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    w[2] = (VkWriteDescriptorSet){.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = ra->set,
                                  .dstBinding = PRT_SHADE_BIND_TEXTURES, .descriptorCount = r->texture_count,
                                  .descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, .pImageInfo = ii};
    vkUpdateDescriptorSets(dev, 10, w, 0, NULL);
    free(ii);
    prt_render_raster_write_env(r);
    return true;
}

void prt_render_raster_record(prt_renderer *r, VkCommandBuffer cmd, const prt_render_target *t)
{
    const prt_render_raster *ra = &r->state->raster;
    const prt_render_mesh *m = &r->state->mesh;
    VkClearValue clears[3] = {{.color = {{0, 0, 0, 0}}}, {.depthStencil = {1.0f, 0}}, {.color = {.uint32 = {0}}}};
    VkRenderPassBeginInfo rbi = {.sType = VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO, .renderPass = ra->pass,
                                 .framebuffer = t->framebuffer, .renderArea = {{0, 0}, {t->width, t->height}},
                                 .clearValueCount = r->visibility ? 3 : 2, .pClearValues = clears};
    vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
    VkViewport vp = {0, 0, (float)t->width, (float)t->height, 0, 1};
    VkRect2D sc = {{0, 0}, {t->width, t->height}};
    vkCmdSetViewport(cmd, 0, 1, &vp);
    vkCmdSetScissor(cmd, 0, 1, &sc);
    VkDescriptorSet sets[2] = {ra->set, t->set};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, ra->layout, 0, r->visibility ? 2 : 1, sets, 0,
                            NULL);
    VkPipeline bound = VK_NULL_HANDLE;
    if (!r->visibility) { /* else after the mesh, where the stencil says uncovered */
        vkCmdBindIndexBuffer(cmd, m->indices.buffer, 0, VK_INDEX_TYPE_UINT32);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, ra->background);
        vkCmdDraw(cmd, 3, 1, 0, 0);
        bound = ra->background;
    }
    for (uint32_t d = 0; d < m->draw_count; d++) {
        const prt_render_draw *dr = &m->draws[d];
        VkPipeline p = dr->double_sided ? ra->shade_nocull : ra->shade_cull;
        if (p != bound)
            vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p);
        bound = p;
        prt_gpu_shade_push pc = {.material = m->materials[dr->material]};
        vkCmdPushConstants(cmd, ra->layout, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof pc, &pc);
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
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, ra->glossy);
        vkCmdDraw(cmd, 3, 1, 0, 0);
        vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, ra->background);
        vkCmdDraw(cmd, 3, 1, 0, 0);
    }
    vkCmdEndRenderPass(cmd);
}

void prt_render_raster_destroy(prt_renderer *r)
{
    VkDevice dev = r->gpu->device;
    prt_render_raster *ra = &r->state->raster;
    for (int k = 0; k < 7; k++)
        if (ra->views[k])
            vkDestroyBufferView(dev, ra->views[k], NULL);
    VkPipeline pipes[] = {ra->shade_cull, ra->shade_nocull, ra->glossy, ra->background};
    for (size_t i = 0; i < sizeof pipes / sizeof pipes[0]; i++)
        if (pipes[i])
            vkDestroyPipeline(dev, pipes[i], NULL);
    if (ra->layout)
        vkDestroyPipelineLayout(dev, ra->layout, NULL);
    if (ra->shade_set_layout)
        vkDestroyDescriptorSetLayout(dev, ra->shade_set_layout, NULL);
    if (ra->target_set_layout)
        vkDestroyDescriptorSetLayout(dev, ra->target_set_layout, NULL);
    if (ra->pass)
        vkDestroyRenderPass(dev, ra->pass, NULL);
}
