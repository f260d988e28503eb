/* Screenshots of the frame and of the window (capture.h). */
#include "view/capture.h"

#include <stdio.h>
#include <string.h>

#include "core/fileio.h"
#include "image/image.h"

void prt_capture_record(VkCommandBuffer cmd, VkImage image, VkImageLayout layout, uint32_t width, uint32_t height,
                        VkBuffer buf)
{
    VkImageMemoryBarrier b = {.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER,
                              .srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                              .dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT, .oldLayout = layout,
                              .newLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                              .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                              .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED, .image = image,
                              .subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}};
    bool move = layout != VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    if (move)
        /* Chains with the display pass's dependency into TRANSFER (display.c),
         * after which its final layout transition is done. */
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                             VK_PIPELINE_STAGE_TRANSFER_BIT, 0, 0, NULL, 0, NULL, 1, &b);
    VkBufferImageCopy region = {.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
                                .imageExtent = {width, height, 1}};
    vkCmdCopyImageToBuffer(cmd, image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buf, 1, &region);
    if (move) { /* back to where the next user expects it (present, or the display pass) */
        b.srcAccessMask = VK_ACCESS_TRANSFER_READ_BIT;
        b.dstAccessMask = 0;
        b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
        b.newLayout = layout;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, 0, 0, NULL,
                             0, NULL, 1, &b);
    }
    VkMemoryBarrier host = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER, .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
                            .dstAccessMask = VK_ACCESS_HOST_READ_BIT};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &host, 0, NULL, 0,
                         NULL);
}

static void invalidate(prt_gpu *gpu, const prt_gpu_buffer *buf)
{
    VkMappedMemoryRange range = {.sType = VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE, .memory = buf->memory,
                                 .size = VK_WHOLE_SIZE};
    vkInvalidateMappedMemoryRanges(gpu->device, 1, &range);
}

bool prt_capture_write_frame(prt_gpu *gpu, const prt_gpu_buffer *buf, uint32_t width, uint32_t height,
                             const char *path, prt_error *err)
{
    prt_image img = {0};
    if (!prt_image_create(&img, (int)width, (int)height, 4, err))
        return false;
    invalidate(gpu, buf);
    memcpy(img.pixels, buf->mapped, 16ull * width * height);
    bool ok = prt_image_write(path, &img, err); /* temp file + rename */
    prt_image_free(&img);
    if (ok)
        fprintf(stderr, "prt: view: wrote %s (%ux%u)\n", path, width, height);
    return ok;
}

bool prt_capture_write_window(prt_gpu *gpu, const prt_gpu_buffer *buf, VkFormat format, uint32_t width,
                              uint32_t height, const char *path, prt_error *err)
{
    bool bgr;
    switch (format) {
    case VK_FORMAT_B8G8R8A8_UNORM:
    case VK_FORMAT_B8G8R8A8_SRGB: bgr = true; break;
    case VK_FORMAT_R8G8B8A8_UNORM:
    case VK_FORMAT_R8G8B8A8_SRGB:
    case VK_FORMAT_A8B8G8R8_UNORM_PACK32:
    case VK_FORMAT_A8B8G8R8_SRGB_PACK32: bgr = false; break;
    default: return prt_fail(err, "%s: the window's swapchain format (%d) is not 8-bit RGBA", path, (int)format);
    }
    prt_image img = {0};
    if (!prt_image_create(&img, (int)width, (int)height, 3, err))
        return false;
    invalidate(gpu, buf);
    const unsigned char *src = buf->mapped;
    /* The bytes are sRGB-encoded already (by the shader or the hardware);
     * the PNG writer stores value x 255 as is. */
    for (size_t i = 0; i < (size_t)width * height; i++)
        for (int c = 0; c < 3; c++)
            img.pixels[3 * i + (size_t)c] = src[4 * i + (size_t)(bgr ? 2 - c : c)] / 255.0f;
    bool ok = prt_image_write(path, &img, err);
    prt_image_free(&img);
    if (ok)
        fprintf(stderr, "prt: view: wrote %s (%ux%u, the window with the panel)\n", path, width, height);
    return ok;
}

void prt_capture_next_path(int *number, char *path, size_t n)
{
    do
        snprintf(path, n, "prt-view-%03d.exr", (*number)++);
    while (prt_file_exists(path) && *number < 100000);
}
