/* Shared by the files of the renderer; not part of the public API. Who owns
 * what (each part's objects sit in the sub-struct of prt_render_state named
 * after it, created and destroyed by that file):
 *   renderer.c  prt_renderer_create's checks and order of creation, the
 *               descriptor pool, the timestamp queries, prt_renderer_destroy
 *   mesh.c      the scene's GPU copy: mesh buffers, per-material draws and
 *               push constants, textures, the environment map and samplers
 *   relight.c   the relight (compute): chunk plan, transfer upload, output
 *               buffers, its layouts, pipelines and per-chunk sets, dispatch
 *   raster.c    the raster passes: render pass, shade / target layouts,
 *               graphics pipelines, the shade set, the recorded draws
 *   target.c    render targets (framebuffers) and offscreen read-back
 *   frame.c     per frame: the object-space light (SH rotation), the frame
 *               uniforms (camera and model matrices), recording, timings */
#ifndef PRT_RENDER_RENDERER_INTERNAL_H
#define PRT_RENDER_RENDERER_INTERNAL_H

#include "render/renderer.h"

/* Timestamps per frame: start, after the relight, after the raster pass. */
#define PRT_RENDER_TIMESTAMPS 3

/* A relight chunk: items [first, first + count) (vertices, or glossy
 * slots), its transfer in a buffer of its own (SoA, stride count), its
 * output a slice of the output buffer; one binding each, one dispatch. */
typedef struct prt_render_chunk {
    uint32_t first, count;
    prt_gpu_buffer transfer;
    VkDeviceSize bytes;                 /* transfer bytes */
    VkDeviceSize out_offset, out_bytes; /* slice of diffuse_out or glossy_out */
    VkBufferView view;
    VkDescriptorSet set;
} prt_render_chunk;

typedef struct prt_render_draw {
    uint32_t first_vertex, vertex_count, material; /* 3 per triangle; shade.vert */
    bool double_sided;
} prt_render_draw;

/* mesh.c: what the raster pass reads of the scene. */
typedef struct prt_render_mesh {
    prt_gpu_buffer triangles, indices, positions4, normals4, uvs, colors, material_buf;
    prt_gpu_material *materials;    /* per material, pushed with its draw (and material_buf) */
    prt_render_draw *draws;
    uint32_t draw_count;
    bool has_uvs, has_colors;
    prt_gpu_image *textures;        /* texture_count (at least one: a white texel) */
    prt_gpu_image env;
    VkSampler tex_sampler, env_sampler;
} prt_render_mesh;

/* relight_cpca.c: a compressed array's second stage (clusters 0: the
 * array is not compressed and relight.comp writes the output directly). */
typedef struct prt_render_combine {
    uint32_t clusters, pca, stride; /* K, P, vec4s per output item */
    uint32_t stride2;               /* joint: vec4s per item of the glossy output the same records write */
    bool half;                      /* weights uploaded as float16 pairs (every one an exact float16) */
    bool fused;                     /* joint: this array's second stage runs in the diffuse array's */
    prt_gpu_buffer basis_out;       /* the first stage's output: K (P + 1) results */
    VkBufferView basis_view;        /* RGBA32F view of it, read by the second stage */
    prt_render_chunk *chunks;       /* over the items: (item, weights) records sorted by cluster */
    uint32_t chunk_count;
    uint32_t *cluster_first;        /* chunk_count x (K + 1): chunk q's records of cluster k from [q (K + 1) + k] */
    VkPipeline pipeline;
} prt_render_combine;

/* relight.c: relight.comp's resources. With compressed transfer its
 * chunks run over the clusters' basis items, into the combine's basis_out. */
typedef struct prt_render_relight {
    prt_gpu_buffer diffuse_out, glossy_out; /* outputs: per vertex, per glossy slot */
    prt_render_chunk *diffuse_chunks, *glossy_chunks; /* diffuse_chunk_count, glossy_chunk_count */
    VkDescriptorSetLayout set_layout;
    VkPipelineLayout layout;
    VkPipeline diffuse, glossy;     /* glossy: only with glossy vertices */
    prt_render_combine diffuse_combine, glossy_combine;
    VkDescriptorSetLayout combine_set_layout; /* only with a compressed array */
    VkPipelineLayout combine_layout;
} prt_render_relight;

/* raster.c: the render pass and what draws in it. */
typedef struct prt_render_raster {
    VkFormat depth_format;          /* D32, or with a stencil in glossy scenes */
    VkRenderPass pass;
    VkDescriptorSetLayout shade_set_layout, target_set_layout; /* sets 0 and (glossy scenes) 1 */
    VkPipelineLayout layout;
    VkPipeline background, shade_cull, shade_nocull, glossy; /* glossy: glossy scenes only */
    /* triangles, positions4, normals4, uvs, colors, diffuse_out, glossy_out */
    VkBufferView views[7];
    VkDescriptorSet set;
} prt_render_raster;

struct prt_render_state {
    prt_render_mesh mesh;
    prt_render_relight relight;
    prt_render_raster raster;
    prt_gpu_buffer frame_ubo;       /* prt_gpu_frame, rewritten by each recorded frame */
    VkDescriptorPool pool;          /* the relight chunks' sets and the shade set */
    VkQueryPool queries;            /* params.timestamps */
    double light[3 * PRT_GPU_MAX_COEFFS]; /* last world-frame coefficients */
    bool have_light;
};

