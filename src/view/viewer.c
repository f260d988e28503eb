/* prt view's frame loop (viewer.h).
 *
 * Each frame: poll input (or take the next scripted key), apply switches
 * (vsync: new swapchain; policy: another prt_renderer; environment: a map
 * the background loader has finished), wait for this frame slot's fence,
 * acquire a swapchain image, record
 *     prt_renderer_record into the offscreen RGBA32F target (as prt render),
 *     [a copy of it into the read-back buffer when a screenshot is due],
 *     the display pass (exposure, sRGB) into the swapchain image,
 * submit and present. Two frames in flight: the CPU records frame i+1 while
 * the GPU runs frame i. They share the offscreen target and the renderer's
 * buffers, which the GPU serialises with barriers (the renderer's own, and
 * the one before its render pass here): the overlap is CPU with GPU, which
 * is what matters on lavapipe. Nothing is allocated per frame; a resize
 * recreates the swapchain and the offscreen target. */
#include "view/viewer.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "core/fileio.h"
#include "core/timer.h"
#include "image/image.h"
#include "prtfile/prtfile.h"
#include "render/renderer.h"
#include "view/display.h"
#include "view/envload.h"
#include "view/window.h"

#define FRAMES_IN_FLIGHT 2
#define TITLE_SECONDS 0.25

typedef struct frame_slot {
    VkCommandBuffer cmd;
    VkFence fence;          /* signalled when the slot's last submission is done */
    VkSemaphore acquired;   /* swapchain image ready to be written */
} frame_slot;

typedef struct viewer {
    const prt_viewer_params *p;
    prt_file file;
    prt_gpu gpu;
    prt_window win;
    prt_view_state state;
    prt_renderer renderers[3]; /* by prt_policy; one per stored transfer */
    unsigned stored;           /* bit p: renderers[p] exists */
    int first;                 /* a stored policy (owner of the offscreen target) */
    prt_env_loader envs;
    int shown_env;
    prt_camera home_camera;    /* the start view, used exactly while unchanged */

    prt_gpu_image color;       /* offscreen float frame */
    prt_render_target target;
    prt_gpu_buffer readback;

    prt_display display;

    frame_slot frames[FRAMES_IN_FLIGHT];
    /* Per swapchain image (a present may still wait on one after its frame
     * slot's fence has signalled): created once, up to the largest count. */
    VkSemaphore rendered[PRT_WINDOW_MAX_IMAGES];
    int screenshot_number;
    /* What each renderer's relight outputs were last computed for: while
     * only the camera, weights or exposure change, a frame records the
     * raster pass alone (PRT_RENDER_RASTER). */
    struct {
        bool valid;
        int env;
        double env_rot[9], obj_rot[9];
    } relit[3];
    long relights;
} viewer;

/* ---- Swapchain-sized resources ----------------------------------------- */

static void destroy_sized(viewer *v)
{
    prt_render_target_destroy(&v->renderers[v->first], &v->target);
    prt_gpu_image_destroy(&v->gpu, &v->color);
    prt_gpu_buffer_destroy(&v->gpu, &v->readback);
}

/* After a resize, OUT_OF_DATE, SUBOPTIMAL or a vsync switch: waits for the
 * device, new swapchain, and (when the size changed) a new offscreen target.
 * One offscreen target serves every renderer: their render passes are
 * identical, hence compatible with its framebuffer. */
