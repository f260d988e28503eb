/* prt view's display pass: the offscreen float frame (linear radiance) to a
 * swapchain image, one texel per pixel, times the exposure 2^EV, sRGB
 * encoded by the shader for a UNORM swapchain or by the hardware for an
 * *_SRGB one. A full-screen triangle (shaders/view_display.frag). */
#ifndef PRT_VIEW_DISPLAY_H
#define PRT_VIEW_DISPLAY_H

#include <stdbool.h>

#include "core/error.h"
#include "gpu/gpu.h"
#include "view/textured_draw.h"
#include "view/window.h"

typedef struct prt_display {
    prt_gpu *gpu;
    VkFormat format;               /* of the current render pass and pipeline */
    VkRenderPass pass;
    prt_textured_set set;
    VkPipeline pipe;
    VkFramebuffer framebuffers[PRT_WINDOW_MAX_IMAGES];
} prt_display;

bool prt_display_create(prt_display *d, prt_gpu *gpu, prt_error *err);
/* For the window's current swapchain (device idle): a new pipeline when the
 * format changed, framebuffers for every image, and source (the float frame,
 * sampled in SHADER_READ_ONLY_OPTIMAL) bound. */
bool prt_display_attach(prt_display *d, const prt_window *w, VkImageView source, prt_error *err);
void prt_display_destroy_framebuffers(prt_display *d);
/* Begins the pass on swapchain image `image` and draws the frame; the
 * caller may draw more (the panel), then ends it with prt_display_end
 * (the image is left in PRESENT_SRC; a later copy may read it after a
 * TRANSFER-stage barrier). */
void prt_display_begin(prt_display *d, VkCommandBuffer cmd, uint32_t image, VkExtent2D extent, float scale);
void prt_display_end(VkCommandBuffer cmd);
void prt_display_destroy(prt_display *d);

#endif
