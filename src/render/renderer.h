/* One PRT frame on the GPU (CONVENTIONS.md "Shading model"):
 *   1. CPU: rotate the environment's SH coefficients into object space
 *      (Q = R_obj^-1 R_env, prt_sh_rotate in double) and record them into the
 *      command buffer (vkCmdUpdateBuffer, so frames in flight never race);
 *   2. compute (relight.comp): per vertex sum_i T_i L_i, and per glossy
 *      vertex c = M L, into two storage buffers;
 *   3. raster: the background (the environment map, rotated), then the mesh,
 *      drawn per material (single-sided culled, double-sided not), shading
 *      the diffuse term rho_d(p) x diffuse exit per pixel; in scenes with
 *      glossy materials it also writes which glossy triangle each pixel
 *      shows (a visibility attachment), and a second subpass adds the
 *      glossy term k_s sum_lm f_l c_lm Y_lm(R) once per such pixel.
 *
 * All buffers are sized once from the .prt at creation; a frame allocates
 * nothing. The relight is split into chunks so that no binding exceeds
 * what one storage binding may address (maxStorageBufferRange, 128 MiB on
 * lavapipe) and no buffer one allocation (maxMemoryAllocationSize, 2 GiB):
 * each chunk's transfer is its own buffer, its output a slice of one
 * output buffer, one dispatch each; nothing is truncated.
 *
 * Use from a windowed program (prt view): create the gpu with a surface,
 * create the renderer with color_format = the swapchain format and
 * final_layout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, make one prt_render_target
 * per swapchain image view, and call prt_renderer_record into your own
 * command buffer each frame (between your vkBeginCommandBuffer / End). The
 * offscreen helpers at the end do all of that for `prt render` and tests. */
#ifndef PRT_RENDER_RENDERER_H
#define PRT_RENDER_RENDERER_H

#include <stdbool.h>
#include <stdint.h>

#include "prtfile/transfer.h"
#include "core/camera.h"
#include "core/error.h"
#include "gpu/gpu.h"
#include "image/image.h"
#include "prtfile/prtfile.h"
#include "prt_gpu_shared.h"

/* Compressed transfer (a .prt holding clustered-PCA arrays) needs no flag:
 * relight.comp then runs over each cluster's basis, and a second compute
 * stage sums the per-vertex weights into the same outputs (relight_cpca.c). */
typedef struct prt_render_params {
    prt_policy policy;              /* which of the file's transfers to use */
    VkFormat color_format;          /* 0: VK_FORMAT_R32G32B32A32_SFLOAT */
    VkImageLayout final_layout;     /* 0: TRANSFER_SRC_OPTIMAL (read-back) */
    uint64_t max_binding_bytes;     /* 0: the device's maxStorageBufferRange; tests lower it */
    bool timestamps;                /* GPU timestamps around compute and raster */
} prt_render_params;

/* Which passes prt_renderer_record records (0: both). The relight outputs
 * depend only on the light (coefficients and both rotations), so a viewer
 * may record PRT_RENDER_RASTER alone while only the camera moves. */
#define PRT_RENDER_RELIGHT 1u
#define PRT_RENDER_RASTER 2u

/* What one frame shows. camera.width/height must equal the target's size. */
typedef struct prt_render_view {
    prt_camera camera;
    double env_rotation[9];         /* R_env: L'(w) = L(R_env^-1 w) */
    double object_rotation[9];      /* R_obj, about the centre of the scene's box */
    /* World-frame environment coefficients, [3 i + c], at least the
     * renderer's order squared rows; NULL: keep the previous frame's. */
    const double *env_coeffs;
    unsigned passes;                /* PRT_RENDER_* bits; 0 = both */
    /* prt view: factors on the diffuse and glossy terms when weighted is
     * set (glossy off = glossy_weight 0); unweighted (the default) = 1, 1. */
    bool weighted;
    float diffuse_weight, glossy_weight;
} prt_render_view;

/* The GPU objects (buffers, layouts, pipelines, descriptor sets), grouped
 * by the part of the renderer that owns them: private to src/render
 * (render/renderer_internal.h). */
typedef struct prt_render_state prt_render_state;

