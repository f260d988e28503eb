/* GLFW window, input callbacks and the swapchain (see window.h). */
#include "view/window.h"

#include <stdio.h>
#include <string.h>

#define GLFW_INCLUDE_NONE
#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>

#include "view/ui.h"

/* GLFW reports errors through a callback; keep the last one for our own
 * one-line message instead of letting it print. */
static char glfw_message[256];

static void on_glfw_error(int code, const char *description)
{
    snprintf(glfw_message, sizeof glfw_message, "%s (GLFW error 0x%x)", description ? description : "?", code);
}

static prt_window *self(GLFWwindow *g)
{
    return glfwGetWindowUserPointer(g);
}

static prt_key map_key(int key)
{
    switch (key) {
    case GLFW_KEY_LEFT: return PRT_KEY_LEFT;
    case GLFW_KEY_RIGHT: return PRT_KEY_RIGHT;
    case GLFW_KEY_UP: return PRT_KEY_UP;
    case GLFW_KEY_DOWN: return PRT_KEY_DOWN;
    case GLFW_KEY_N: return PRT_KEY_N;
    case GLFW_KEY_B: return PRT_KEY_B;
    case GLFW_KEY_1: case GLFW_KEY_KP_1: return PRT_KEY_1;
    case GLFW_KEY_2: case GLFW_KEY_KP_2: return PRT_KEY_2;
    case GLFW_KEY_3: case GLFW_KEY_KP_3: return PRT_KEY_3;
    case GLFW_KEY_4: case GLFW_KEY_KP_4: return PRT_KEY_4;
    case GLFW_KEY_G: return PRT_KEY_G;
    case GLFW_KEY_D: return PRT_KEY_D;
    case GLFW_KEY_L: return PRT_KEY_L;
    case GLFW_KEY_E: return PRT_KEY_E;
    case GLFW_KEY_V: return PRT_KEY_V;
    case GLFW_KEY_P: return PRT_KEY_P;
    case GLFW_KEY_R: return PRT_KEY_R;
    case GLFW_KEY_Q: return PRT_KEY_Q;
    case GLFW_KEY_ESCAPE: return PRT_KEY_ESCAPE;
    case GLFW_KEY_W: return PRT_KEY_W;
    case GLFW_KEY_TAB: return PRT_KEY_TAB;
    case GLFW_KEY_F1: return PRT_KEY_F1;
    default: return PRT_KEY_NONE;
    }
}

static void on_key(GLFWwindow *g, int key, int scancode, int action, int mods)
{
    prt_window *w = self(g);
    if (w->ui && prt_ui_wants_text(w->ui)) /* typing a value into the panel */
        return;
    prt_key k = map_key(key);
    /* Auto-repeat only for the rotation keys: holding an arrow spins the
     * environment, holding P should not write a screenshot per repeat. */
    bool repeatable = k == PRT_KEY_LEFT || k == PRT_KEY_RIGHT || k == PRT_KEY_UP || k == PRT_KEY_DOWN;
    if (k != PRT_KEY_NONE && (action == GLFW_PRESS || (action == GLFW_REPEAT && repeatable)))
        prt_view_key(w->state, k, (mods & GLFW_MOD_SHIFT) != 0);
}

static void on_mouse_button(GLFWwindow *g, int button, int action, int mods)
{
    int b = button == GLFW_MOUSE_BUTTON_LEFT ? 0 : button == GLFW_MOUSE_BUTTON_RIGHT ? 1 : -1;
    prt_window *w = self(g);
    /* A press on the panel is the panel's; releases always end our drags. */
    if (b < 0 || (action == GLFW_PRESS && w->ui && prt_ui_wants_mouse(w->ui)))
        return;
    double x, y;
    glfwGetCursorPos(g, &x, &y);
    prt_view_mouse_button(w->state, b, action == GLFW_PRESS, (mods & GLFW_MOD_SHIFT) != 0, x, y);
}

