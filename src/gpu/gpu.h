/* The Vulkan device and the small set of resources the renderer needs:
 * buffers, images, shader modules, one-shot command submission.
 *
 * One instance, one physical device, one queue that does graphics, compute
 * and transfer (and present, when a surface is given). Vulkan 1.2 or later.
 *
 * Device choice (first that applies): params.device, env PRT_DEVICE, then
 * the first discrete GPU, else integrated, else virtual, else CPU (lavapipe).
 * A selector is a decimal index into vkEnumeratePhysicalDevices' list or a
 * case-insensitive substring of the device name.
 *
 * Validation: params.validation or env PRT_VALIDATION=1 enables
 * VK_LAYER_KHRONOS_validation (plus synchronization validation where the
 * layer offers VK_EXT_validation_features) and a debug messenger that prints
 * each warning or error and counts them in gpu->validation_messages; tests
 * fail when that count is non-zero. */
#ifndef PRT_GPU_GPU_H
#define PRT_GPU_GPU_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <vulkan/vulkan.h>

#include "core/error.h"

/* Fills err with "FILE:LINE: CALL: VK_RESULT_NAME" unless r is VK_SUCCESS.
 * Returns r == VK_SUCCESS. Always compiled in (release too). */
bool prt_vk_check(VkResult r, const char *file, int line, const char *call, prt_error *err);
const char *prt_vk_result_name(VkResult r);
/* Use inside functions that have a `prt_error *err` in scope:
 *     if (!VK_CHECK(vkCreateBuffer(...))) goto fail; */
#define VK_CHECK(call) prt_vk_check((call), __FILE__, __LINE__, #call, err)

typedef struct prt_gpu_params {
    const char *device;            /* selector; NULL: env PRT_DEVICE, then by type */
    bool validation;               /* also enabled by env PRT_VALIDATION=1 */
    /* For a windowed caller (GLFW): extra instance extensions (e.g. from
     * glfwGetRequiredInstanceExtensions), and a callback that creates the
     * surface once the instance exists, so that only devices able to present
     * to it are chosen. The surface is owned (destroyed) by prt_gpu_destroy. */
    const char *const *instance_extensions;
    uint32_t instance_extension_count;
    bool (*create_surface)(VkInstance instance, void *user, VkSurfaceKHR *surface);
    void *surface_user;
} prt_gpu_params;

typedef struct prt_gpu {
    VkInstance instance;
    VkDebugUtilsMessengerEXT messenger;
    VkSurfaceKHR surface;          /* VK_NULL_HANDLE when headless */
    VkPhysicalDevice physical;
    VkPhysicalDeviceProperties props;
    VkPhysicalDeviceMemoryProperties mem_props;
    VkDevice device;
    uint32_t queue_family;
    VkQueue queue;
    VkCommandPool pool;            /* resettable command buffers, queue_family */
    VkFence fence;                 /* for prt_gpu_submit_wait */
    bool validation;
    bool swapchain;                /* VK_KHR_swapchain enabled (surface given) */
    uint64_t max_storage_range;    /* props.limits.maxStorageBufferRange */
    uint64_t max_allocation;       /* maxMemoryAllocationSize (Vulkan 1.1): the largest buffer's memory */
    int validation_messages;       /* warnings + errors seen by the messenger */
} prt_gpu;

/* Creates instance and device. With no Vulkan driver or no suitable device,
 * fails with a one-line message that says so (code PRT_ERROR_NO_DEVICE). */
bool prt_gpu_create(prt_gpu *gpu, const prt_gpu_params *params, prt_error *err);
/* Waits for the device to go idle and destroys everything; NULL-safe,
 * accepts a half-built gpu, zeroes it. */
void prt_gpu_destroy(prt_gpu *gpu);

/* Lists the devices ("N: name (type, Vulkan x.y)") on f; false when there is
 * no Vulkan at all. */
bool prt_gpu_list_devices(void *file, prt_error *err);

/* ---- Buffers ------------------------------------------------------------ */
typedef struct prt_gpu_buffer {
    VkBuffer buffer;
    VkDeviceMemory memory;
    VkDeviceSize size;
    void *mapped;                  /* non-NULL when host visible (kept mapped) */
} prt_gpu_buffer;

