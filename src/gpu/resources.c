/* Buffers, images, shader modules and one-shot submissions. */
#include "gpu/gpu.h"

#include <stdlib.h>
#include <string.h>

static int find_memory(const prt_gpu *gpu, uint32_t bits, VkMemoryPropertyFlags want)
{
    for (uint32_t i = 0; i < gpu->mem_props.memoryTypeCount; i++)
        if ((bits & (1u << i)) && (gpu->mem_props.memoryTypes[i].propertyFlags & want) == want)
            return (int)i;
    return -1;
}

static bool allocate(prt_gpu *gpu, VkMemoryRequirements req, prt_gpu_memory memory,
                     VkDeviceMemory *mem, bool *host_visible, prt_error *err)
{
    const VkMemoryPropertyFlags DL = VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT,
                                HV = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT,
                                HC = VK_MEMORY_PROPERTY_HOST_CACHED_BIT;
    int type = -1;
    if (memory == PRT_GPU_HOST_READ) {
        type = find_memory(gpu, req.memoryTypeBits, HV | HC);
        if (type < 0)
            type = find_memory(gpu, req.memoryTypeBits, HV);
    } else {
        /* UMA devices (lavapipe, integrated) have device-local host-visible
         * memory: map it and skip staging. */
        type = find_memory(gpu, req.memoryTypeBits, DL | HV);
        if (type < 0)
            type = find_memory(gpu, req.memoryTypeBits, DL);
    }
    if (type < 0)
        return prt_fail(err, "%s: no suitable Vulkan memory type", gpu->props.deviceName);
    *host_visible = (gpu->mem_props.memoryTypes[type].propertyFlags & HV) == HV;
    VkMemoryAllocateInfo ai = {.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO,
                               .allocationSize = req.size, .memoryTypeIndex = (uint32_t)type};
    VkResult r = vkAllocateMemory(gpu->device, &ai, NULL, mem);
    if (r == VK_ERROR_OUT_OF_DEVICE_MEMORY || r == VK_ERROR_OUT_OF_HOST_MEMORY) {
        uint32_t heap = gpu->mem_props.memoryTypes[type].heapIndex;
        return prt_fail(err, "%s: out of %s memory for %.1f MiB more (its heap holds %.0f MiB in all)",
                        gpu->props.deviceName, r == VK_ERROR_OUT_OF_DEVICE_MEMORY ? "device" : "host",
                        req.size / 1048576.0, gpu->mem_props.memoryHeaps[heap].size / 1048576.0);
    }
    return VK_CHECK(r);
}

bool prt_gpu_buffer_create(prt_gpu *gpu, VkDeviceSize size, VkBufferUsageFlags usage,
                           prt_gpu_memory memory, prt_gpu_buffer *buf, prt_error *err)
{
    memset(buf, 0, sizeof *buf);
    if (size == 0)
        size = 16; /* zero-sized buffers are invalid; keep callers simple */
    buf->size = size;
    VkBufferCreateInfo bci = {.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO, .size = size,
                              .usage = usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT,
                              .sharingMode = VK_SHARING_MODE_EXCLUSIVE};
    if (!VK_CHECK(vkCreateBuffer(gpu->device, &bci, NULL, &buf->buffer)))
        goto fail;
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(gpu->device, buf->buffer, &req);
    bool hv = false;
    if (!allocate(gpu, req, memory, &buf->memory, &hv, err))
        goto fail;
    if (!VK_CHECK(vkBindBufferMemory(gpu->device, buf->buffer, buf->memory, 0)))
        goto fail;
    if (hv && !VK_CHECK(vkMapMemory(gpu->device, buf->memory, 0, VK_WHOLE_SIZE, 0, &buf->mapped)))
        goto fail;
    return true;
fail:
    prt_gpu_buffer_destroy(gpu, buf);
    return false;
}

void prt_gpu_buffer_destroy(prt_gpu *gpu, prt_gpu_buffer *buf)
{
    if (!buf || !gpu || !gpu->device)
        return;
    if (buf->buffer)
        vkDestroyBuffer(gpu->device, buf->buffer, NULL);
    if (buf->memory)
        vkFreeMemory(gpu->device, buf->memory, NULL); /* unmaps implicitly */
    memset(buf, 0, sizeof *buf);
}