static void on_cursor(GLFWwindow *g, double x, double y)
{
    int w, h;
    glfwGetWindowSize(g, &w, &h);
    prt_view_mouse_move(self(g)->state, x, y, h);
}

static void on_scroll(GLFWwindow *g, double dx, double dy)
{
    prt_window *w = self(g);
    if (!(w->ui && prt_ui_wants_mouse(w->ui)))
        prt_view_scroll(w->state, dy);
}

static void on_content_scale(GLFWwindow *g, float sx, float sy)
{
    self(g)->scale_changed = true;
}

static void on_resize(GLFWwindow *g, int width, int height)
{
    self(g)->resized = true;
}

bool prt_window_open(prt_window *w, int width, int height, const char *title, prt_view_state *state,
                     prt_error *err)
{
    memset(w, 0, sizeof *w);
    w->state = state;
    glfwSetErrorCallback(on_glfw_error);
    glfw_message[0] = '\0';
    if (!glfwInit())
        return prt_fail(err, "view: no display: %s", glfw_message[0] ? glfw_message : "glfwInit failed");
    if (!glfwVulkanSupported()) {
        glfwTerminate();
        return prt_fail(err, "view: no display: GLFW finds no Vulkan loader with surface support (%s)",
                        glfw_message[0] ? glfw_message : "glfwVulkanSupported");
    }
    glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_TRUE);
    w->glfw = glfwCreateWindow(width, height, title, NULL, NULL);
    if (!w->glfw) {
        glfwTerminate();
        return prt_fail(err, "view: no display: cannot create a %dx%d window: %s", width, height,
                        glfw_message[0] ? glfw_message : "glfwCreateWindow failed");
    }
    glfwSetWindowUserPointer(w->glfw, w);
    glfwSetKeyCallback(w->glfw, on_key);
    glfwSetMouseButtonCallback(w->glfw, on_mouse_button);
    glfwSetCursorPosCallback(w->glfw, on_cursor);
    glfwSetScrollCallback(w->glfw, on_scroll);
    glfwSetFramebufferSizeCallback(w->glfw, on_resize);
    glfwSetWindowContentScaleCallback(w->glfw, on_content_scale);
    return true;
}

static bool create_surface(VkInstance instance, void *user, VkSurfaceKHR *surface)
{
    prt_window *w = user;
    w->surface_result = glfwCreateWindowSurface(instance, w->glfw, NULL, surface);
    return w->surface_result == VK_SUCCESS;
}

void prt_window_gpu_params(prt_window *w, prt_gpu_params *params)
{
    uint32_t n = 0;
    const char **exts = glfwGetRequiredInstanceExtensions(&n);
    params->instance_extensions = exts;
    params->instance_extension_count = exts ? n : 0;
    params->create_surface = create_surface;
    params->surface_user = w;
    w->surface_result = VK_SUCCESS;
}

static void destroy_views(prt_window *w)
{
    for (uint32_t i = 0; i < w->image_count; i++)
        if (w->views[i])
            vkDestroyImageView(w->gpu->device, w->views[i], NULL);
    memset(w->views, 0, sizeof w->views);
    memset(w->images, 0, sizeof w->images);
    w->image_count = 0;
}

void prt_window_swapchain_destroy(prt_window *w)
{
    if (!w || !w->gpu || !w->gpu->device)
        return;
    destroy_views(w);
    if (w->swapchain)
        vkDestroySwapchainKHR(w->gpu->device, w->swapchain, NULL);
    w->swapchain = VK_NULL_HANDLE;
    w->extent = (VkExtent2D){0, 0};
}

/* An *_SRGB format if there is one (exact encoding in hardware), else an
 * 8-bit UNORM one (the display pass encodes), else whatever comes first;
 * UNORM first when prefer_unorm (ImGui's colours and blending are sRGB
 * values, as on a UNORM target). */
