/* The panel's images on the GPU (preview.h). */
#include "view/preview.h"

#include <string.h>

#include "view/view_preview.frag.h"
#include "view/view_preview.vert.h"
#include "view_preview.h"

static bool create_set(prt_preview *p, prt_error *err)
{
    /* Linear filtering where float32 textures allow it (the previews are
     * drawn at about their size; nearest is fine otherwise). */
    VkFormatProperties fp;
    vkGetPhysicalDeviceFormatProperties(p->gpu->physical, VK_FORMAT_R32G32B32A32_SFLOAT, &fp);
    VkFilter filter = (fp.optimalTilingFeatures & VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT)
                          ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
    if (!prt_textured_set_create(p->gpu, filter, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT,
                                 sizeof(prt_view_preview_push), &p->set, err))
        return false;
    prt_textured_set_bind(p->gpu, &p->set, p->atlas.view);
    return true;
}

bool prt_preview_create(prt_preview *p, prt_gpu *gpu, uint32_t width, uint32_t height, int slots,
                        prt_error *err)
{
    memset(p, 0, sizeof *p);
    p->gpu = gpu;
    p->width = width;
    p->height = height;
    p->slots = slots < PRT_PREVIEW_MAX_SLOTS ? slots : PRT_PREVIEW_MAX_SLOTS;
    bool ok = prt_gpu_image_create(gpu, width, height, VK_FORMAT_R32G32B32A32_SFLOAT,
                                   VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                   VK_IMAGE_ASPECT_COLOR_BIT, &p->atlas, err);
    for (int i = 0; ok && i < p->slots; i++)
        ok = prt_gpu_buffer_create(gpu, 16ull * width * height, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, PRT_GPU_HOST_READ,
                                   &p->staging[i], err);
    ok = ok && create_set(p, err);
    if (!ok)
        prt_preview_destroy(p);
    return ok;
}

static void destroy_pipeline(prt_preview *p)
{
    if (p->pipe)
        vkDestroyPipeline(p->gpu->device, p->pipe, NULL);
    p->pipe = VK_NULL_HANDLE;
    p->format = VK_FORMAT_UNDEFINED;
}

bool prt_preview_attach(prt_preview *p, VkRenderPass pass, VkFormat format, bool hw_srgb, prt_error *err)
{
    if (p->pipe && p->format == format)
        return true;
    destroy_pipeline(p);
    bool ok = prt_textured_pipeline_create(p->gpu, prt_spv_view_preview_vert, sizeof prt_spv_view_preview_vert,
                                           prt_spv_view_preview_frag, sizeof prt_spv_view_preview_frag, &p->set,
                                           pass, hw_srgb, &p->pipe, err);
    p->format = ok ? format : VK_FORMAT_UNDEFINED;
    return ok;
}

void prt_preview_upload(prt_preview *p, VkCommandBuffer cmd, int slot, const float *pixels)
{
    prt_gpu_buffer *s = &p->staging[slot % p->slots];
    memcpy(s->mapped, pixels, 16ull * p->width * p->height);
    VkMappedMemoryRange range = {.sType = VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE, .memory = s->memory,
                                 .size = VK_WHOLE_SIZE};
    vkFlushMappedMemoryRanges(p->gpu->device, 1, &range);
    /* Earlier frames may still sample the atlas: their fragment shaders
     * come before this copy (write after read). */
    VkImageMemoryBarrier to_dst = {.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER,
                                   .srcAccessMask = 0, .dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
                                   .oldLayout = p->uploaded ? VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL
                                                            : VK_IMAGE_LAYOUT_UNDEFINED,
                                   .newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                   .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                                   .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED, .image = p->atlas.image,
                                   .subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, NULL, 0,
                         NULL, 1, &to_dst);
    VkBufferImageCopy region = {.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
                                .imageExtent = {p->width, p->height, 1}};
    vkCmdCopyBufferToImage(cmd, s->buffer, p->atlas.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
    VkImageMemoryBarrier to_read = to_dst;
    to_read.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    to_read.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
    to_read.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
    to_read.newLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, 0, 0, NULL, 0,
                         NULL, 1, &to_read);
    p->uploaded = true;
}

void prt_preview_frame(prt_preview *p, VkExtent2D extent, float exposure)
{
    p->extent = extent;
    p->exposure = exposure;
}

void prt_preview_draw(void *user, VkCommandBuffer cmd, const prt_ui_image_draw *d)
{
    prt_preview *p = user;
    if (!p->pipe || !p->uploaded || !p->extent.width || !p->extent.height)
        return;
    float w = (float)p->extent.width, h = (float)p->extent.height;
    /* Scissor: the panel's clip, within the framebuffer. */
    float x0 = d->clip[0] > 0 ? d->clip[0] : 0, y0 = d->clip[1] > 0 ? d->clip[1] : 0;
    float x1 = d->clip[2] < w ? d->clip[2] : w, y1 = d->clip[3] < h ? d->clip[3] : h;
    if (x1 <= x0 || y1 <= y0)
        return;
    VkRect2D sc = {{(int32_t)x0, (int32_t)y0}, {(uint32_t)(x1 - x0 + 0.5f), (uint32_t)(y1 - y0 + 0.5f)}};
    VkViewport vp = {0, 0, w, h, 0, 1};
    prt_view_preview_push push = {
        .rect = {d->x0 / w * 2 - 1, d->y0 / h * 2 - 1, d->x1 / w * 2 - 1, d->y1 / h * 2 - 1},
        .uv = {d->u0, d->v0, d->u1, d->v1},
        .scale = {p->exposure, 0, 0, 0},
    };
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p->pipe);
    vkCmdSetViewport(cmd, 0, 1, &vp);
    vkCmdSetScissor(cmd, 0, 1, &sc);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p->set.layout, 0, 1, &p->set.set, 0, NULL);
    vkCmdPushConstants(cmd, p->set.layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof push,
                       &push);
    vkCmdDraw(cmd, 6, 1, 0, 0);
}

void prt_preview_destroy(prt_preview *p)
{
    if (!p || !p->gpu || !p->gpu->device)
        return;
    destroy_pipeline(p);
    prt_textured_set_destroy(p->gpu, &p->set);
    for (int i = 0; i < PRT_PREVIEW_MAX_SLOTS; i++)
        prt_gpu_buffer_destroy(p->gpu, &p->staging[i]);
    prt_gpu_image_destroy(p->gpu, &p->atlas);
    memset(p, 0, sizeof *p);
}