static bool recreate(viewer *v, bool vsync, prt_error *err)
{
    if (!VK_CHECK(vkDeviceWaitIdle(v->gpu.device)))
        return false;
    VkExtent2D old = v->win.extent;
    prt_display_destroy_framebuffers(&v->display);
    if (!prt_window_swapchain(&v->win, &v->gpu, vsync, err))
        return false;
    VkExtent2D e = v->win.extent;
    if (!e.width)
        return true; /* minimised: nothing to draw into */
    if (e.width != old.width || e.height != old.height || !v->color.image) {
        destroy_sized(v);
        prt_renderer *r = &v->renderers[v->first];
        if (!prt_gpu_image_create(&v->gpu, e.width, e.height, VK_FORMAT_R32G32B32A32_SFLOAT,
                                  VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                                      VK_IMAGE_USAGE_SAMPLED_BIT,
                                  VK_IMAGE_ASPECT_COLOR_BIT, &v->color, err) ||
            !prt_render_target_create(r, v->color.image, v->color.view, e.width, e.height, &v->target, err) ||
            !prt_gpu_buffer_create(&v->gpu, 16ull * e.width * e.height, 0, PRT_GPU_HOST_READ, &v->readback, err))
            return false;
    }
    if (!prt_display_attach(&v->display, &v->win, v->color.view, err))
        return false;
    VkSemaphoreCreateInfo sci = {.sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    for (uint32_t i = 0; i < v->win.image_count; i++)
        if (!v->rendered[i] && !VK_CHECK(vkCreateSemaphore(v->gpu.device, &sci, NULL, &v->rendered[i])))
            return false;
    return true;
}

/* ---- Set-up -------------------------------------------------------------- */

static bool create_renderers(viewer *v, prt_error *err)
{
    /* One renderer per stored policy, created up front so that 1 2 3 switch
     * instantly: each holds its own copy of the mesh buffers and of the
     * background image (memory for speed, fine for a demo). */
    v->first = -1;
    for (int p = 0; p < 3; p++) {
        if (!prt_file_find(&v->file, (prt_policy)p))
            continue;
        prt_render_params rp = {.policy = (prt_policy)p};
        if (!prt_renderer_create(&v->renderers[p], &v->gpu, &v->file, &rp, err))
            return prt_fail_in(err, v->p->prt_path);
        if (!prt_renderer_set_env_map(&v->renderers[p], &v->envs.slots[0].image, err))
            return false;
        v->stored |= 1u << p;
        if (v->first < 0)
            v->first = p;
    }
    return true;
}

/* The start camera, exactly as prt render builds it from the same flags. */
static bool start_camera(viewer *v, prt_camera *cam, prt_error *err)
{
    const prt_viewer_params *p = v->p;
    const prt_renderer *r = &v->renderers[v->first];
    return prt_camera_from_flags(cam, p->width, p->height, p->fov, p->have_pos ? p->pos : NULL,
                                 p->have_target ? p->target : NULL, r->bounds_min, r->bounds_max, err);
}

static bool create_frames(viewer *v, prt_error *err)
{
    VkCommandBufferAllocateInfo ai = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO,
                                      .commandPool = v->gpu.pool, .level = VK_COMMAND_BUFFER_LEVEL_PRIMARY,
                                      .commandBufferCount = 1};
    VkFenceCreateInfo fci = {.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO, .flags = VK_FENCE_CREATE_SIGNALED_BIT};
    VkSemaphoreCreateInfo sci = {.sType = VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    for (int i = 0; i < FRAMES_IN_FLIGHT; i++)
        if (!VK_CHECK(vkAllocateCommandBuffers(v->gpu.device, &ai, &v->frames[i].cmd)) ||
            !VK_CHECK(vkCreateFence(v->gpu.device, &fci, NULL, &v->frames[i].fence)) ||
            !VK_CHECK(vkCreateSemaphore(v->gpu.device, &sci, NULL, &v->frames[i].acquired)))
            return false;
    return true;
}

static void destroy_all(viewer *v)
{
    if (v->gpu.device) {
        vkDeviceWaitIdle(v->gpu.device);
        VkDevice dev = v->gpu.device;
        if (v->first >= 0)
            destroy_sized(v);
        prt_display_destroy(&v->display);
        for (int i = 0; i < FRAMES_IN_FLIGHT; i++) {
            if (v->frames[i].fence)
                vkDestroyFence(dev, v->frames[i].fence, NULL);
            if (v->frames[i].acquired)
                vkDestroySemaphore(dev, v->frames[i].acquired, NULL);
            if (v->frames[i].cmd)
                vkFreeCommandBuffers(dev, v->gpu.pool, 1, &v->frames[i].cmd);
        }
        for (int i = 0; i < PRT_WINDOW_MAX_IMAGES; i++)
            if (v->rendered[i])
                vkDestroySemaphore(dev, v->rendered[i], NULL);
        for (int p = 0; p < 3; p++)
            prt_renderer_destroy(&v->renderers[p]);
        prt_window_swapchain_destroy(&v->win);
    }
    prt_gpu_destroy(&v->gpu);
    prt_window_close(&v->win);
    prt_env_loader_stop(&v->envs);
    prt_file_free(&v->file);
}

/* ---- Per frame ----------------------------------------------------------- */

static bool write_screenshot(viewer *v, const char *path, prt_error *err)
{
    prt_image img = {0};
    uint32_t w = v->target.width, h = v->target.height;
    if (!prt_image_create(&img, (int)w, (int)h, 4, err))
        return false;
    VkMappedMemoryRange range = {.sType = VK_STRUCTURE_TYPE_MAPPED_MEMORY_RANGE, .memory = v->readback.memory,
                                 .size = VK_WHOLE_SIZE};
    vkInvalidateMappedMemoryRanges(v->gpu.device, 1, &range);
    memcpy(img.pixels, v->readback.mapped, 16ull * w * h);
    bool ok = prt_image_write(path, &img, err); /* temp file + rename */
    prt_image_free(&img);
    if (ok)
        fprintf(stderr, "prt: view: wrote %s (%ux%u)\n", path, w, h);
    return ok;
}

/* P: the next unused prt-view-NNN.exr in the working directory. */
static void next_screenshot_path(viewer *v, char *path, size_t n)
{
    do
        snprintf(path, n, "prt-view-%03d.exr", v->screenshot_number++);
    while (prt_file_exists(path) && v->screenshot_number < 100000);
}

/* Shows the environment the state asks for once it is loaded. Interactive:
 * never waits (the previous map stays until then); scripted: waits, so that
 * a key sequence always gives the same images. The background image upload
 * (prt_renderer_set_env_map) waits for the device: a short stall on a
 * switch only. */
static bool switch_env(viewer *v, bool scripted, prt_error *err)
{
    int want = v->state.env_index;
    if (want == v->shown_env)
        return true;
    prt_env_status st = scripted ? prt_env_loader_wait(&v->envs, want) : prt_env_loader_status(&v->envs, want);
    prt_env_slot *slot = &v->envs.slots[want];
    if (st == PRT_ENV_PENDING)
        return true;
    if (st == PRT_ENV_FAILED) {
        if (scripted)
            return prt_fail(err, "%s", slot->err.message);
        if (!slot->reported)
            fprintf(stderr, "prt: view: %s (keeping %s)\n", slot->err.message, v->envs.slots[v->shown_env].name);
        slot->reported = true;
        return true;
    }
    for (int p = 0; p < 3; p++)
        if ((v->stored >> p & 1u) && !prt_renderer_set_env_map(&v->renderers[p], &slot->image, err))
            return false;
    v->shown_env = want;
    return true;
}

static void current_view(viewer *v, prt_render_view *view)
{
    const prt_view_state *s = &v->state;
    memset(view, 0, sizeof *view);
    /* While the orbit is where it started, the start camera itself (not its
     * round trip through yaw, pitch and distance), so that an unmoved view
     * matches prt render bit for bit. */
    bool home = s->yaw_deg == s->home_yaw && s->pitch_deg == s->home_pitch && s->distance == s->home_distance &&
                memcmp(s->target, s->home_target, sizeof s->target) == 0;
    view->camera = v->home_camera;
    if (!home)
        prt_view_state_camera(s, &view->camera);
    view->camera.width = (int)v->win.extent.width;
    view->camera.height = (int)v->win.extent.height;
    prt_camera_update(&view->camera);
    memcpy(view->env_rotation, s->env_rot, sizeof s->env_rot);
    memcpy(view->object_rotation, s->object_rot, sizeof s->object_rot);
    view->env_coeffs = v->envs.slots[v->shown_env].coeffs;
    view->weighted = true;
    view->diffuse_weight = (float)s->diffuse_weight;
    view->glossy_weight = s->glossy_on ? (float)s->glossy_weight : 0.0f;
}

static void image_barrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                          VkPipelineStageFlags src, VkAccessFlags src_access, VkPipelineStageFlags dst,
                          VkAccessFlags dst_access)
{
    VkImageMemoryBarrier b = {.sType = VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER, .srcAccessMask = src_access,
                              .dstAccessMask = dst_access, .oldLayout = from, .newLayout = to,
                              .srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED,
                              .dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED, .image = image,
                              .subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}};
    vkCmdPipelineBarrier(cmd, src, dst, 0, 0, NULL, 0, NULL, 1, &b);
}

