/* One frame: the object-space light (the environment's SH coefficients
 * rotated by Q = R_obj^-1 R_env, in double), the frame uniforms (camera,
 * projection and model matrices, the inverse environment rotation, the
 * light as floats), and the recording of a frame: uniforms, barriers,
 * timestamps around the relight (relight.c) and raster (raster.c) passes.
 * Everything that changes from frame to frame is here; the passes only
 * record commands over objects made at creation. */
#include "render/renderer_internal.h"

#include <math.h>
#include <string.h>

#include "core/rotation.h"
#include "sh/sh.h"

static void mat3_to_mat4(const double r[9], float m[16])
{
    for (int i = 0; i < 16; i++)
        m[i] = 0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            m[j * 4 + i] = (float)r[3 * i + j];
    m[15] = 1;
}

/* out = coefficients of L rotated by q (L'(w) = L(q^-1 w)), [3 i + c]. */
static bool rotate_light(int order, const double q[9], const double *in, double *out, prt_error *err)
{
    if (order < 1 || order > PRT_GPU_MAX_ORDER)
        return prt_fail(err, "order %d: the renderer supports orders 1 to %d", order, PRT_GPU_MAX_ORDER);
    bool identity = true;
    for (int i = 0; i < 9; i++)
        identity &= q[i] == ((i % 4 == 0) ? 1.0 : 0.0);
    if (identity) { /* exact, and the common case of a still camera-only view */
        memcpy(out, in, sizeof(double) * 3 * (size_t)(order * order));
        return true;
    }
    double blocks[PRT_GPU_MAX_ORDER * (4 * PRT_GPU_MAX_ORDER * PRT_GPU_MAX_ORDER - 1) / 3];
    prt_sh_rotation_build(order, q, blocks);
    prt_sh_rotate(order, blocks, in, out, 3);
    return true;
}

bool prt_renderer_object_light(const prt_renderer *r, const prt_render_view *view, double *out, prt_error *err)
{
    const prt_render_state *st = r->state;
    if (!view->env_coeffs && !st->have_light)
        return prt_fail(err, "no environment coefficients given");
    /* In object space the light is the world light rotated by R_obj^-1:
     * L_obj(w) = L(R_env^-1 R_obj w), so Q = R_obj^T R_env. */
    double rt[9], q[9];
    prt_rot_transpose(view->object_rotation, rt);
    prt_rot_mul(rt, view->env_rotation, q);
    return rotate_light(r->order, q, view->env_coeffs ? view->env_coeffs : st->light, out, err);
}

static void fill_frame(const prt_renderer *r, const prt_render_view *view, const double *light, prt_gpu_frame *f)
{
    memset(f, 0, sizeof *f);
    const prt_camera *cam = &view->camera;
    prt_camera_view_matrix(cam, f->view);
    double c[3] = {r->center[0], r->center[1], r->center[2]}, rad = 0, dist = 0;
    for (int i = 0; i < 3; i++) {
        double h = 0.5 * ((double)r->bounds_max[i] - r->bounds_min[i]);
        rad += h * h;
        dist += (cam->pos[i] - c[i]) * (cam->pos[i] - c[i]);
    }
    rad = sqrt(rad) * 1.01 + 1e-6;
    dist = sqrt(dist);
    double zfar = dist + rad, znear = dist - rad;
    if (znear < zfar * 1e-4)
        znear = zfar * 1e-4;
    prt_camera_proj_matrix(cam, znear, zfar, f->proj);
    /* model: p' = R (p - c) + c */
    const double *ro = view->object_rotation;
    mat3_to_mat4(ro, f->model);
    double rc[3];
    prt_rot_apply(ro, c, rc);
    for (int i = 0; i < 3; i++)
        f->model[12 + i] = (float)(c[i] - rc[i]);
    double d[3] = {cam->pos[0] - c[0], cam->pos[1] - c[1], cam->pos[2] - c[2]}, rt[9], rtd[3];
    prt_rot_transpose(ro, rt);
    prt_rot_apply(rt, d, rtd);
    for (int i = 0; i < 3; i++) /* R^T (pos - c) + c */
        f->cam_pos_obj[i] = (float)(rtd[i] + c[i]);
    double aspect = (double)cam->width / cam->height;
    for (int i = 0; i < 3; i++) {
        f->cam_u[i] = (float)cam->u[i];
        f->cam_v[i] = (float)cam->v[i];
        f->cam_w[i] = (float)cam->w[i];
    }
    f->cam_u[3] = (float)(cam->tan_half_fov * aspect);
    f->cam_v[3] = (float)cam->tan_half_fov;
    double rinv[9];
    prt_rot_transpose(view->env_rotation, rinv);
    mat3_to_mat4(rinv, f->env_inv);
    f->viewport[0] = (float)cam->width;
    f->viewport[1] = (float)cam->height;
    for (int k = 0; k < r->order * r->order; k++)
        for (int ch = 0; ch < 3; ch++)
            f->light[ch * PRT_GPU_MAX_COEFFS + k] = (float)light[3 * k + ch];
    f->weights[0] = view->weighted ? view->diffuse_weight : 1.0f;
    f->weights[1] = view->weighted ? view->glossy_weight : 1.0f;
}

