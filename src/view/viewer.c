/* prt view's frame loop (viewer.h).
 *
 * Each frame: poll input (or take the next scripted key), build the panel
 * (overlay.h; it edits the same state as the keys), apply switches (vsync:
 * new swapchain; policy: another prt_renderer; environment: a map the
 * background loader has finished), wait for this frame slot's fence, read
 * its timings, acquire a swapchain image, record
 *     the relight, then the raster pass (prt_renderer_record, as prt
 *     render; recorded apart so that timestamps can sit between them) into
 *     the offscreen RGBA32F target,
 *     [a copy of it into the read-back buffer when a screenshot is due],
 *     the display pass (exposure, sRGB) into the swapchain image, with the
 *     panel drawn over it,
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
#include <sys/stat.h>

#include "core/timer.h"
#include "prtfile/prtfile.h"
#include "render/renderer.h"
#include "sh/sh.h"
#include "view/capture.h"
#include "view/display.h"
#include "view/envload.h"
#include "view/overlay.h"
#include "view/timing.h"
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
    uint64_t file_bytes;
    prt_gpu gpu;
    prt_window win;
    prt_view_state state;
    prt_renderer renderers[PRT_POLICY_COUNT]; /* by prt_policy; one per stored transfer */
    unsigned stored;           /* bit p: renderers[p] exists */
    int first;                 /* a stored policy (owner of the offscreen target) */
    prt_env_loader envs;
    int shown_env;
    prt_camera home_camera;    /* the start view, used exactly while unchanged */
    /* The shown map's coefficients with the SH window applied at the
     * current renderer's order: what the renderer lights with. */
    double light[3 * PRT_GPU_MAX_COEFFS];

    prt_gpu_image color;       /* offscreen float frame */
    prt_render_target target;
    prt_gpu_buffer readback;
    prt_gpu_buffer window_readback; /* --window-png: the swapchain image */

    prt_display display;
    prt_overlay overlay;       /* the panel; overlay.ui is NULL with --no-ui */
    prt_timing timing;

    frame_slot frames[FRAMES_IN_FLIGHT];
    /* Per swapchain image (a present may still wait on one after its frame
     * slot's fence has signalled): created once, up to the largest count. */
    VkSemaphore rendered[PRT_WINDOW_MAX_IMAGES];
    int screenshot_number;
    char last_screenshot[64];
    /* What each renderer's relight outputs were last computed for: while
     * only the camera, weights or exposure change, a frame records the
     * raster pass alone (PRT_RENDER_RASTER). */
    struct {
        bool valid;
        int env, window;
        double env_rot[9], obj_rot[9];
    } relit[PRT_POLICY_COUNT];
    long relights;
} viewer;

/* ---- Swapchain-sized resources ----------------------------------------- */

static void destroy_sized(viewer *v)
{
    prt_render_target_destroy(&v->renderers[v->first], &v->target);
    prt_gpu_image_destroy(&v->gpu, &v->color);
    prt_gpu_buffer_destroy(&v->gpu, &v->readback);
    prt_gpu_buffer_destroy(&v->gpu, &v->window_readback);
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
            !prt_gpu_buffer_create(&v->gpu, 16ull * e.width * e.height, 0, PRT_GPU_HOST_READ, &v->readback, err) ||
            (v->p->window_png && !prt_gpu_buffer_create(&v->gpu, 4ull * e.width * e.height, 0, PRT_GPU_HOST_READ,
                                                        &v->window_readback, err)))
            return false;
    }
    if (!prt_display_attach(&v->display, &v->win, v->color.view, err) ||
        (v->overlay.ui && !prt_overlay_attach(&v->overlay, &v->display, &v->win, err)))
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
    /* One renderer per stored policy, created up front so that 1 2 3 4 switch
     * instantly: each holds its own copy of the mesh buffers and of the
     * background image (memory for speed, fine for a demo). */
    v->first = -1;
    for (int p = 0; p < PRT_POLICY_COUNT; p++) {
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
        v->win.ui = NULL;
        prt_overlay_destroy(&v->overlay); /* before the window: ImGui unhooks its input */
        prt_timing_destroy(&v->timing);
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
        for (int p = 0; p < PRT_POLICY_COUNT; p++)
            prt_renderer_destroy(&v->renderers[p]);
        prt_window_swapchain_destroy(&v->win);
    }
    prt_gpu_destroy(&v->gpu);
    prt_window_close(&v->win);
    prt_env_loader_stop(&v->envs);
    prt_file_free(&v->file);
}

