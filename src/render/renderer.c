/* The PRT renderer's lifecycle (see renderer.h): prt_renderer_create checks
 * the file against what the renderer and the device take, then builds the
 * parts in order (renderer_internal.h says which file owns which): the
 * relight's chunks and outputs, the scene's buffers and images, the frame
 * uniform buffer, the pipelines, the descriptor sets, the timestamp
 * queries. prt_renderer_destroy takes it all down, also half-built. */
#include "render/renderer_internal.h"

#include <stdlib.h>
#include <string.h>

/* One pool for the relight chunks' sets (both stages) and the shade set. */
static bool create_pool(prt_renderer *r, prt_error *err)
{
    uint32_t relight_sets = r->diffuse_chunk_count + r->glossy_chunk_count, combine = r->combine_chunk_count;
    VkDescriptorPoolSize sizes[4] = {
        {VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, relight_sets + 1},
        {VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, relight_sets + 2 * combine + 1},
        {VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, relight_sets + 3 * combine + 7},
        {VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, r->texture_count + 1}};
    VkDescriptorPoolCreateInfo pci = {.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO,
                                      .maxSets = relight_sets + combine + 1, .poolSizeCount = 4,
                                      .pPoolSizes = sizes};
    return VK_CHECK(vkCreateDescriptorPool(r->gpu->device, &pci, NULL, &r->state->pool));
}

