/* What the display pass and the panel's previews share: one sampled float
 * image drawn by a vertex + fragment shader pair into the swapchain's
 * pass, the fragment shader encoding sRGB unless the swapchain format does
 * it (PRT_SPEC_DISPLAY_ENCODE_SRGB). The set (sampler, one combined image
 * sampler binding, a push-constant range) does not depend on the
 * swapchain; the pipeline does (its render pass and format). */
#ifndef PRT_VIEW_TEXTURED_DRAW_H
#define PRT_VIEW_TEXTURED_DRAW_H

#include <stdbool.h>
#include <stddef.h>

#include "core/error.h"
#include "gpu/gpu.h"

typedef struct prt_textured_set {
    VkSampler sampler;
    VkDescriptorSetLayout dsl;
    VkPipelineLayout layout;
    VkDescriptorPool pool;
    VkDescriptorSet set;
} prt_textured_set;

/* The fragment shader samples binding 0 with `filter`; push constants of
 * push_size bytes reach push_stages. */
bool prt_textured_set_create(prt_gpu *gpu, VkFilter filter, VkShaderStageFlags push_stages, uint32_t push_size,
                             prt_textured_set *s, prt_error *err);
/* Binds `view` (sampled in SHADER_READ_ONLY_OPTIMAL); not while a frame
 * that uses the set is in flight. */
void prt_textured_set_bind(prt_gpu *gpu, prt_textured_set *s, VkImageView view);
void prt_textured_set_destroy(prt_gpu *gpu, prt_textured_set *s);

/* The pipeline for the shader pair (SPIR-V words and their byte sizes) in
 * `pass`, no culling; hw_srgb: the attachment's format encodes sRGB. */
bool prt_textured_pipeline_create(prt_gpu *gpu, const uint32_t *vs_spv, size_t vs_size, const uint32_t *fs_spv,
                                  size_t fs_size, const prt_textured_set *s, VkRenderPass pass, bool hw_srgb,
                                  VkPipeline *out, prt_error *err);

#endif