typedef enum prt_gpu_memory {
    PRT_GPU_DEVICE = 0,            /* device local; host visible if such memory exists (UMA) */
    PRT_GPU_HOST_READ,             /* host visible + cached, for read-back */
} prt_gpu_memory;

bool prt_gpu_buffer_create(prt_gpu *gpu, VkDeviceSize size, VkBufferUsageFlags usage,
                           prt_gpu_memory memory, prt_gpu_buffer *buf, prt_error *err);
void prt_gpu_buffer_destroy(prt_gpu *gpu, prt_gpu_buffer *buf);
/* Copies size bytes into buf at offset: memcpy when mapped, else through a
 * staging buffer and a one-shot copy (waits). buf needs TRANSFER_DST usage
 * when it is not mapped. */
bool prt_gpu_buffer_upload(prt_gpu *gpu, prt_gpu_buffer *buf, VkDeviceSize offset,
                           const void *data, VkDeviceSize size, prt_error *err);
/* Reads size bytes back (the device must be idle w.r.t. buf). */
bool prt_gpu_buffer_download(prt_gpu *gpu, prt_gpu_buffer *buf, VkDeviceSize offset,
                             void *data, VkDeviceSize size, prt_error *err);

/* ---- Images ------------------------------------------------------------- */
typedef struct prt_gpu_image {
    VkImage image;
    VkDeviceMemory memory;
    VkImageView view;
    VkFormat format;
    uint32_t width, height;
} prt_gpu_image;

bool prt_gpu_image_create(prt_gpu *gpu, uint32_t width, uint32_t height, VkFormat format,
                          VkImageUsageFlags usage, VkImageAspectFlags aspect,
                          prt_gpu_image *img, prt_error *err);
void prt_gpu_image_destroy(prt_gpu *gpu, prt_gpu_image *img);
/* Uploads tightly packed texels (bytes_per_texel each) into the whole image
 * and leaves it in SHADER_READ_ONLY_OPTIMAL (one-shot, waits). */
bool prt_gpu_image_upload(prt_gpu *gpu, prt_gpu_image *img, const void *texels,
                          size_t bytes_per_texel, prt_error *err);

/* ---- Shaders and submission --------------------------------------------- */
bool prt_gpu_shader_create(prt_gpu *gpu, const uint32_t *code, size_t size_bytes,
                           VkShaderModule *module, prt_error *err);

/* A graphics pipeline with the state every prt raster pass shares: triangle
 * lists without vertex attributes (shaders pull their data), one dynamic
 * viewport and scissor, one sample, counter-clockwise front faces. A pass
 * chooses its shaders (either stage may be specialized), subpass, culling,
 * depth (test LESS + write, or neither), stencil and colour blending. */
typedef struct prt_gpu_raster_desc {
    VkShaderModule vs, fs;
    const VkSpecializationInfo *vs_spec, *fs_spec;
    VkCullModeFlags cull;
    bool depth;
    /* Stencil test and writes for both faces (NULL: off); the reference is
     * dynamic state (vkCmdSetStencilReference) when stencil_ref_dynamic. */
    const VkStencilOpState *stencil;
    bool stencil_ref_dynamic;
    VkPipelineLayout layout;
    VkRenderPass render_pass;
    uint32_t subpass;
    /* One per colour attachment of the subpass; NULL: one, written as is. */
    const VkPipelineColorBlendAttachmentState *blend;
    uint32_t blend_count;
} prt_gpu_raster_desc;

bool prt_gpu_raster_pipeline_create(prt_gpu *gpu, const prt_gpu_raster_desc *d, VkPipeline *out,
                                    prt_error *err);

/* Allocates a primary command buffer from gpu->pool. */
bool prt_gpu_cmd_begin(prt_gpu *gpu, VkCommandBuffer *cmd, prt_error *err);
/* Ends, submits cmd on the queue, waits for it, frees it. */
bool prt_gpu_cmd_submit_wait(prt_gpu *gpu, VkCommandBuffer cmd, prt_error *err);

#endif