bool prt_renderer_create(prt_renderer *r, prt_gpu *gpu, const prt_file *file,
                         const prt_render_params *params, prt_error *err)
{
    memset(r, 0, sizeof *r);
    r->gpu = gpu;
    if (params)
        r->params = *params;
    if (!r->params.color_format)
        r->params.color_format = VK_FORMAT_R32G32B32A32_SFLOAT;
    if (!r->params.final_layout)
        r->params.final_layout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
    uint64_t max_binding = r->params.max_binding_bytes ? r->params.max_binding_bytes : gpu->max_storage_range;
    if (max_binding > gpu->max_storage_range)
        max_binding = gpu->max_storage_range;
    if (max_binding > gpu->max_allocation) /* each chunk's transfer is one buffer */
        max_binding = gpu->max_allocation;

    const prt_scene *s = &file->scene;
    const prt_transfer *t = prt_file_find(file, r->params.policy);
    if (!t)
        return prt_fail(err, "%s: no %s transfer in this file", file->source[0] ? file->source : "scene",
                        prt_policy_name(r->params.policy));
    if (t->order < 1 || t->order > PRT_GPU_MAX_ORDER)
        return prt_fail(err, "transfer order %d: the renderer supports orders 1 to %d", t->order, PRT_GPU_MAX_ORDER);
    if (t->channels != 1 && t->channels != 3)
        return prt_fail(err, "transfer has %d channels (expected 1 or 3)", t->channels);
    if (t->vertex_count != s->vertex_count)
        return prt_fail(err, "transfer covers %u vertices, the mesh has %u", t->vertex_count, s->vertex_count);
    if (s->vertex_count == 0 || s->triangle_count == 0)
        return prt_fail(err, "the scene has no triangles");
    r->order = t->order;
    r->channels = t->channels;
    r->vertex_count = s->vertex_count;
    r->glossy_count = t->glossy_count;
    r->back_count = t->back_count;
    r->back_glossy_offset = t->back_glossy_count && t->back_glossy ? t->glossy_count : 0;
    for (uint32_t b = 0; r->back_glossy_offset && b < t->back_count; b++)
        if (!t->back_glossy_slot || t->back_glossy_slot[b] >= (int32_t)t->back_glossy_count)
            return prt_fail(err, "back side %u has glossy slot %d of %u", b,
                            t->back_glossy_slot ? t->back_glossy_slot[b] : -2, t->back_glossy_count);
    for (uint32_t b = 0; b < t->back_count; b++)
        if (!t->back_vertex || !t->back_diffuse || t->back_vertex[b] >= s->vertex_count)
            return prt_fail(err, "back side %u of the transfer has no vertex of the mesh", b);
    r->visibility = t->glossy_count > 0; /* glossy matrices exist only for glossy materials */
    if (r->visibility && s->triangle_count > PRT_VIS_MAX_TRIANGLES)
        return prt_fail(err, "%u triangles: glossy scenes are limited to %u", s->triangle_count,
                        PRT_VIS_MAX_TRIANGLES);
    if ((uint64_t)t->glossy_count + r->back_glossy_offset > PRT_GPU_MAX_GLOSSY)
        return prt_fail(err, "%u glossy vertices: the renderer takes at most %u", t->glossy_count,
                        PRT_GPU_MAX_GLOSSY);
    r->state = calloc(1, sizeof *r->state);
    if (!r->state)
        return prt_fail(err, "out of memory");
    if (!prt_render_raster_depth_format(r, err))
        goto fail;
    r->material_count = s->material_count;
    /* glossy.frag reads the materials as one storage binding */
    if (sizeof(prt_gpu_material) * (uint64_t)s->material_count > gpu->max_storage_range) {
        prt_fail(err, "%u materials exceed the device's storage binding limit", s->material_count);
        goto fail;
    }
    for (int i = 0; i < 3; i++) {
        r->bounds_min[i] = s->bounds_min[i];
        r->bounds_max[i] = s->bounds_max[i];
        r->center[i] = 0.5f * (s->bounds_min[i] + s->bounds_max[i]);
    }
    uint64_t align = gpu->props.limits.minStorageBufferOffsetAlignment;
    uint64_t texel_limit = (uint64_t)gpu->props.limits.maxTexelBufferElements * 16;
    if (max_binding > texel_limit)
        max_binding = texel_limit;
    /* The mesh and the relight outputs are one texel view each for the
     * raster pass (the relight works chunk by chunk): their element counts
     * must fit. */
    uint64_t max_texels = gpu->props.limits.maxTexelBufferElements;
    uint64_t glossy_texels = ((uint64_t)t->glossy_count + r->back_glossy_offset) * PRT_GPU_GLOSSY_VEC4(t->order);
    if ((uint64_t)s->vertex_count + t->back_count > max_texels || s->triangle_count > max_texels || glossy_texels > max_texels) {
        prt_fail_code(err, PRT_ERROR_LIMIT, "%s: %u vertices, %u triangles (%llu glossy output texels) exceed "
                                            "the device's %llu texel-buffer elements",
                 gpu->props.deviceName, s->vertex_count, s->triangle_count, (unsigned long long)glossy_texels,
                 (unsigned long long)max_texels);
        goto fail;
    }
    for (uint32_t v = 0; t->glossy_slot && v < s->vertex_count; v++)
        if (t->glossy_slot[v] >= (int32_t)t->glossy_count) {
            prt_fail(err, "vertex %u has glossy slot %d of %u", v, t->glossy_slot[v], t->glossy_count);
            goto fail;
        }

    /* Float16 files stay float16 here: half the memory and fetches. */
    r->half = file->stored_half != 0;
    if (!prt_render_relight_upload(r, t, max_binding, align, err) || !prt_render_mesh_upload(r, s, t, err) ||
        !prt_gpu_buffer_create(gpu, sizeof(prt_gpu_frame), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, PRT_GPU_DEVICE,
                               &r->state->frame_ubo, err) ||
        !prt_render_mesh_images(r, s, err) || !prt_render_relight_pipelines(r, err) ||
        !prt_render_raster_pipelines(r, err) || !create_pool(r, err) || !prt_render_relight_sets(r, err) ||
        !prt_render_raster_set(r, err))
        goto fail;
    if (r->params.timestamps) {
        VkQueryPoolCreateInfo qci = {.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO,
                                     .queryType = VK_QUERY_TYPE_TIMESTAMP, .queryCount = PRT_RENDER_TIMESTAMPS};
        if (!VK_CHECK(vkCreateQueryPool(gpu->device, &qci, NULL, &r->state->queries)))
            goto fail;
    }
    return true;
fail:
    prt_renderer_destroy(r);
    return false;
}

void prt_renderer_destroy(prt_renderer *r)
{
    if (!r || !r->gpu || !r->gpu->device)
        return;
    VkDevice dev = r->gpu->device;
    vkDeviceWaitIdle(dev);
    if (r->state) {
        /* The raster pass's views first: they look into the mesh and
         * relight buffers. */
        prt_render_raster_destroy(r);
        prt_render_relight_destroy(r);
        prt_render_mesh_destroy(r);
        prt_gpu_buffer_destroy(r->gpu, &r->state->frame_ubo);
        if (r->state->pool)
            vkDestroyDescriptorPool(dev, r->state->pool, NULL);
        if (r->state->queries)
            vkDestroyQueryPool(dev, r->state->queries, NULL);
        free(r->state);
    }
    memset(r, 0, sizeof *r);
}