static VkSurfaceFormatKHR choose_format(const VkSurfaceFormatKHR *f, uint32_t n, bool prefer_unorm, bool *hw_srgb)
{
    static const VkFormat srgb[] = {VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R8G8B8A8_SRGB, VK_FORMAT_A8B8G8R8_SRGB_PACK32};
    static const VkFormat unorm[] = {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM,
                                     VK_FORMAT_A8B8G8R8_UNORM_PACK32};
    for (int pass = 0; pass < 2; pass++) {
        bool want_srgb = (pass == 0) != prefer_unorm;
        for (int k = 0; k < 3; k++)
            for (uint32_t i = 0; i < n; i++)
                if (f[i].format == (want_srgb ? srgb : unorm)[k] &&
                    f[i].colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) {
                    *hw_srgb = want_srgb;
                    return f[i];
                }
    }
    *hw_srgb = false;
    return f[0];
}

static VkPresentModeKHR choose_present_mode(VkPhysicalDevice pd, VkSurfaceKHR surface, bool vsync)
{
    if (vsync)
        return VK_PRESENT_MODE_FIFO_KHR; /* always supported */
    VkPresentModeKHR modes[16];
    uint32_t n = 16;
    if (vkGetPhysicalDeviceSurfacePresentModesKHR(pd, surface, &n, modes) < 0)
        n = 0;
    static const VkPresentModeKHR prefer[] = {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR};
    for (int k = 0; k < 2; k++)
        for (uint32_t i = 0; i < n; i++)
            if (modes[i] == prefer[k])
                return modes[i];
    return VK_PRESENT_MODE_FIFO_KHR;
}