typedef struct prt_renderer {
    prt_gpu *gpu;
    int order, channels;
    uint32_t vertex_count, glossy_count, material_count, texture_count;
    /* Back sides of double-sided vertices with their own transfer
     * (transfer.h): relit as rows vertex_count .. + back_count - 1 of the
     * diffuse output, which back faces read (shade.frag). */
    uint32_t back_count;
    /* > 0 (= glossy_count): the glossy output holds after the front slots one
     * per slot for the back sides (their own matrix, or the front's copy
     * where a vertex has none), which back faces read (glossy.frag). */
    uint32_t back_glossy_offset;
    prt_render_params params;
    float center[3];                /* object rotation pivot: box centre */
    float bounds_min[3], bounds_max[3];
    VkDeviceSize transfer_bytes;    /* transfer data read per frame (bench) */
    bool half;                      /* transfer kept as float16 (the file stores it so) */
    uint32_t diffuse_chunk_count, glossy_chunk_count; /* relight dispatches per frame */
    /* Compressed transfer's second-stage dispatches (relight_combine.comp:
     * one per chunk and cluster); 0 for uncompressed files. */
    uint32_t combine_chunk_count;
    bool visibility;                /* glossy materials: visibility attachment + glossy subpass */
    prt_render_state *state;
} prt_renderer;

/* Creates every GPU resource for file's transfer of params->policy (the
 * file must hold it; orders 1..8). file may be freed afterwards. */
bool prt_renderer_create(prt_renderer *r, prt_gpu *gpu, const prt_file *file,
                         const prt_render_params *params, prt_error *err);
/* NULL-safe, accepts a half-built renderer; waits for the device first. */
void prt_renderer_destroy(prt_renderer *r);

/* Sets the background map (linear RGB, CONVENTIONS.md lat-long). Until it is
 * called the background is black. Waits for the device to go idle. */
bool prt_renderer_set_env_map(prt_renderer *r, const prt_image *env, prt_error *err);

/* A framebuffer around a colour image (format = params.color_format, usage
 * COLOR_ATTACHMENT) with its own depth buffer and, in scenes with glossy
 * materials, its visibility attachment and the descriptor set (set 1) that
 * lets the glossy subpass read it. Serves every renderer of the device with
 * the same visibility (prt view: one per policy of one file). */
typedef struct prt_render_target {
    VkImage color;
    VkImageView color_view;
    uint32_t width, height;
    prt_gpu_image depth, vis;
    VkDescriptorPool pool;
    VkDescriptorSet set;
    VkFramebuffer framebuffer;
    bool visibility;                /* the kind of render pass it fits (the depth format follows) */
} prt_render_target;

bool prt_render_target_create(prt_renderer *r, VkImage color, VkImageView color_view, uint32_t width,
                              uint32_t height, prt_render_target *t, prt_error *err);
void prt_render_target_destroy(prt_renderer *r, prt_render_target *t);

/* Records one frame into cmd (in the recording state). The colour image
 * ends in params.final_layout; its previous content is discarded. */
bool prt_renderer_record(prt_renderer *r, VkCommandBuffer cmd, const prt_render_target *t,
                         const prt_render_view *view, prt_error *err);

/* GPU milliseconds of the last recorded frame once it has completed
 * (params.timestamps): relight compute, and raster (background + mesh). */
bool prt_renderer_timings(prt_renderer *r, double *compute_ms, double *raster_ms, prt_error *err);

/* The object-space light Q L actually used for a view (double, [3 i + c]). */
bool prt_renderer_object_light(const prt_renderer *r, const prt_render_view *view, double *out,
                               prt_error *err);

/* Reads back the per-vertex relight outputs of the last frame (device idle):
 * diffuse 4 floats per vertex (rgb, 0), glossy glossy_count x N^2 x 3. Either
 * may be NULL. */
bool prt_renderer_read_relight(prt_renderer *r, float *diffuse, float *glossy, prt_error *err);

/* ---- Offscreen rendering (prt render, tests) --------------------------- */
typedef struct prt_offscreen {
    prt_gpu_image color;
    prt_render_target target;
    prt_gpu_buffer readback;
} prt_offscreen;

/* Needs params.color_format RGBA32F (the default) and final_layout default. */
bool prt_offscreen_create(prt_renderer *r, uint32_t width, uint32_t height, prt_offscreen *o, prt_error *err);
void prt_offscreen_destroy(prt_renderer *r, prt_offscreen *o);
/* Renders, waits, and fills img (allocated here: RGBA float, alpha = 1 where
 * the mesh covers the pixel centre, 0 on the background). */
bool prt_offscreen_render(prt_renderer *r, prt_offscreen *o, const prt_render_view *view,
                          prt_image *img, prt_error *err);

/* The view of `prt render` without camera flags: prt_camera_frame_bounds of
 * the scene box, identity rotations. */
void prt_render_view_default(const prt_renderer *r, int width, int height, prt_render_view *view);

#endif
