/* The display pass's and the previews' shared set and pipeline
 * (textured_draw.h). */
#include "view/textured_draw.h"

#include <string.h>

#include "prt_gpu_shared.h"

bool prt_textured_set_create(prt_gpu *gpu, VkFilter filter, VkShaderStageFlags push_stages, uint32_t push_size,
                             prt_textured_set *s, prt_error *err)
{
    memset(s, 0, sizeof *s);
    VkDevice dev = gpu->device;
    VkSamplerCreateInfo sci = {.sType = VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO, .magFilter = filter,
                               .minFilter = filter, .mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST,
                               .addressModeU = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
                               .addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE,
                               .addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE};
    VkDescriptorSetLayoutBinding b = {0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT,
                                      NULL};
    VkDescriptorSetLayoutCreateInfo lci = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO,
                                           .bindingCount = 1, .pBindings = &b};
    VkPushConstantRange pc = {push_stages, 0, push_size};
    VkPipelineLayoutCreateInfo plci = {.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO,
                                       .setLayoutCount = 1, .pSetLayouts = &s->dsl,
                                       .pushConstantRangeCount = 1, .pPushConstantRanges = &pc};
    VkDescriptorPoolSize size = {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1};
    VkDescriptorPoolCreateInfo pci = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO, .maxSets = 1,
                                      .poolSizeCount = 1, .pPoolSizes = &size};
    bool ok = VK_CHECK(vkCreateSampler(dev, &sci, NULL, &s->sampler)) &&
              VK_CHECK(vkCreateDescriptorSetLayout(dev, &lci, NULL, &s->dsl)) &&
              VK_CHECK(vkCreatePipelineLayout(dev, &plci, NULL, &s->layout)) &&
              VK_CHECK(vkCreateDescriptorPool(dev, &pci, NULL, &s->pool));
    if (ok) {
        VkDescriptorSetAllocateInfo ai = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO,
                                          .descriptorPool = s->pool, .descriptorSetCount = 1,
                                          .pSetLayouts = &s->dsl};
        ok = VK_CHECK(vkAllocateDescriptorSets(dev, &ai, &s->set));
    }
    if (!ok)
        prt_textured_set_destroy(gpu, s);
    return ok;
}

void prt_textured_set_bind(prt_gpu *gpu, prt_textured_set *s, VkImageView view)
{
    VkDescriptorImageInfo ii = {s->sampler, view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
    VkWriteDescriptorSet ws = {.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET, .dstSet = s->set, .dstBinding = 0,
                               .descriptorCount = 1, .descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER,
                               .pImageInfo = &ii};
    vkUpdateDescriptorSets(gpu->device, 1, &ws, 0, NULL);
}

void prt_textured_set_destroy(prt_gpu *gpu, prt_textured_set *s)
{
    VkDevice dev = gpu->device;
    if (s->pool)
        vkDestroyDescriptorPool(dev, s->pool, NULL);
    if (s->layout)
        vkDestroyPipelineLayout(dev, s->layout, NULL);
    if (s->dsl)
        vkDestroyDescriptorSetLayout(dev, s->dsl, NULL);
    if (s->sampler)
        vkDestroySampler(dev, s->sampler, NULL);
    memset(s, 0, sizeof *s);
}

bool prt_textured_pipeline_create(prt_gpu *gpu, const uint32_t *vs_spv, size_t vs_size, const uint32_t *fs_spv,
                                  size_t fs_size, const prt_textured_set *s, VkRenderPass pass, bool hw_srgb,
                                  VkPipeline *out, prt_error *err)
{
    VkShaderModule vs = VK_NULL_HANDLE, fs = VK_NULL_HANDLE;
    bool ok = prt_gpu_shader_create(gpu, vs_spv, vs_size, &vs, err) &&
              prt_gpu_shader_create(gpu, fs_spv, fs_size, &fs, err);
    if (ok) {
        VkBool32 encode = !hw_srgb;
        VkSpecializationMapEntry entry = {PRT_SPEC_DISPLAY_ENCODE_SRGB,
                                          PRT_SPEC_DISPLAY_ENCODE_SRGB * (uint32_t)sizeof encode, sizeof encode};
        VkSpecializationInfo spec = {PRT_SPEC_DISPLAY_COUNT, &entry, sizeof encode, &encode};
        prt_gpu_raster_desc rd = {.vs = vs, .fs = fs, .fs_spec = &spec, .cull = VK_CULL_MODE_NONE,
                                  .layout = s->layout, .render_pass = pass};
        ok = prt_gpu_raster_pipeline_create(gpu, &rd, out, err);
    }
    if (vs)
        vkDestroyShaderModule(gpu->device, vs, NULL);
    if (fs)
        vkDestroyShaderModule(gpu->device, fs, NULL);
    return ok;
}