bool prt_gpu_cmd_begin(prt_gpu *gpu, VkCommandBuffer *cmd, prt_error *err)
{
    VkCommandBufferAllocateInfo ai = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO,
                                      .commandPool = gpu->pool,
                                      .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY, .commandBufferCount = 1};
    if (!VK_CHECK(vkAllocateCommandBuffers(gpu->device, &ai, cmd)))
        return false;
    VkCommandBufferBeginInfo bi = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
                                   .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT};
    if (!VK_CHECK(vkBeginCommandBuffer(*cmd, &bi))) {
        vkFreeCommandBuffers(gpu->device, gpu->pool, 1, cmd);
        return false;
    }
    return true;
}

bool prt_gpu_cmd_submit_wait(prt_gpu *gpu, VkCommandBuffer cmd, prt_error *err)
{
    bool ok = VK_CHECK(vkEndCommandBuffer(cmd));
    if (ok) {
        VkSubmitInfo si = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .commandBufferCount = 1,
                           .pCommandBuffers = &cmd};
        ok = VK_CHECK(vkResetFences(gpu->device, 1, &gpu->fence)) &&
             VK_CHECK(vkQueueSubmit(gpu->queue, 1, &si, gpu->fence)) &&
             VK_CHECK(vkWaitForFences(gpu->device, 1, &gpu->fence, VK_TRUE, UINT64_MAX));
    }
    vkFreeCommandBuffers(gpu->device, gpu->pool, 1, &cmd);
    return ok;
}

/* Copies between a buffer and a temporary host-visible staging buffer. */
static bool staged_copy(prt_gpu *gpu, prt_gpu_buffer *buf, VkDeviceSize offset, void *data,
                        VkDeviceSize size, bool upload, prt_error *err)
{
    prt_gpu_buffer staging;
    if (!prt_gpu_buffer_create(gpu, size, 0, PRT_GPU_HOST_READ, &staging, err))
        return false;
    if (upload)
        memcpy(staging.mapped, data, size);
    VkCommandBuffer cmd;
    bool ok = prt_gpu_cmd_begin(gpu, &cmd, err);
    if (ok) {
        VkBufferCopy region = {.srcOffset = upload ? 0 : offset, .dstOffset = upload ? offset : 0, .size = size};
        vkCmdCopyBuffer(cmd, upload ? staging.buffer : buf->buffer, upload ? buf->buffer : staging.buffer,
                        1, &region);
        ok = prt_gpu_cmd_submit_wait(gpu, cmd, err);
    }
    if (ok && !upload)
        memcpy(data, staging.mapped, size);
    prt_gpu_buffer_destroy(gpu, &staging);
    return ok;
}

bool prt_gpu_buffer_upload(prt_gpu *gpu, prt_gpu_buffer *buf, VkDeviceSize offset,
                           const void *data, VkDeviceSize size, prt_error *err)
{
    if (offset + size > buf->size)
        return prt_fail(err, "internal: upload of %llu bytes at %llu overruns a %llu-byte buffer",
                        (unsigned long long)size, (unsigned long long)offset, (unsigned long long)buf->size);
    if (size == 0)
        return true;
    if (buf->mapped) {
        memcpy((char *)buf->mapped + offset, data, size);
        return true;
    }
    return staged_copy(gpu, buf, offset, (void *)data, size, true, err);
}

bool prt_gpu_buffer_download(prt_gpu *gpu, prt_gpu_buffer *buf, VkDeviceSize offset,
                             void *data, VkDeviceSize size, prt_error *err)
{
    if (offset + size > buf->size)
        return prt_fail(err, "internal: download overruns buffer");
    if (size == 0)
        return true;
    if (buf->mapped) {
        memcpy(data, (char *)buf->mapped + offset, size);
        return true;
    }
    return staged_copy(gpu, buf, offset, data, size, false, err);
}