/* ---- Per frame ----------------------------------------------------------- */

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
    for (int p = 0; p < PRT_POLICY_COUNT; p++)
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
    /* The SH window tapers the light at the order of the renderer that
     * uses it; none leaves the coefficients exactly as projected. */
    int order = v->renderers[s->policy_index].order;
    memcpy(v->light, v->envs.slots[v->shown_env].coeffs, sizeof v->light);
    if (s->sh_window != PRT_SH_WINDOW_NONE)
        prt_sh_apply_window((prt_sh_window)s->sh_window, order, v->light, 3);
    view->env_coeffs = v->light;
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

/* Whether renderer pi's relight outputs are stale for this view (and
 * marks them current). */
static bool needs_relight(viewer *v, int pi, const prt_render_view *view)
{
    bool same = v->relit[pi].valid && v->relit[pi].env == v->shown_env && v->relit[pi].window == v->state.sh_window &&
                memcmp(v->relit[pi].env_rot, view->env_rotation, sizeof view->env_rotation) == 0 &&
                memcmp(v->relit[pi].obj_rot, view->object_rotation, sizeof view->object_rotation) == 0;
    if (same && !v->state.always_relight)
        return false;
    v->relit[pi].valid = true;
    v->relit[pi].env = v->shown_env;
    v->relit[pi].window = v->state.sh_window;
    memcpy(v->relit[pi].env_rot, view->env_rotation, sizeof view->env_rotation);
    memcpy(v->relit[pi].obj_rot, view->object_rotation, sizeof view->object_rotation);
    v->relights++;
    return true;
}

static bool record_frame(viewer *v, int slot, uint32_t image, bool readback, bool capture, prt_error *err)
{
    VkCommandBuffer cmd = v->frames[slot].cmd;
    VkCommandBufferBeginInfo bi = {.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO,
                                   .flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT};
    if (!VK_CHECK(vkResetCommandBuffer(cmd, 0)) || !VK_CHECK(vkBeginCommandBuffer(cmd, &bi)))
        return false;
    prt_timing_mark(&v->timing, cmd, slot, PRT_TIMING_START);
    /* The previous frame's display pass read the float frame in its fragment
     * shader; the renderer's pass is about to overwrite it (write after read:
     * an execution dependency into the stage of its layout transition). */
    VkMemoryBarrier war = {.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                         0, 1, &war, 0, NULL, 0, NULL);
    prt_render_view view;
    current_view(v, &view);
    prt_renderer *r = &v->renderers[v->state.policy_index];
    if (needs_relight(v, v->state.policy_index, &view)) {
        view.passes = PRT_RENDER_RELIGHT;
        if (!prt_renderer_record(r, cmd, &v->target, &view, err))
            return false;
    }
    prt_timing_mark(&v->timing, cmd, slot, PRT_TIMING_RELIT);
    view.passes = PRT_RENDER_RASTER;
    if (!prt_renderer_record(r, cmd, &v->target, &view, err))
        return false;
    prt_timing_mark(&v->timing, cmd, slot, PRT_TIMING_RASTERED);
    /* The renderer leaves the frame in TRANSFER_SRC_OPTIMAL (its default,
     * the layout prt render reads back from). */
    if (readback)
        prt_capture_record(cmd, v->color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, v->target.width,
                           v->target.height, v->readback.buffer);
    image_barrier(cmd, v->color.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                  VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                  VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                  VK_ACCESS_SHADER_READ_BIT);
    if (v->overlay.ui)
        prt_overlay_record_upload(&v->overlay, cmd, slot);
    float exposure = (float)exp2(v->state.exposure_ev);
    prt_display_begin(&v->display, cmd, image, v->win.extent, exposure);
    if (v->overlay.ui && !prt_overlay_record(&v->overlay, cmd, v->win.extent, exposure, err))
        return false;
    prt_display_end(cmd);
    prt_timing_mark(&v->timing, cmd, slot, PRT_TIMING_DISPLAYED);
    if (capture)
        prt_capture_record(cmd, v->win.images[image], VK_IMAGE_LAYOUT_PRESENT_SRC_KHR, v->win.extent.width,
                           v->win.extent.height, v->window_readback.buffer);
    return VK_CHECK(vkEndCommandBuffer(cmd));
}

