/* The panel's images on the GPU: the light-view atlas (lightview.h) as an
 * RGBA32F texture, and the pass that draws a rectangle of it inside the
 * display render pass, called back from the panel's draw list (ui.h)
 * between ImGui's own draws, so that the previews sit in the panel, under
 * its popups. Exposure and sRGB as the display pass (view_preview.frag).
 *
 * Uploads go through one staging buffer per frame slot (the slot's fence
 * has been waited when it is reused) and a copy recorded into the frame's
 * command buffer before the display pass: nothing waits for the device. */
#ifndef PRT_VIEW_PREVIEW_H
#define PRT_VIEW_PREVIEW_H

#include <stdbool.h>

#include "core/error.h"
#include "gpu/gpu.h"
#include "view/textured_draw.h"
#include "view/ui.h"

#define PRT_PREVIEW_MAX_SLOTS 4

typedef struct prt_preview {
    prt_gpu *gpu;
    prt_gpu_image atlas;
    uint32_t width, height;
    bool uploaded;                 /* the atlas holds data (SHADER_READ_ONLY) */
    int slots;
    prt_gpu_buffer staging[PRT_PREVIEW_MAX_SLOTS];
    prt_textured_set set;
    VkFormat format;               /* of the render pass the pipeline was made for */
    VkPipeline pipe;
    /* Per frame, for the draw callback. */
    VkExtent2D extent;
    float exposure;
} prt_preview;

/* An atlas of width x height texels and `slots` staging buffers. */
bool prt_preview_create(prt_preview *p, prt_gpu *gpu, uint32_t width, uint32_t height, int slots,
                        prt_error *err);
/* A pipeline for this render pass (again when the format changes). */
bool prt_preview_attach(prt_preview *p, VkRenderPass pass, VkFormat format, bool hw_srgb, prt_error *err);
/* Records the upload of pixels (RGBA floats, the whole atlas) through
 * slot's staging buffer; outside a render pass. */
void prt_preview_upload(prt_preview *p, VkCommandBuffer cmd, int slot, const float *pixels);
/* Sets what the next draws use: the framebuffer size and 2^EV. */
void prt_preview_frame(prt_preview *p, VkExtent2D extent, float exposure);
/* A prt_ui_image_fn (user = the prt_preview): draws one rectangle. */
void prt_preview_draw(void *user, VkCommandBuffer cmd, const prt_ui_image_draw *d);
void prt_preview_destroy(prt_preview *p); /* NULL-safe; device idle */

#endif
