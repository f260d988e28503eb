/* Where a frame is drawn: render targets (a caller's colour image with the
 * depth buffer, visibility attachment and set 1 the render pass needs,
 * in one framebuffer), and the offscreen path of `prt render` and the tests
 * (an RGBA32F image of its own, one frame recorded, submitted, waited for
 * and copied back to the host). Apart from the renderer's own objects: a
 * target serves every renderer of the device with the same visibility. */
#include "render/renderer_internal.h"

#include <string.h>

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
    const prt_render_raster *ra = &r->state->raster;
    VkImageAspectFlags zs = VK_IMAGE_ASPECT_DEPTH_BIT | (r->visibility ? VK_IMAGE_ASPECT_STENCIL_BIT : 0);
    bool ok = prt_gpu_image_create(r->gpu, width, height, ra->depth_format,
                                   VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, zs, &t->depth, err);
    if (ok && r->visibility) {
        VkDescriptorPoolSize size = {VK_DESCRIPTOR_TYPE_INPUT_ATTACHMENT, 1};
        VkDescriptorPoolCreateInfo pci = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO, .maxSets = 1,
                                          .poolSizeCount = 1, .pPoolSizes = &size};
        VkDescriptorSetAllocateInfo ai = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO,
                                          .descriptorSetCount = 1, .pSetLayouts = &ra->target_set_layout};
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
                                   .renderPass = ra->pass, .attachmentCount = r->visibility ? 3 : 2,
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
    prt_render_memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT,
                              VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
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
