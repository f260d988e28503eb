/* The scene's GPU copy, what the raster pass reads besides the relight
 * outputs: positions and normals (RGBA32F texel buffers), uvs, colours, the
 * triangles grouped by material into one draw each (and the index buffer
 * of scenes without glossy materials), the material records (push
 * constants and a storage buffer), the textures with their sampler, and the
 * environment map behind the mesh (prt_renderer_set_env_map). Sized once at
 * creation; a frame reads them and changes nothing. */
#include "render/renderer_internal.h"

#include <stdlib.h>
#include <string.h>

#include "sh/sh.h"

/* Mesh, material and relight output buffers. The shaders read them through
 * texel views (element counts checked in prt_renderer_create) or, the
 * outputs, write them chunk by chunk: the whole buffer must only fit one
 * allocation. */
bool prt_render_device_buffer(prt_renderer *r, VkDeviceSize size, prt_gpu_buffer *buf, const char *what,
                              prt_error *err)
{
    if (size > r->gpu->max_allocation)
        return prt_fail(err, "%s: %llu bytes exceed the device's largest allocation (%llu bytes)", what,
                        (unsigned long long)size, (unsigned long long)r->gpu->max_allocation);
    return prt_gpu_buffer_create(r->gpu, size,
                                 VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT |
                                     VK_BUFFER_USAGE_INDEX_BUFFER_BIT,
                                 PRT_GPU_DEVICE, buf, err);
}

static bool upload_storage(prt_renderer *r, prt_gpu_buffer *buf, const void *data, VkDeviceSize size,
                           const char *what, prt_error *err)
{
    return prt_render_device_buffer(r, size, buf, what, err) &&
           prt_gpu_buffer_upload(r->gpu, buf, 0, data, size, err);
}

/* Positions (with the vertex's back-side row of the diffuse output in w, -1
 * for none: shade.vert) and normals (read only by glossy.frag, with the
 * glossy slot in w) padded to RGBA32F: texel buffers need no RGB32F support.
 * Row and slot indices are below 2^24, exact in a float. */
static bool upload_points(prt_renderer *r, const prt_scene *s, const prt_transfer *t, prt_error *err)
{
    prt_render_mesh *m = &r->state->mesh;
    for (int k = 0; k < 2; k++) {
        const float *src = k ? s->normals : s->positions;
        bool used = k == 0 || r->visibility; /* else one zero texel */
        uint32_t n = used ? s->vertex_count : 1;
        float *p4 = calloc(n, 16);
        if (!p4)
            return prt_fail(err, "out of memory");
        for (uint32_t v = 0; used && v < n; v++) {
            for (int c = 0; c < 3; c++)
                p4[4 * v + c] = src[3 * v + c];
            if (k)
                p4[4 * v + 3] = t->glossy_slot ? (float)t->glossy_slot[v] : -1.0f;
            else
                p4[4 * v + 3] = -1.0f;
        }
        for (uint32_t b = 0; k == 0 && b < t->back_count; b++)
            p4[4 * t->back_vertex[b] + 3] = (float)(s->vertex_count + b);
        bool ok4 = upload_storage(r, k ? &m->normals4 : &m->positions4, p4, 16ull * n, k ? "normals" : "positions",
                                  err);
        free(p4);
        if (!ok4)
            return false;
    }
    return true;
}

/* Triangles grouped by material (one draw each), as records of 4 uints:
 * the corners' vertex indices and the material. */
static bool build_draws(prt_render_mesh *mesh, const prt_scene *s, uint32_t **out_records, prt_error *err)
{
    uint32_t nm = s->material_count ? s->material_count : 1;
    uint32_t *counts = calloc(nm + 1, sizeof *counts);
    uint32_t *records = malloc(sizeof *records * 4 * (size_t)(s->triangle_count ? s->triangle_count : 1));
    mesh->draws = calloc(nm, sizeof *mesh->draws);
    if (!counts || !records || !mesh->draws) {
        free(counts);
        free(records);
        return prt_fail(err, "out of memory");
    }
    for (uint32_t t = 0; t < s->triangle_count; t++) {
        uint32_t m = s->vertex_material ? s->vertex_material[s->indices[3 * t]] : 0;
        counts[(m < nm ? m : 0) + 1]++;
    }
    for (uint32_t m = 0; m < nm; m++)
        counts[m + 1] += counts[m]; /* prefix sums: first triangle of material m */
    uint32_t *next = calloc(nm, sizeof *next);
    if (!next) {
        free(counts);
        free(records);
        return prt_fail(err, "out of memory");
    }
    memcpy(next, counts, sizeof *next * nm);
    for (uint32_t t = 0; t < s->triangle_count; t++) {
        uint32_t m = s->vertex_material ? s->vertex_material[s->indices[3 * t]] : 0;
        m = m < nm ? m : 0;
        uint32_t d = next[m]++;
        memcpy(&records[4 * d], &s->indices[3 * t], 3 * sizeof *records);
        records[4 * d + 3] = m;
    }
    mesh->draw_count = 0;
    for (uint32_t m = 0; m < nm; m++) {
        uint32_t n = counts[m + 1] - counts[m];
        if (!n)
            continue;
        bool ds = s->material_count ? s->materials[m].double_sided != 0 : false;
        mesh->draws[mesh->draw_count++] = (prt_render_draw){3 * counts[m], 3 * n, m, ds};
    }
    free(next);
    free(counts);
    *out_records = records;
    return true;
}