static bool record_frame(viewer *v, VkCommandBuffer cmd, uint32_t image, bool readback, prt_error *err)
{
    VkCommandBufferBeginInfo bi = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
                                   .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT};
    if (!VK_CHECK(vkResetCommandBuffer(cmd, 0)) || !VK_CHECK(vkBeginCommandBuffer(cmd, &bi)))
        return false;
    /* The previous frame's display pass read the float frame in its fragment
     * shader; the renderer's pass is about to overwrite it (write after read:
     * an execution dependency into the stage of its layout transition). */
    VkMemoryBarrier war = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                         0, 1, &war, 0, NULL, 0, NULL);
    prt_render_view view;
    current_view(v, &view);
    int pi = v->state.policy_index;
    if (v->relit[pi].valid && v->relit[pi].env == v->shown_env &&
        memcmp(v->relit[pi].env_rot, view.env_rotation, sizeof view.env_rotation) == 0 &&
        memcmp(v->relit[pi].obj_rot, view.object_rotation, sizeof view.object_rotation) == 0) {
        view.passes = PRT_RENDER_RASTER;
    } else {
        v->relit[pi].valid = true;
        v->relit[pi].env = v->shown_env;
        memcpy(v->relit[pi].env_rot, view.env_rotation, sizeof view.env_rotation);
        memcpy(v->relit[pi].obj_rot, view.object_rotation, sizeof view.object_rotation);
        v->relights++;
    }
    if (!prt_renderer_record(&v->renderers[pi], cmd, &v->target, &view, err))
        return false;
    /* The renderer leaves the frame in TRANSFER_SRC_OPTIMAL (its default,
     * the layout prt render reads back from). */
    if (readback) {
        VkBufferImageCopy region = {.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1},
                                    .imageExtent = {v->target.width, v->target.height, 1}};
        vkCmdCopyImageToBuffer(cmd, v->color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, v->readback.buffer, 1,
                               &region);
        VkMemoryBarrier host = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER,
                                .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT, .dstAccessMask = VK_ACCESS_HOST_READ_BIT};
        vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 1, &host, 0, NULL, 0,
                             NULL);
    }
    image_barrier(cmd, v->color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                  VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                  VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                  VK_ACCESS_SHADER_READ_BIT);
    prt_display_record(&v->display, cmd, image, v->win.extent, (float)exp2(v->state.exposure_ev));
    return VK_CHECK(vkEndCommandBuffer(cmd));
}

