/* prt view's screenshots:
 *   the frame: the offscreen float target read back (linear radiance,
 *     RGBA, what prt render writes for the same view) as an EXR; P, the
 *     panel's button, --screenshot;
 *   the window: the swapchain image after the display pass and the panel
 *     (exposure, sRGB, the panel drawn over), as an 8-bit PNG; --window-png,
 *     for documentation (scripts/screenshot-demo.sh).
 * Both copy into a host buffer recorded in the frame's command buffer; the
 * caller waits for that frame's fence, then writes. */
#ifndef PRT_VIEW_CAPTURE_H
#define PRT_VIEW_CAPTURE_H

#include <stdbool.h>
#include <stddef.h>

#include "core/error.h"
#include "gpu/gpu.h"

/* Records the copy of a colour image (in layout `layout`, left there) of
 * width x height into buf, and makes it visible to the host. */
void prt_capture_record(VkCommandBuffer cmd, VkImage image, VkImageLayout layout, uint32_t width, uint32_t height,
                        VkBuffer buf);
/* Writes the RGBA32F read-back of a width x height frame as an EXR. */
bool prt_capture_write_frame(prt_gpu *gpu, const prt_gpu_buffer *buf, uint32_t width, uint32_t height,
                             const char *path, prt_error *err);
/* Writes the read-back of an 8-bit swapchain image of format `format`
 * (B8G8R8A8 or R8G8B8A8, UNORM or SRGB: its bytes are sRGB already) as an
 * RGB PNG. Other formats: an error. */
bool prt_capture_write_window(prt_gpu *gpu, const prt_gpu_buffer *buf, VkFormat format, uint32_t width,
                              uint32_t height, const char *path, prt_error *err);
/* P: the next unused prt-view-NNN.exr in the working directory. */
void prt_capture_next_path(int *number, char *path, size_t n);

#endif
