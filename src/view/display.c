/* The display pass (display.h). */
#include "view/display.h"

#include <string.h>

#include "view/view_display.frag.h"
#include "view/view_display.vert.h"

void prt_display_destroy_framebuffers(prt_display *d)
{
    for (int i = 0; i < PRT_WINDOW_MAX_IMAGES; i++)
        if (d->framebuffers[i])
            vkDestroyFramebuffer(d->gpu->device, d->framebuffers[i], NULL);
    memset(d->framebuffers, 0, sizeof d->framebuffers);
}

static void destroy_pipeline(prt_display *d)
{
    VkDevice dev = d->gpu->device;
    prt_display_destroy_framebuffers(d);
    if (d->pipe)
        vkDestroyPipeline(dev, d->pipe, NULL);
    if (d->pass)
        vkDestroyRenderPass(dev, d->pass, NULL);
    d->pipe = VK_NULL_HANDLE;
    d->pass = VK_NULL_HANDLE;
    d->format = VK_FORMAT_UNDEFINED;
}

static bool create_pipeline(prt_display *d, VkFormat format, bool hw_srgb, prt_error *err)
{
    VkDevice dev = d->gpu->device;
    VkAttachmentDescription att = {0, format, VK_SAMPLE_COUNT_1_BIT, VK_ATTACHMENT_LOAD_OP_DONT_CARE,
                                   VK_ATTACHMENT_STORE_OP_STORE, VK_ATTACHMENT_LOAD_OP_DONT_CARE,
                                   VK_ATTACHMENT_STORE_OP_DONT_CARE, VK_IMAGE_LAYOUT_UNDEFINED,
                                   VK_IMAGE_LAYOUT_PRESENT_SRC_KHR};
    VkAttachmentReference ref = {0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
    VkSubpassDescription sub = {.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS, .colorAttachmentCount = 1,
                                .pColorAttachments = &ref};
    /* The acquire semaphore is waited at COLOR_ATTACHMENT_OUTPUT; the layout
     * transition out of UNDEFINED must come after it. */
    /* After the pass, a copy of the image (--window-png) reads it at
     * TRANSFER, after the transition to PRESENT_SRC. */
    VkSubpassDependency deps[2] = {
        {VK_SUBPASS_EXTERNAL, 0, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
         VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, 0, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, 0},
        {0, VK_SUBPASS_EXTERNAL, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
         VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_ACCESS_TRANSFER_READ_BIT, 0},
    };
    VkRenderPassCreateInfo rci = {.sType = VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO, .attachmentCount = 1,
                                  .pAttachments = &att, .subpassCount = 1, .pSubpasses = &sub,
                                  .dependencyCount = 2, .pDependencies = deps};
    if (!VK_CHECK(vkCreateRenderPass(dev, &rci, NULL, &d->pass)))
        return false;
    bool ok = prt_textured_pipeline_create(d->gpu, prt_spv_view_display_vert, sizeof prt_spv_view_display_vert,
                                           prt_spv_view_display_frag, sizeof prt_spv_view_display_frag, &d->set,
                                           d->pass, hw_srgb, &d->pipe, err);
    d->format = ok ? format : VK_FORMAT_UNDEFINED;
    return ok;
}

bool prt_display_create(prt_display *d, prt_gpu *gpu, prt_error *err)
{
    memset(d, 0, sizeof *d);
    d->gpu = gpu;
    /* One texel per pixel: nearest. */
    return prt_textured_set_create(gpu, VK_FILTER_NEAREST, VK_SHADER_STAGE_FRAGMENT_BIT, sizeof(float), &d->set,
                                   err);
}

bool prt_display_attach(prt_display *d, const prt_window *w, VkImageView source, prt_error *err)
{
    prt_display_destroy_framebuffers(d);
    if (w->format != d->format) {
        destroy_pipeline(d);
        if (!create_pipeline(d, w->format, w->hw_srgb, err))
            return false;
    }
    prt_textured_set_bind(d->gpu, &d->set, source);
    for (uint32_t i = 0; i < w->image_count; i++) {
        VkFramebufferCreateInfo fci = {.sType = VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO, .renderPass = d->pass,
                                       .attachmentCount = 1, .pAttachments = &w->views[i],
                                       .width = w->extent.width, .height = w->extent.height, .layers = 1};
        VkResult r = vkCreateFramebuffer(d->gpu->device, &fci, NULL, &d->framebuffers[i]);
        if (!VK_CHECK(r))
            return false;
    }
    return true;
}

void prt_display_begin(prt_display *d, VkCommandBuffer cmd, uint32_t image, VkExtent2D extent, float scale)
{
    VkRenderPassBeginInfo rbi = {.sType = VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO, .renderPass = d->pass,
                                 .framebuffer = d->framebuffers[image], .renderArea = {{0, 0}, extent}};
    vkCmdBeginRenderPass(cmd, &rbi, VK_SUBPASS_CONTENTS_INLINE);
    VkViewport vp = {0, 0, (float)extent.width, (float)extent.height, 0, 1};
    VkRect2D sc = {{0, 0}, extent};
    vkCmdSetViewport(cmd, 0, 1, &vp);
    vkCmdSetScissor(cmd, 0, 1, &sc);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, d->pipe);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, d->set.layout, 0, 1, &d->set.set, 0, NULL);
    vkCmdPushConstants(cmd, d->set.layout, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof scale, &scale);
    vkCmdDraw(cmd, 3, 1, 0, 0);
}

void prt_display_end(VkCommandBuffer cmd)
{
    vkCmdEndRenderPass(cmd);
}

void prt_display_destroy(prt_display *d)
{
    if (!d || !d->gpu || !d->gpu->device)
        return;
    destroy_pipeline(d);
    prt_textured_set_destroy(d->gpu, &d->set);
    memset(d, 0, sizeof *d);
}