static void update_title(viewer *v, double frame_ms)
{
    char title[512];
    const prt_transfer *t = prt_file_find(&v->file, (prt_policy)v->state.policy_index);
    const char *pending = v->state.env_index != v->shown_env ? " (loading next)" : "";
    char weights[64] = "";
    if (!v->state.glossy_on || v->state.diffuse_weight != 1 || v->state.glossy_weight != 1)
        snprintf(weights, sizeof weights, " | weights %.1f/%.1f%s", v->state.diffuse_weight, v->state.glossy_weight,
                 v->state.glossy_on ? "" : " glossy off");
    snprintf(title, sizeof title, "prt view | %.2f ms (%.0f fps) | order %d | %s | %s%s | EV %+.1f%s | vsync %s",
             frame_ms, frame_ms > 0 ? 1000.0 / frame_ms : 0.0, t ? t->order : 0,
             prt_policy_name((prt_policy)v->state.policy_index), v->envs.slots[v->shown_env].name, pending,
             v->state.exposure_ev, weights, v->win.vsync ? "on" : "off");
    prt_window_set_title(&v->win, title);
}

static int default_policy(unsigned stored)
{
    for (int p = 2; p >= 0; p--) /* interreflected, shadowed, unshadowed */
        if (stored >> p & 1u)
            return p;
    return -1;
}