bool prt_gpu_image_create(prt_gpu *gpu, uint32_t width, uint32_t height, VkFormat format,
                          VkImageUsageFlags usage, VkImageAspectFlags aspect,
                          prt_gpu_image *img, prt_error *err)
{
    memset(img, 0, sizeof *img);
    img->format = format;
    img->width = width;
    img->height = height;
    VkImageCreateInfo ici = {.sType = VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO, .imageType = VK_IMAGE_TYPE_2D,
                             .format = format, .extent = {width, height, 1}, .mipLevels = 1,
                             .arrayLayers = 1, .samples = VK_SAMPLE_COUNT_1_BIT,
                             .tiling = VK_IMAGE_TILING_OPTIMAL, .usage = usage,
                             .sharingMode = VK_SHARING_MODE_EXCLUSIVE,
                             .initialLayout = VK_IMAGE_LAYOUT_UNDEFINED};
    if (!VK_CHECK(vkCreateImage(gpu->device, &ici, NULL, &img->image)))
        goto fail;
    VkMemoryRequirements req;
    vkGetImageMemoryRequirements(gpu->device, img->image, &req);
    bool hv;
    if (!allocate(gpu, req, PRT_GPU_DEVICE, &img->memory, &hv, err))
        goto fail;
    if (!VK_CHECK(vkBindImageMemory(gpu->device, img->image, img->memory, 0)))
        goto fail;
    VkImageViewCreateInfo vci = {.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO, .image = img->image,
                                 .viewType = VK_IMAGE_VIEW_TYPE_2D, .format = format,
                                 .subresourceRange = {aspect, 0, 1, 0, 1}};
    if (!VK_CHECK(vkCreateImageView(gpu->device, &vci, NULL, &img->view)))
        goto fail;
    return true;
fail:
    prt_gpu_image_destroy(gpu, img);
    return false;
}

void prt_gpu_image_destroy(prt_gpu *gpu, prt_gpu_image *img)
{
    if (!img || !gpu || !gpu->device)
        return;
    if (img->view)
        vkDestroyImageView(gpu->device, img->view, NULL);
    if (img->image)
        vkDestroyImage(gpu->device, img->image, NULL);
    if (img->memory)
        vkFreeMemory(gpu->device, img->memory, NULL);
    memset(img, 0, sizeof *img);
}

bool prt_gpu_image_upload(prt_gpu *gpu, prt_gpu_image *img, const void *texels,
                          size_t bytes_per_texel, prt_error *err)
{
    VkDeviceSize size = (VkDeviceSize)img->width * img->height * bytes_per_texel;
    prt_gpu_buffer staging;
    if (!prt_gpu_buffer_create(gpu, size, 0, PRT_GPU_HOST_READ, &staging, err))
        return false;
    memcpy(staging.mapped, texels, size);
    VkCommandBuffer cmd;
    bool ok = prt_gpu_cmd_begin(gpu, &cmd, err);
    if (ok) {
        VkImageMemoryBarrier b = {.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER,
                                  .srcAccessMask = 0, .dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
                                  .oldLayout = VK_IMAGE_LAYOUT_UNDEFINED,
                                  .newLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                                  .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                                  .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED, .image = img->image,
                                  .subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}};
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                             0, NULL, 0, NULL, 1, &b);
        VkBufferImageCopy region = {.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
                                    .imageExtent = {img->width, img->height, 1}};
        vkCmdCopyBufferToImage(cmd, staging.buffer, img->image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &region);
        b.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
        b.dstAccessMask = VK_ACCESS_SHADER_READ_BIT;
        b.oldLayout = VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL;
        b.newLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, 0,
                             0, NULL, 0, NULL, 1, &b);
        ok = prt_gpu_cmd_submit_wait(gpu, cmd, err);
    }
    prt_gpu_buffer_destroy(gpu, &staging);
    return ok;
}

bool prt_gpu_shader_create(prt_gpu *gpu, const uint32_t *code, size_t size_bytes,
                           VkShaderModule *module, prt_error *err)
{
    VkShaderModuleCreateInfo ci = {.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO,
                                   .codeSize = size_bytes, .pCode = code};
    return VK_CHECK(vkCreateShaderModule(gpu->device, &ci, NULL, module));
}