void prt_render_memory_barrier(VkCommandBuffer cmd, VkPipelineStageFlags src, VkAccessFlags src_access,
                               VkPipelineStageFlags dst, VkAccessFlags dst_access)
{
    VkMemoryBarrier b = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER, .srcAccessMask = src_access,
                         .dstAccessMask = dst_access};
    vkCmdPipelineBarrier(cmd, src, dst, 0, 1, &b, 0, NULL, 0, NULL);
}

bool prt_renderer_record(prt_renderer *r, VkCommandBuffer cmd, const prt_render_target *t,
                         const prt_render_view *view, prt_error *err)
{
    prt_render_state *st = r->state;
    if ((uint32_t)view->camera.width != t->width || (uint32_t)view->camera.height != t->height)
        return prt_fail(err, "camera is %dx%d but the target is %ux%u", view->camera.width, view->camera.height,
                        t->width, t->height);
    if (t->visibility != r->visibility)
        return prt_fail(err, "internal: the render target was made for a renderer %s glossy materials",
                        t->visibility ? "with" : "without");
    if (view->env_coeffs) {
        memcpy(st->light, view->env_coeffs, sizeof(double) * 3 * (size_t)(r->order * r->order));
        st->have_light = true;
    }
    double light[3 * PRT_GPU_MAX_COEFFS];
    if (!prt_renderer_object_light(r, view, light, err))
        return false;
    prt_gpu_frame frame;
    fill_frame(r, view, light, &frame);

    const VkPipelineStageFlags shaders = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_VERTEX_SHADER_BIT |
                                         VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
    /* The previous frame's shaders and vertex fetch read the uniform and
     * output buffers this frame rewrites (write-after-read: execution only). */
    prt_render_memory_barrier(cmd, shaders, 0, VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT,
                              0);
    vkCmdUpdateBuffer(cmd, st->frame_ubo.buffer, 0, sizeof frame, &frame);
    prt_render_memory_barrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, shaders,
                              VK_ACCESS_UNIFORM_READ_BIT);
    unsigned passes = view->passes ? view->passes : PRT_RENDER_RELIGHT | PRT_RENDER_RASTER;
    if (st->queries) {
        vkCmdResetQueryPool(cmd, st->queries, 0, PRT_RENDER_TIMESTAMPS);
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, st->queries, 0);
    }
    if (passes & PRT_RENDER_RELIGHT)
        prt_render_relight_dispatch(r, cmd);
    if (st->queries)
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, st->queries, 1);
    /* Diffuse exit: texel fetches in shade.vert; glossy c: in glossy.frag. */
    prt_render_memory_barrier(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT,
                              VK_PIPELINE_STAGE_VERTEX_SHADER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                              VK_ACCESS_SHADER_READ_BIT);
    if (passes & PRT_RENDER_RASTER)
        prt_render_raster_record(r, cmd, t);
    if (st->queries)
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, st->queries, 2);
    return true;
}

bool prt_renderer_timings(prt_renderer *r, double *compute_ms, double *raster_ms, prt_error *err)
{
    VkQueryPool queries = r->state ? r->state->queries : VK_NULL_HANDLE;
    if (!queries)
        return prt_fail(err, "renderer was created without timestamps");
    uint64_t ts[PRT_RENDER_TIMESTAMPS];
    if (!VK_CHECK(vkGetQueryPoolResults(r->gpu->device, queries, 0, PRT_RENDER_TIMESTAMPS, sizeof ts, ts,
                                        sizeof ts[0], VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT)))
        return false;
    double period_ms = r->gpu->props.limits.timestampPeriod * 1e-6;
    *compute_ms = (double)(ts[1] - ts[0]) * period_ms;
    *raster_ms = (double)(ts[2] - ts[1]) * period_ms;
    return true;
}

void prt_render_view_default(const prt_renderer *r, int width, int height, prt_render_view *view)
{
    memset(view, 0, sizeof *view);
    view->camera.width = width;
    view->camera.height = height;
    prt_camera_frame_bounds(&view->camera, r->bounds_min, r->bounds_max);
    prt_rot_identity(view->env_rotation);
    prt_rot_identity(view->object_rotation);
}