/* mesh.c */
/* A device buffer the shaders read through texel views or as storage (and
 * the index buffer); fails where size exceeds one allocation. */
bool prt_render_device_buffer(prt_renderer *r, VkDeviceSize size, prt_gpu_buffer *buf, const char *what,
                              prt_error *err);
/* Positions, normals, uvs, colours, triangles, indices and materials. */
bool prt_render_mesh_upload(prt_renderer *r, const prt_scene *s, const prt_transfer *t, prt_error *err);
/* The scene's textures, the samplers and a black environment map. */
bool prt_render_mesh_images(prt_renderer *r, const prt_scene *s, prt_error *err);
void prt_render_mesh_destroy(prt_renderer *r);

/* relight.c */
/* Plans the chunks within max_binding bytes (storage offsets aligned to
 * align), uploads the transfer, creates the zeroed output buffers. */
bool prt_render_relight_upload(prt_renderer *r, const prt_transfer *t, uint64_t max_binding, uint64_t align,
                               prt_error *err);
bool prt_render_relight_pipelines(prt_renderer *r, prt_error *err);
/* Buffer views and descriptor sets (from the state's pool), one per chunk. */
bool prt_render_relight_sets(prt_renderer *r, prt_error *err);
void prt_render_relight_dispatch(prt_renderer *r, VkCommandBuffer cmd);
void prt_render_relight_destroy(prt_renderer *r);
/* Splits `items` items (item_bytes of transfer, out_bytes of output each)
 * into chunks within max_bytes, output offsets aligned to align. */
bool prt_render_plan_chunks(uint32_t items, uint64_t item_bytes, uint64_t out_bytes, uint64_t max_bytes,
                            uint64_t align, prt_render_chunk **out, uint32_t *count, const char *what,
                            prt_error *err);
void prt_render_destroy_chunks(prt_gpu *gpu, prt_render_chunk *chunks, uint32_t n);
/* Each chunk's own device texel buffer of chunk->bytes: fill writes the
 * chunk's words into a zeroed staging array, which is then uploaded; what
 * names the data in an out-of-memory message. */
typedef void (*prt_render_chunk_fill)(const void *user, const prt_render_chunk *chunk, uint32_t *words);
bool prt_render_upload_chunks(prt_gpu *gpu, prt_render_chunk *chunks, uint32_t n, prt_render_chunk_fill fill,
                              const void *user, const char *what, prt_error *err);

/* relight_cpca.c */
/* The second stage of transfer t's compressed arrays dc and gc (either may
 * be NULL): record chunks and upload, the first stage's output buffers. A joint transfer whose
 * every vertex has the glossy slot of its index runs both in one dispatch
 * per chunk, from one fetch of the weights. */
bool prt_render_combine_upload(prt_renderer *r, const prt_transfer *t, const prt_cpca *dc, const prt_cpca *gc,
                               uint64_t max_binding, uint64_t align, prt_error *err);
bool prt_render_combine_pipelines(prt_renderer *r, prt_error *err);
bool prt_render_combine_sets(prt_renderer *r, prt_error *err);
/* After the first stage's dispatches: a barrier, then the second stage. */
void prt_render_combine_dispatch(prt_renderer *r, VkCommandBuffer cmd);
void prt_render_combine_destroy(prt_renderer *r);

/* raster.c */
/* Picks the depth(-stencil) format: fails without one in glossy scenes. */
bool prt_render_raster_depth_format(prt_renderer *r, prt_error *err);
bool prt_render_raster_pipelines(prt_renderer *r, prt_error *err);
/* The shade set (set 0, from the state's pool) and its texel views. */
bool prt_render_raster_set(prt_renderer *r, prt_error *err);
void prt_render_raster_write_env(prt_renderer *r);
/* Records the render pass into t's framebuffer. */
void prt_render_raster_record(prt_renderer *r, VkCommandBuffer cmd, const prt_render_target *t);
void prt_render_raster_destroy(prt_renderer *r);
/* Specialization constants 0..n-1 (PRT_SPEC_*), constant id's 32-bit value
 * at values[id]; entries is filled in. */
VkSpecializationInfo prt_render_spec_info(uint32_t n, VkSpecializationMapEntry *entries, const int32_t *values);
/* relight.c: a compute stage's set layout and pipeline layout (one set, the
 * push constant of push_bytes), and a compute pipeline from SPIR-V with its int
 * specialisation constants 0..value_count-1 (at most 16); both stages of the
 * relight (relight.c, relight_cpca.c) use them. */
bool prt_render_compute_layout(prt_renderer *r, const VkDescriptorSetLayoutBinding *bindings, uint32_t count,
                               uint32_t push_bytes, VkDescriptorSetLayout *set_layout, VkPipelineLayout *layout,
                               prt_error *err);
bool prt_render_compute_pipeline(prt_renderer *r, const uint32_t *spv, size_t spv_size, const int32_t *values,
                                 uint32_t value_count, VkPipelineLayout layout, VkPipeline *out, prt_error *err);
/* w: one buffer descriptor (bi, filled in) at binding of set. */
void prt_render_write_buffer(VkWriteDescriptorSet *w, VkDescriptorBufferInfo *bi, VkDescriptorSet set,
                             uint32_t binding, VkDescriptorType type, VkBuffer buf, VkDeviceSize offset,
                             VkDeviceSize range);

/* frame.c */
void prt_render_memory_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags src_access,
                               VkPipelineStageFlags dst, VkAccessFlags dst_access);

#endif