static void update_title(viewer *v, double frame_ms)
{
    char title[512];
    const prt_transfer *t = prt_file_find(&v->file, (prt_policy)v->state.policy_index);
    const char *pending = v->state.env_index != v->shown_env ? " (loading next)" : "";
    char weights[64] = "", window[32] = "";
    if (!v->state.glossy_on || v->state.diffuse_weight != 1 || v->state.glossy_weight != 1)
        snprintf(weights, sizeof weights, " | weights %.1f/%.1f%s", v->state.diffuse_weight, v->state.glossy_weight,
                 v->state.glossy_on ? "" : " glossy off");
    if (v->state.sh_window != PRT_SH_WINDOW_NONE)
        snprintf(window, sizeof window, " | %s", prt_sh_window_name((prt_sh_window)v->state.sh_window));
    snprintf(title, sizeof title, "prt view | %.2f ms (%.0f fps) | order %d%s | %s | %s%s | EV %+.1f%s | vsync %s",
             frame_ms, frame_ms > 0 ? 1000.0 / frame_ms : 0.0, t ? t->order : 0, window,
             prt_policy_name((prt_policy)v->state.policy_index), v->envs.slots[v->shown_env].name, pending,
             v->state.exposure_ev, weights, v->win.vsync ? "on" : "off");
    prt_window_set_title(&v->win, title);
}

/* The panel, built before the frame is recorded (it edits the state). */
static bool build_panel(viewer *v, prt_error *err)
{
    prt_panel_model m = {.file = &v->file, .path = v->p->prt_path, .file_bytes = v->file_bytes,
                         .stored = v->stored, .order = v->renderers[v->state.policy_index].order,
                         .envs = &v->envs, .shown_env = v->shown_env, .timing = &v->timing,
                         .width = v->win.extent.width, .height = v->win.extent.height,
                         .last_screenshot = v->last_screenshot};
    return prt_overlay_frame(&v->overlay, &v->win, &v->display, &m, &v->state, err);
}

/* Writes what a frame read back: P / panel screenshots, --screenshot and
 * --window-png (the frame's fence has signalled). */
static bool write_captures(viewer *v, int requests, bool last, prt_error *err)
{
    for (int k = 0; k < requests; k++) {
        prt_capture_next_path(&v->screenshot_number, v->last_screenshot, sizeof v->last_screenshot);
        if (!prt_capture_write_frame(&v->gpu, &v->readback, v->target.width, v->target.height, v->last_screenshot,
                                     err))
            return false;
    }
    v->state.screenshot_requests -= requests;
    const prt_viewer_params *p = v->p;
    if (last && p->screenshot &&
        !prt_capture_write_frame(&v->gpu, &v->readback, v->target.width, v->target.height, p->screenshot, err))
        return false;
    if (last && p->window_png &&
        !prt_capture_write_window(&v->gpu, &v->window_readback, v->win.format, v->win.extent.width,
                                  v->win.extent.height, p->window_png, err))
        return false;
    return true;
}

static int default_policy(unsigned stored)
{
    for (int p = PRT_POLICY_COUNT - 1; p >= 0; p--) /* the most complete first */
        if (stored >> p & 1u)
            return p;
    return -1;
}

/* Everything up to the first frame: file, window, loader, device,
 * renderers, display, panel, swapchain. */