bool prt_viewer_run(const prt_viewer_params *p, prt_error *err)
{
    static prt_key keys[PRT_VIEW_MAX_KEYS];
    static bool shifts[PRT_VIEW_MAX_KEYS];
    int key_count = 0;
    if (p->keys && !prt_view_parse_keys(p->keys, keys, shifts, PRT_VIEW_MAX_KEYS, &key_count, err))
        return false;
    if (p->frames > 0 && key_count > p->frames)
        return prt_fail(err, "view: --keys has %d keys but --frames is %d (one key a frame)", key_count, p->frames);
    viewer v;
    memset(&v, 0, sizeof v);
    v.p = p;
    v.first = -1;
    bool ok = false;
    long frames = 0;
    double started = 0, last_title = 0, window_sum = 0;
    int window_frames = 0;
    double total_ms = 0;

    if (!prt_file_read(p->prt_path, &v.file, err))
        goto done;
    int order = 0;
    for (uint32_t i = 0; i < v.file.transfer_count; i++)
        order = v.file.transfers[i].order > order ? v.file.transfers[i].order : order;
    if (v.file.transfer_count == 0) {
        prt_fail(err, "%s: holds no transfer", p->prt_path);
        goto done;
    }
    if (order > PRT_GPU_MAX_ORDER) {
        prt_fail(err, "%s: order %d; the renderer supports orders up to %d", p->prt_path, order, PRT_GPU_MAX_ORDER);
        goto done;
    }
    if (p->policy >= 0 && !prt_file_find(&v.file, (prt_policy)p->policy)) {
        prt_fail(err, "%s: has no %s transfer (bake it with --policy %s)", p->prt_path,
                 prt_policy_name((prt_policy)p->policy), prt_policy_name((prt_policy)p->policy));
        goto done;
    }
    /* The window first: without a display there is nothing to do, and the
     * device must be chosen for its surface. */
    if (!prt_window_open(&v.win, p->width, p->height, "prt view", &v.state, err))
        goto done;
    /* Every map is projected at the largest stored order; a renderer of a
     * lower order reads the leading coefficients. */
    if (!prt_env_loader_start(&v.envs, p->env_paths, p->env_count, order, err))
        goto done;
    prt_gpu_params gp = {.device = p->device};
    prt_window_gpu_params(&v.win, &gp);
    if (!prt_gpu_create(&v.gpu, &gp, err)) {
        if (v.win.surface_result != VK_SUCCESS)
            prt_fail(err, "view: no display: glfwCreateWindowSurface: %s", prt_vk_result_name(v.win.surface_result));
        goto done;
    }
    if (!create_renderers(&v, err) || !start_camera(&v, &v.home_camera, err) ||
        !prt_display_create(&v.display, &v.gpu, err) || !create_frames(&v, err))
        goto done;
    prt_view_state_init(&v.state, &v.home_camera, p->env_count, 3);
    prt_view_state_set_policies(&v.state, v.stored, p->policy >= 0 ? p->policy : default_policy(v.stored));
    memcpy(v.state.env_rot, p->env_rotation, sizeof v.state.env_rot);
    memcpy(v.state.home_env_rot, p->env_rotation, sizeof v.state.env_rot);
    memcpy(v.state.object_rot, p->object_rotation, sizeof v.state.object_rot);
    memcpy(v.state.home_object_rot, p->object_rotation, sizeof v.state.object_rot);
    v.state.vsync = !p->no_vsync;
    if (!recreate(&v, v.state.vsync, err))
        goto done;
    v.state.vsync = v.win.vsync;
    if (v.win.extent.width && ((int)v.win.extent.width != p->width || (int)v.win.extent.height != p->height))
        fprintf(stderr, "prt: view: the window is %ux%u, not the %dx%d asked for\n", v.win.extent.width,
                v.win.extent.height, p->width, p->height);

    started = last_title = prt_now_seconds();
    double prev = started;
    uint32_t slot = 0;
    long keys_applied = 0;
    for (;;) {
        prt_window_poll();
        if (v.state.quit || prt_window_should_close(&v.win))
            break;
        bool last = p->frames > 0 && frames + 1 >= p->frames;
        /* Key k goes with frame k, once (an iteration that draws nothing,
         * e.g. after OUT_OF_DATE, does not take another key). */
        bool scripted = frames < key_count;
        if (scripted && keys_applied == frames) {
            prt_view_key(&v.state, keys[frames], shifts[frames]);
            keys_applied++;
        }
        if (!switch_env(&v, scripted, err))
            goto done;
        if (v.win.resized || v.state.vsync != v.win.vsync || !v.win.extent.width) {
            /* A vsync request the surface cannot honour (no MAILBOX or
             * IMMEDIATE) comes back as FIFO: accept it, don't retry. */
            bool want = v.state.vsync;
            if (!recreate(&v, want, err))
                goto done;
            v.state.vsync = v.win.vsync;
            if (!v.win.extent.width) { /* minimised: wait, render nothing */
                prt_window_wait();
                prev = prt_now_seconds();
                continue;
            }
        }
        if (prt_window_iconified(&v.win)) { /* X11 keeps the size when iconified */
            prt_window_wait();
            prev = prt_now_seconds();
            continue;
        }
        frame_slot *fs = &v.frames[slot];
        if (!VK_CHECK(vkWaitForFences(v.gpu.device, 1, &fs->fence, VK_TRUE, UINT64_MAX)))
            goto done;
        uint32_t image;
        VkResult r = vkAcquireNextImageKHR(v.gpu.device, v.win.swapchain, UINT64_MAX, fs->acquired, VK_NULL_HANDLE,
                                           &image);
        if (r == VK_ERROR_OUT_OF_DATE_KHR) {
            v.win.resized = true; /* no image, semaphore untouched: redo this frame */
            continue;
        }
        if (r != VK_SUBOPTIMAL_KHR && !VK_CHECK(r))
            goto done;
        bool suboptimal = r == VK_SUBOPTIMAL_KHR;
        int requests = v.state.screenshot_requests;
        bool readback = requests > 0 || (last && p->screenshot);
        if (!VK_CHECK(vkResetFences(v.gpu.device, 1, &fs->fence)) || !record_frame(&v, fs->cmd, image, readback, err))
            goto done;
        VkPipelineStageFlags wait_stage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
        VkSubmitInfo si = {.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO, .waitSemaphoreCount = 1,
                           .pWaitSemaphores = &fs->acquired, .pWaitDstStageMask = &wait_stage,
                           .commandBufferCount = 1, .pCommandBuffers = &fs->cmd, .signalSemaphoreCount = 1,
                           .pSignalSemaphores = &v.rendered[image]};
        if (!VK_CHECK(vkQueueSubmit(v.gpu.queue, 1, &si, fs->fence)))
            goto done;
        VkPresentInfoKHR pi = {.sType = VK_STRUCTURE_TYPE_PRESENT_INFO_KHR, .waitSemaphoreCount = 1,
                               .pWaitSemaphores = &v.rendered[image], .swapchainCount = 1,
                               .pSwapchains = &v.win.swapchain, .pImageIndices = &image};
        r = vkQueuePresentKHR(v.gpu.queue, &pi);
        if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR || suboptimal)
            v.win.resized = true;
        else if (!VK_CHECK(r))
            goto done;
        if (readback) { /* wait for this frame only: a screenshot may stall */
            if (!VK_CHECK(vkWaitForFences(v.gpu.device, 1, &fs->fence, VK_TRUE, UINT64_MAX)))
                goto done;
            for (int k = 0; k < requests; k++) {
                char path[64];
                next_screenshot_path(&v, path, sizeof path);
                if (!write_screenshot(&v, path, err))
                    goto done;
            }
            v.state.screenshot_requests -= requests;
            if (last && p->screenshot && !write_screenshot(&v, p->screenshot, err))
                goto done;
        }
        slot = (slot + 1) % FRAMES_IN_FLIGHT;
        frames++;
        double now = prt_now_seconds();
        window_sum += now - prev;
        total_ms += (now - prev) * 1e3;
        window_frames++;
        prev = now;
        if (now - last_title >= TITLE_SECONDS) {
            update_title(&v, window_sum * 1e3 / window_frames);
            last_title = now;
            window_sum = 0;
            window_frames = 0;
        }
        if (last)
            break;
    }
    if (frames > 0)
        printf("prt view: %ld frames (%ld relit) at %ux%u, %.2f ms a frame (%.1f fps), vsync %s\n", frames,
               v.relights, v.win.extent.width, v.win.extent.height, total_ms / frames, 1000.0 * frames / total_ms,
               v.win.vsync ? "on" : "off");
    if (p->screenshot && frames < p->frames) /* closed early: the last frame shown */
        fprintf(stderr, "prt: view: closed after %ld of %d frames; no screenshot written\n", frames, p->frames);
    ok = true;
done:
    destroy_all(&v);
    if (ok && v.gpu.validation_messages > 0)
        ok = prt_fail(err, "%d Vulkan validation messages (see above)", v.gpu.validation_messages);
    return ok;
}