bool prt_window_swapchain(prt_window *w, prt_gpu *gpu, bool vsync, prt_error *err)
{
    w->gpu = gpu;
    w->resized = false;
    VkSurfaceCapabilitiesKHR caps;
    if (!VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(gpu->physical, gpu->surface, &caps)))
        return false;
    VkExtent2D extent = caps.currentExtent;
    if (extent.width == UINT32_MAX) { /* the surface takes the swapchain's size */
        int fw, fh;
        glfwGetFramebufferSize(w->glfw, &fw, &fh);
        extent.width = (uint32_t)(fw > 0 ? fw : 0);
        extent.height = (uint32_t)(fh > 0 ? fh : 0);
        if (extent.width && extent.width < caps.minImageExtent.width)
            extent.width = caps.minImageExtent.width;
        if (extent.height && extent.height < caps.minImageExtent.height)
            extent.height = caps.minImageExtent.height;
        if (extent.width > caps.maxImageExtent.width)
            extent.width = caps.maxImageExtent.width;
        if (extent.height > caps.maxImageExtent.height)
            extent.height = caps.maxImageExtent.height;
    }
    destroy_views(w);
    if (extent.width == 0 || extent.height == 0) { /* minimised */
        if (w->swapchain)
            vkDestroySwapchainKHR(gpu->device, w->swapchain, NULL);
        w->swapchain = VK_NULL_HANDLE;
        w->extent = (VkExtent2D){0, 0};
        return true;
    }

    VkSurfaceFormatKHR formats[64];
    uint32_t nf = 64;
    if (vkGetPhysicalDeviceSurfaceFormatsKHR(gpu->physical, gpu->surface, &nf, formats) < 0 || nf == 0)
        return prt_fail(err, "view: no display: the window surface offers no formats");
    VkSurfaceFormatKHR fmt = choose_format(formats, nf, w->prefer_unorm, &w->hw_srgb);
    w->present_mode = choose_present_mode(gpu->physical, gpu->surface, vsync);
    w->vsync = w->present_mode == VK_PRESENT_MODE_FIFO_KHR;
    /* One image more than the minimum, so that the CPU can record the next
     * frame while one is displayed and one is queued. */
    uint32_t count = caps.minImageCount + 1;
    if (caps.maxImageCount && count > caps.maxImageCount)
        count = caps.maxImageCount;
    if (count > PRT_WINDOW_MAX_IMAGES)
        count = PRT_WINDOW_MAX_IMAGES;
    VkCompositeAlphaFlagBitsKHR alpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
    for (uint32_t b = 1; !(caps.supportedCompositeAlpha & alpha) && b; b <<= 1)
        if (caps.supportedCompositeAlpha & b)
            alpha = (VkCompositeAlphaFlagBitsKHR)b;
    /* Readable where the surface allows it, for --window-png. */
    w->readable = (caps.supportedUsageFlags & VK_IMAGE_USAGE_TRANSFER_SRC_BIT) != 0;
    VkImageUsageFlags usage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | (w->readable ? VK_IMAGE_USAGE_TRANSFER_SRC_BIT : 0);
    VkSwapchainKHR old = w->swapchain;
    VkSwapchainCreateInfoKHR sci = {.sType = VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR,
                                    .surface = gpu->surface, .minImageCount = count,
                                    .imageFormat = fmt.format, .imageColorSpace = fmt.colorSpace,
                                    .imageExtent = extent, .imageArrayLayers = 1,
                                    .imageUsage = usage,
                                    .imageSharingMode = VK_SHARING_MODE_EXCLUSIVE,
                                    .preTransform = caps.currentTransform, .compositeAlpha = alpha,
                                    .presentMode = w->present_mode, .clipped = VK_TRUE, .oldSwapchain = old};
    VkResult r = vkCreateSwapchainKHR(gpu->device, &sci, NULL, &w->swapchain);
    if (old)
        vkDestroySwapchainKHR(gpu->device, old, NULL);
    if (r != VK_SUCCESS) {
        w->swapchain = VK_NULL_HANDLE;
        return VK_CHECK(r);
    }
    w->format = fmt.format;
    w->extent = extent;
    uint32_t n = 0;
    if (!VK_CHECK(vkGetSwapchainImagesKHR(gpu->device, w->swapchain, &n, NULL)))
        return false;
    if (n > PRT_WINDOW_MAX_IMAGES)
        return prt_fail(err, "the swapchain has %u images (at most %d handled)", n, PRT_WINDOW_MAX_IMAGES);
    if (!VK_CHECK(vkGetSwapchainImagesKHR(gpu->device, w->swapchain, &n, w->images)))
        return false;
    w->image_count = n;
    for (uint32_t i = 0; i < n; i++) {
        VkImageViewCreateInfo vci = {.sType = VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO, .image = w->images[i],
                                     .viewType = VK_IMAGE_VIEW_TYPE_2D, .format = w->format,
                                     .subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}};
        if (!VK_CHECK(vkCreateImageView(gpu->device, &vci, NULL, &w->views[i])))
            return false;
    }
    return true;
}

void prt_window_close(prt_window *w)
{
    if (!w)
        return;
    if (w->glfw) {
        glfwDestroyWindow(w->glfw);
        glfwTerminate();
    }
    w->glfw = NULL;
}

void prt_window_set_title(prt_window *w, const char *title)
{
    glfwSetWindowTitle(w->glfw, title);
}

float prt_window_content_scale(prt_window *w)
{
    float sx = 1, sy = 1;
    glfwGetWindowContentScale(w->glfw, &sx, &sy);
    return sx > sy ? sx : sy;
}

void prt_window_framebuffer_size(prt_window *w, int *width, int *height)
{
    glfwGetFramebufferSize(w->glfw, width, height);
}

bool prt_window_iconified(prt_window *w)
{
    return glfwGetWindowAttrib(w->glfw, GLFW_ICONIFIED) != 0;
}

bool prt_window_should_close(prt_window *w)
{
    return glfwWindowShouldClose(w->glfw);
}

void prt_window_poll(void)
{
    glfwPollEvents();
}

void prt_window_wait(void)
{
    glfwWaitEvents();
}
