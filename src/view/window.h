/* prt view's window: GLFW (no client API) for input, and the Vulkan
 * swapchain on its surface. The only file that talks to GLFW, so that the
 * interaction state (controls.h) and the frame loop (viewer.c) stay testable
 * and readable.
 *
 * Order of use: prt_window_open (GLFW, window; fails with "no display: ..."
 * when there is none), prt_gpu_create with prt_window_gpu_params (so the
 * device is chosen for its ability to present to this window), then
 * prt_window_swapchain (again after a resize, OUT_OF_DATE, SUBOPTIMAL or a
 * vsync switch). Teardown: prt_window_swapchain_destroy, prt_gpu_destroy
 * (which owns and destroys the surface), prt_window_close: the native window
 * must outlive the surface made on it. */
#ifndef PRT_VIEW_WINDOW_H
#define PRT_VIEW_WINDOW_H

#include <stdbool.h>
#include <stdint.h>

#include <vulkan/vulkan.h>

#include "core/error.h"
#include "gpu/gpu.h"
#include "view/controls.h"

#define PRT_WINDOW_MAX_IMAGES 8

typedef struct GLFWwindow GLFWwindow;
typedef struct prt_ui prt_ui;

typedef struct prt_window {
    GLFWwindow *glfw;
    prt_view_state *state;   /* input callbacks drive it; not owned */
    prt_ui *ui;              /* the panel, or NULL: input it takes is not the view's */
    bool prefer_unorm;       /* an 8-bit UNORM swapchain before *_SRGB (ImGui blends in sRGB) */
    bool scale_changed;      /* the content scale changed (monitor, DPI setting) */
    bool resized;            /* framebuffer size changed since the last swapchain */
    VkResult surface_result; /* of glfwCreateWindowSurface, for the error message */

    prt_gpu *gpu;            /* set by prt_window_swapchain */
    VkSwapchainKHR swapchain;
    VkFormat format;
    bool hw_srgb;            /* *_SRGB format: the hardware encodes on write */
    bool readable;           /* images have TRANSFER_SRC usage (--window-png) */
    VkExtent2D extent;       /* 0 x 0 while minimised: no swapchain then */
    VkPresentModeKHR present_mode;
    bool vsync;              /* present_mode is FIFO */
    uint32_t image_count;
    VkImage images[PRT_WINDOW_MAX_IMAGES];
    VkImageView views[PRT_WINDOW_MAX_IMAGES];
} prt_window;

/* Initialises GLFW and opens a resizable width x height window (screen
 * coordinates) whose input goes to state. Failures say "no display: ...". */
bool prt_window_open(prt_window *w, int width, int height, const char *title, prt_view_state *state,
                     prt_error *err);
/* Fills the instance extensions and the create_surface callback. */
void prt_window_gpu_params(prt_window *w, prt_gpu_params *params);
/* (Re)creates the swapchain for the current framebuffer size: FIFO when
 * vsync, else MAILBOX, else IMMEDIATE, else FIFO. The device must be idle
 * (the old swapchain's images and views are destroyed). A zero-size
 * framebuffer (minimised) leaves extent 0 x 0 and no swapchain. */
bool prt_window_swapchain(prt_window *w, prt_gpu *gpu, bool vsync, prt_error *err);
/* Destroys the swapchain and its views (device idle); NULL-safe. */
void prt_window_swapchain_destroy(prt_window *w);
/* Destroys the window and terminates GLFW (after prt_gpu_destroy). */
void prt_window_close(prt_window *w);

void prt_window_set_title(prt_window *w, const char *title);
/* glfwGetWindowContentScale: how much larger than usual text should be. */
float prt_window_content_scale(prt_window *w);
void prt_window_framebuffer_size(prt_window *w, int *width, int *height);
bool prt_window_should_close(prt_window *w);
bool prt_window_iconified(prt_window *w);
void prt_window_poll(void);
void prt_window_wait(void);   /* blocks until an event (minimised window) */

#endif