static bool open_viewer(viewer *v, prt_error *err)
{
    const prt_viewer_params *p = v->p;
    if (!prt_file_read(p->prt_path, &v->file, err))
        return false;
    struct stat st;
    v->file_bytes = stat(p->prt_path, &st) == 0 ? (uint64_t)st.st_size : 0;
    int order = 0;
    for (uint32_t i = 0; i < v->file.transfer_count; i++)
        order = v->file.transfers[i].order > order ? v->file.transfers[i].order : order;
    if (v->file.transfer_count == 0)
        return prt_fail(err, "%s: holds no transfer", p->prt_path);
    if (order > PRT_GPU_MAX_ORDER)
        return prt_fail(err, "%s: order %d; the renderer supports orders up to %d", p->prt_path, order,
                        PRT_GPU_MAX_ORDER);
    if (p->policy >= 0 && !prt_file_find(&v->file, (prt_policy)p->policy))
        return prt_fail(err, "%s: has no %s transfer (bake it with --policy %s)", p->prt_path,
                        prt_policy_name((prt_policy)p->policy), prt_policy_name((prt_policy)p->policy));
    /* The window first: without a display there is nothing to do, and the
     * device must be chosen for its surface. */
    if (!prt_window_open(&v->win, p->width, p->height, "prt view", &v->state, err))
        return false;
    v->win.prefer_unorm = !p->no_ui;
    /* Every map is projected at the largest stored order; a renderer of a
     * lower order reads the leading coefficients. */
    if (!prt_env_loader_start(&v->envs, p->env_paths, p->env_count, order, err))
        return false;
    prt_gpu_params gp = {.device = p->device};
    prt_window_gpu_params(&v->win, &gp);
    if (!prt_gpu_create(&v->gpu, &gp, err)) {
        if (v->win.surface_result != VK_SUCCESS)
            prt_fail(err, "view: no display: glfwCreateWindowSurface: %s", prt_vk_result_name(v->win.surface_result));
        return false;
    }
    if (!create_renderers(v, err) || !start_camera(v, &v->home_camera, err) ||
        !prt_display_create(&v->display, &v->gpu, err) || !create_frames(v, err) ||
        !prt_timing_create(&v->timing, &v->gpu, FRAMES_IN_FLIGHT, err))
        return false;
    prt_overlay_params op = {.env_count = p->env_count, .frame_slots = FRAMES_IN_FLIGHT,
                             .scale = (float)p->ui_scale, .script = p->ui_script};
    if (!p->no_ui && !prt_overlay_create(&v->overlay, &v->win, &v->gpu, &op, err))
        return false;
    prt_view_state_init(&v->state, &v->home_camera, p->env_count, 3);
    prt_view_state_set_policies(&v->state, v->stored, p->policy >= 0 ? p->policy : default_policy(v->stored));
    memcpy(v->state.env_rot, p->env_rotation, sizeof v->state.env_rot);
    memcpy(v->state.home_env_rot, p->env_rotation, sizeof v->state.env_rot);
    memcpy(v->state.object_rot, p->object_rotation, sizeof v->state.object_rot);
    memcpy(v->state.home_object_rot, p->object_rotation, sizeof v->state.object_rot);
    v->state.vsync = !p->no_vsync;
    v->state.ui_visible = !p->no_ui && (p->ui_shown || p->frames == 0);
    if (!recreate(v, v->state.vsync, err))
        return false;
    v->state.vsync = v->win.vsync;
    if (p->window_png && !v->win.readable)
        return prt_fail(err, "view: --window-png: this window's swapchain images cannot be read back");
    if (v->win.extent.width && ((int)v->win.extent.width != p->width || (int)v->win.extent.height != p->height))
        fprintf(stderr, "prt: view: the window is %ux%u, not the %dx%d asked for\n", v->win.extent.width,
                v->win.extent.height, p->width, p->height);
    return true;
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
    static viewer v; /* large (the panel's script and state); one viewer per process */
    memset(&v, 0, sizeof v);
    v.p = p;
    v.first = -1;
    bool ok = false;
    long frames = 0;
    double started = 0, last_title = 0, window_sum = 0;
    int window_frames = 0;
    double total_ms = 0;
    if (!open_viewer(&v, err))
        goto done;

    started = last_title = prt_now_seconds();
    double prev = started;
    int slot = 0;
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
        if (v.overlay.ui && v.win.extent.width && !build_panel(&v, err))
            goto done;
        if (!switch_env(&v, scripted || p->frames > 0, err))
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
        if (!VK_CHECK(vkWaitForFences(v.gpu.device, 1, &fs->fence, VK_TRUE, UINT64_MAX)) ||
            !prt_timing_collect(&v.timing, slot, err))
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
        bool capture = last && p->window_png;
        if (!VK_CHECK(vkResetFences(v.gpu.device, 1, &fs->fence)) ||
            !record_frame(&v, slot, image, readback, capture, err))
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
        if (readback || capture) { /* wait for this frame only: a screenshot may stall */
            if (!VK_CHECK(vkWaitForFences(v.gpu.device, 1, &fs->fence, VK_TRUE, UINT64_MAX)) ||
                !write_captures(&v, requests, last, err))
                goto done;
        }
        frames++;
        double now = prt_now_seconds();
        prt_timing_submitted(&v.timing, slot, (now - prev) * 1e3);
        slot = (slot + 1) % FRAMES_IN_FLIGHT;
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
    if (p->frames > 0 && frames >= p->frames && v.overlay.ui && !prt_overlay_script_done(&v.overlay)) {
        prt_fail(err, "view: --ui-script: not finished after %d frames (give more --frames)", p->frames);
        goto done;
    }
    ok = true;
done:
    destroy_all(&v);
    if (ok && v.gpu.validation_messages > 0)
        ok = prt_fail(err, "%d Vulkan validation messages (see above)", v.gpu.validation_messages);
    return ok;
}