/* Scenes without glossy materials draw indexed (the records of the triangle
 * records): lavapipe's vertex cache then shades each shared vertex once. */
static bool upload_indices(prt_renderer *r, const uint32_t *records, uint32_t triangles, prt_error *err)
{
    if (r->visibility)
        return true;
    uint32_t *idx = malloc(12ull * triangles);
    if (!idx)
        return prt_fail(err, "out of memory");
    for (uint32_t t = 0; t < triangles; t++)
        memcpy(&idx[3 * t], &records[4 * t], 12);
    bool ok = upload_storage(r, &r->state->mesh.indices, idx, 12ull * triangles, "indices", err);
    free(idx);
    return ok;
}

static bool build_materials(prt_renderer *r, const prt_scene *s, const prt_transfer *t, prt_error *err)
{
    uint32_t nm = s->material_count ? s->material_count : 1;
    prt_gpu_material *gm = calloc(nm, sizeof *gm);
    if (!gm)
        return prt_fail(err, "out of memory");
    for (uint32_t m = 0; m < nm; m++) {
        const prt_material *mat = s->material_count ? &s->materials[m] : NULL;
        double f[PRT_GPU_MAX_ORDER];
        prt_sh_kernel_phong(r->order, mat ? mat->phong_s : 0, f);
        bool glossy = mat && prt_material_is_glossy(mat);
        for (int c = 0; c < 3; c++) {
            gm[m].rho_d[c] = mat ? mat->rho_d[c] : 1.0f;
            gm[m].k_s[c] = mat ? mat->k_s[c] : 0.0f;
        }
        for (int l = 0; l < r->order; l++)
            gm[m].phong[l] = (float)f[l];
        gm[m].info[0] = (mat && mat->texture >= 0 && (uint32_t)mat->texture < s->texture_count) ? mat->texture : -1;
        gm[m].info[1] = mat ? mat->double_sided : 0;
        gm[m].info[2] = glossy && t->glossy_count > 0;
    }
    r->state->mesh.materials = gm;
    return true;
}

bool prt_render_mesh_upload(prt_renderer *r, const prt_scene *s, const prt_transfer *t, prt_error *err)
{
    prt_render_mesh *m = &r->state->mesh;
    if (!upload_points(r, s, t, err))
        return false;
    static const float default_uv[2] = {0, 0}, default_color[4] = {1, 1, 1, 1};
    m->has_uvs = s->uvs != NULL;
    m->has_colors = s->colors != NULL;
    if (!upload_storage(r, &m->uvs, s->uvs ? (const void *)s->uvs : default_uv,
                        s->uvs ? 8ull * s->vertex_count : sizeof default_uv, "uvs", err) ||
        !upload_storage(r, &m->colors, s->colors ? (const void *)s->colors : default_color,
                        s->colors ? 16ull * s->vertex_count : sizeof default_color, "colours", err))
        return false;
    uint32_t nm = s->material_count ? s->material_count : 1;
    uint32_t *records = NULL;
    bool ok = build_draws(m, s, &records, err) &&
              upload_storage(r, &m->triangles, records, 16ull * s->triangle_count, "triangles", err) &&
              upload_indices(r, records, s->triangle_count, err) && build_materials(r, s, t, err) &&
              upload_storage(r, &m->material_buf, m->materials, sizeof *m->materials * nm, "materials", err);
    free(records);
    return ok;
}

/* The background map (RGBA32F, alpha 0), replacing the previous one; NULL:
 * one black texel. */