bool prt_gpu_raster_pipeline_create(prt_gpu *gpu, const prt_gpu_raster_desc *d, VkPipeline *out,
                                    prt_error *err)
{
    VkPipelineShaderStageCreateInfo stages[2] = {
        {.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, .stage = VK_SHADER_STAGE_VERTEX_BIT,
         .module = d->vs, .pName = "main", .pSpecializationInfo = d->vs_spec},
        {.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, .stage = VK_SHADER_STAGE_FRAGMENT_BIT,
         .module = d->fs, .pName = "main", .pSpecializationInfo = d->fs_spec}};
    VkPipelineVertexInputStateCreateInfo no_input = {.sType = VK_STRUCTURE_TYPE_PIPELINE_VERTEX_INPUT_STATE_CREATE_INFO};
    VkPipelineInputAssemblyStateCreateInfo ia = {.sType = VK_STRUCTURE_TYPE_PIPELINE_INPUT_ASSEMBLY_STATE_CREATE_INFO,
                                                 .topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST};
    VkPipelineViewportStateCreateInfo vp = {.sType = VK_STRUCTURE_TYPE_PIPELINE_VIEWPORT_STATE_CREATE_INFO,
                                            .viewportCount = 1, .scissorCount = 1};
    VkPipelineRasterizationStateCreateInfo rs = {.sType = VK_STRUCTURE_TYPE_PIPELINE_RASTERIZATION_STATE_CREATE_INFO,
                                                 .polygonMode = VK_POLYGON_MODE_FILL, .cullMode = d->cull,
                                                 .frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE, .lineWidth = 1};
    VkPipelineMultisampleStateCreateInfo ms = {.sType = VK_STRUCTURE_TYPE_PIPELINE_MULTISAMPLE_STATE_CREATE_INFO,
                                               .rasterizationSamples = VK_SAMPLE_COUNT_1_BIT};
    /* Ignored by passes without a depth attachment. */
    VkPipelineDepthStencilStateCreateInfo ds = {.sType = VK_STRUCTURE_TYPE_PIPELINE_DEPTH_STENCIL_STATE_CREATE_INFO,
                                                .depthTestEnable = d->depth, .depthWriteEnable = d->depth,
                                                .depthCompareOp = VK_COMPARE_OP_LESS,
                                                .stencilTestEnable = d->stencil != NULL};
    if (d->stencil)
        ds.front = ds.back = *d->stencil;
    VkPipelineColorBlendAttachmentState cba = {.colorWriteMask = 0xf};
    VkPipelineColorBlendStateCreateInfo cb = {.sType = VK_STRUCTURE_TYPE_PIPELINE_COLOR_BLEND_STATE_CREATE_INFO,
                                              .attachmentCount = d->blend ? d->blend_count : 1,
                                              .pAttachments = d->blend ? d->blend : &cba};
    VkDynamicState dyn[3] = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR,
                             VK_DYNAMIC_STATE_STENCIL_REFERENCE};
    VkPipelineDynamicStateCreateInfo dy = {.sType = VK_STRUCTURE_TYPE_PIPELINE_DYNAMIC_STATE_CREATE_INFO,
                                           .dynamicStateCount = d->stencil_ref_dynamic ? 3 : 2,
                                           .pDynamicStates = dyn};
    VkGraphicsPipelineCreateInfo ci = {.sType = VK_STRUCTURE_TYPE_GRAPHICS_PIPELINE_CREATE_INFO,
                                       .stageCount = 2, .pStages = stages,
                                       .pVertexInputState = &no_input, /* shaders pull their data */
                                       .pInputAssemblyState = &ia, .pViewportState = &vp,
                                       .pRasterizationState = &rs, .pMultisampleState = &ms,
                                       .pDepthStencilState = &ds, .pColorBlendState = &cb,
                                       .pDynamicState = &dy, .layout = d->layout, .renderPass = d->render_pass,
                                       .subpass = d->subpass};
    return VK_CHECK(vkCreateGraphicsPipelines(gpu->device, VK_NULL_HANDLE, 1, &ci, NULL, out));
}