static bool create_env_image(prt_renderer *r, const prt_image *env, prt_error *err)
{
    int w = env ? env->width : 1, h = env ? env->height : 1;
    float *rgba = malloc(sizeof(float) * 4 * (size_t)w * h);
    if (!rgba)
        return prt_fail(err, "out of memory");
    for (long p = 0; p < (long)w * h; p++)
        for (int c = 0; c < 4; c++)
            rgba[4 * p + c] = (env && c < 3) ? env->pixels[p * env->channels + (c < env->channels ? c : 0)] : 0.0f;
    prt_gpu_image img;
    bool ok = prt_gpu_image_create(r->gpu, (uint32_t)w, (uint32_t)h, VK_FORMAT_R32G32B32A32_SFLOAT,
                                   VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                   VK_IMAGE_ASPECT_COLOR_BIT, &img, err) &&
              prt_gpu_image_upload(r->gpu, &img, rgba, 16, err);
    free(rgba);
    if (!ok)
        return false;
    prt_gpu_image_destroy(r->gpu, &r->state->mesh.env);
    r->state->mesh.env = img;
    return true;
}

bool prt_render_mesh_images(prt_renderer *r, const prt_scene *scene, prt_error *err)
{
    prt_render_mesh *m = &r->state->mesh;
    r->texture_count = scene->texture_count ? scene->texture_count : 1;
    m->textures = calloc(r->texture_count, sizeof *m->textures);
    if (!m->textures)
        return prt_fail(err, "out of memory");
    for (uint32_t i = 0; i < r->texture_count; i++) {
        static const uint8_t white[4] = {255, 255, 255, 255};
        const prt_texture *t = scene->texture_count ? &scene->textures[i] : NULL;
        uint32_t w = t ? (uint32_t)t->width : 1, h = t ? (uint32_t)t->height : 1;
        /* sRGB format: the sampler decodes base colour to linear per texel. */
        if (!prt_gpu_image_create(r->gpu, w, h, VK_FORMAT_R8G8B8A8_SRGB,
                                  VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                                  VK_IMAGE_ASPECT_COLOR_BIT, &m->textures[i], err) ||
            !prt_gpu_image_upload(r->gpu, &m->textures[i], t ? t->rgba : white, 4, err))
            return false;
    }
    VkSamplerCreateInfo sci = {.sType = VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO,
                               .magFilter = VK_FILTER_LINEAR, .minFilter = VK_FILTER_LINEAR,
                               .mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST,
                               .addressModeU = VK_SAMPLER_ADDRESS_MODE_REPEAT,
                               .addressModeV = VK_SAMPLER_ADDRESS_MODE_REPEAT,
                               .addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT, .maxLod = 0};
    if (!VK_CHECK(vkCreateSampler(r->gpu->device, &sci, NULL, &m->tex_sampler)))
        return false;
    sci.magFilter = sci.minFilter = VK_FILTER_NEAREST;
    sci.addressModeU = sci.addressModeV = sci.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    return VK_CHECK(vkCreateSampler(r->gpu->device, &sci, NULL, &m->env_sampler)) && create_env_image(r, NULL, err);
}

bool prt_renderer_set_env_map(prt_renderer *r, const prt_image *env, prt_error *err)
{
    if (!VK_CHECK(vkDeviceWaitIdle(r->gpu->device)) || !create_env_image(r, env, err))
        return false;
    prt_render_raster_write_env(r);
    return true;
}

void prt_render_mesh_destroy(prt_renderer *r)
{
    prt_gpu *gpu = r->gpu;
    prt_render_mesh *m = &r->state->mesh;
    prt_gpu_buffer *bufs[] = {&m->triangles, &m->indices, &m->positions4, &m->normals4,
                              &m->uvs,       &m->colors,  &m->material_buf};
    for (size_t i = 0; i < sizeof bufs / sizeof bufs[0]; i++)
        prt_gpu_buffer_destroy(gpu, bufs[i]);
    if (m->textures)
        for (uint32_t i = 0; i < r->texture_count; i++)
            prt_gpu_image_destroy(gpu, &m->textures[i]);
    free(m->textures);
    prt_gpu_image_destroy(gpu, &m->env);
    if (m->tex_sampler)
        vkDestroySampler(gpu->device, m->tex_sampler, NULL);
    if (m->env_sampler)
        vkDestroySampler(gpu->device, m->env_sampler, NULL);
    free(m->materials);
    free(m->draws);
}
