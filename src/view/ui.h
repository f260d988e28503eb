/* prt view's control panel toolkit: Dear ImGui (its GLFW and Vulkan
 * backends) behind a plain C interface. ui_imgui.cpp is the only C++ file
 * of the demo and holds no decisions about what the panel shows (panel.c
 * does); it adds three things ImGui's 1.86 backends lack: images drawn by
 * the caller (through draw callbacks, since that Vulkan backend binds only
 * its font texture), scripted mouse input (--ui-script), and the screen
 * rectangles of named widgets, so that a script can aim at them.
 *
 * Order of use: prt_ui_create once the window exists (it chains GLFW's
 * input callbacks after the window's own), prt_ui_attach for each display
 * render pass format, then per frame prt_ui_begin_frame, widgets (only
 * between begin and end), prt_ui_end_frame, and prt_ui_record inside the
 * display render pass. prt_ui_destroy before the window closes. One panel
 * per process (ImGui's context is global). */
#ifndef PRT_VIEW_UI_H
#define PRT_VIEW_UI_H

#include <stdbool.h>
#include <stdint.h>

#include <vulkan/vulkan.h>

#include "core/error.h"
#include "gpu/gpu.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct GLFWwindow GLFWwindow;
typedef struct prt_ui prt_ui;

/* An image the caller draws (prt_ui_image): where, in framebuffer pixels. */
typedef struct prt_ui_image_draw {
    int image;                 /* the caller's id */
    float x0, y0, x1, y1;      /* rectangle */
    float u0, v0, u1, v1;      /* texture coordinates at its corners */
    float clip[4];             /* scissor x0, y0, x1, y1 (the panel's clip) */
} prt_ui_image_draw;
typedef void (*prt_ui_image_fn)(void *user, VkCommandBuffer cmd, const prt_ui_image_draw *d);

/* Context and GLFW backend. scale: sizes and fonts (1 = ImGui's defaults);
 * the font is DejaVu Sans when installed, else ImGui's built-in one. */
bool prt_ui_create(prt_ui **out, GLFWwindow *window, float scale, prt_error *err);
/* (Re)creates the Vulkan backend for a render pass of this format (the
 * font is uploaded with a one-shot submission). Cheap when nothing changed;
 * the device must be idle otherwise. */
bool prt_ui_attach(prt_ui *ui, prt_gpu *gpu, VkRenderPass pass, VkFormat format, uint32_t image_count,
                   prt_error *err);
/* A new size (window content scale): fonts are rebuilt at the next attach. */
void prt_ui_set_scale(prt_ui *ui, float scale);
float prt_ui_scale(const prt_ui *ui);
void prt_ui_destroy(prt_ui *ui); /* NULL-safe; device idle */

void prt_ui_set_image_fn(prt_ui *ui, prt_ui_image_fn fn, void *user);
/* Scripted input: this frame the mouse is at (x, y) (window coordinates),
 * button 0 down or not, whatever the real pointer does. Call before
 * prt_ui_begin_frame, every frame of a scripted run. */
void prt_ui_script_mouse(prt_ui *ui, float x, float y, bool down);

void prt_ui_begin_frame(prt_ui *ui);
/* Ends the frame; draw: whether prt_ui_record draws it (panel shown). */
void prt_ui_end_frame(prt_ui *ui, bool draw);
/* Records the panel (when drawn) into cmd, inside a render pass of the
 * attached format; fails when ImGui's backend reported a Vulkan error. */
bool prt_ui_record(prt_ui *ui, VkCommandBuffer cmd, prt_error *err);
/* The panel takes the mouse (hovered or dragged) / a text field is active:
 * the viewer's own controls leave that input alone. */
bool prt_ui_wants_mouse(const prt_ui *ui);
bool prt_ui_wants_text(const prt_ui *ui);

/* Where a script clicks on the widget labelled name (case-insensitive, as
 * shown), as laid out in the last frame: its centre, or on a slider the
 * point that sets value. False when no such widget was drawn, or while it
 * is scrolled out of the panel (the next frame scrolls to it). */
bool prt_ui_target(prt_ui *ui, const char *name, bool has_value, double value, float *x, float *y);

/* ---- Widgets (between begin_frame and end_frame) ------------------------
 * Labels are shown as given; "##" starts a hidden suffix that keeps two
 * equal labels apart. Every widget records its rectangle for prt_ui_target.
 * Return true when the user changed the value this frame. */
/* A window at (x, y) of width w, no taller than the display (then it
 * scrolls); returns whether its content is visible. Always call end. */
bool prt_ui_panel_begin(const char *title, float x, float y, float w);
void prt_ui_panel_end(void);
bool prt_ui_section(const char *label, bool open); /* collapsing header; open: at first */
void prt_ui_text(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void prt_ui_text_dim(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void prt_ui_label(const char *text);         /* text on the baseline of framed widgets beside it */
void prt_ui_same_line(float spacing);        /* < 0: the default spacing */
void prt_ui_same_line_at(float x);           /* at x (unscaled) from the panel's left */
void prt_ui_separator(void);
void prt_ui_disabled_begin(bool disabled);
void prt_ui_disabled_end(void);
bool prt_ui_button(const char *label);
bool prt_ui_radio(const char *label, bool active);
bool prt_ui_checkbox(const char *label, bool *v);
bool prt_ui_slider(const char *label, double *v, double min, double max, const char *fmt);
/* Three angles in degrees, dragged, each wrapped to (-180, 180]. */
bool prt_ui_angles(const char *label, double deg[3]);
/* A full-width row of height h (unscaled units) that can be selected: an
 * image of w x h (image < 0: none) and the label beside it. Returns true
 * when clicked. */
bool prt_ui_image_row(const char *label, bool selected, int image, float w, float h, const float uv[4]);
/* An image of w x h (unscaled units) at the cursor, drawn by the image
 * callback with texture coordinates uv (u0, v0, u1, v1). */
void prt_ui_image(int image, float w, float h, const float uv[4]);
/* A stacked bar graph of n samples, oldest first: series k of sample i is
 * values[k * n + i], drawn bottom to top in colors[k] (0xAABBGGRR), scaled
 * so that max_value fills h (unscaled units); the full width. */
void prt_ui_stacked_graph(const char *label, const float *values, int series, int n, const uint32_t *colors,
                          float max_value, float h);
/* A small filled square in color (a legend entry), then text on the same line. */
void prt_ui_legend(uint32_t color, const char *text);

#ifdef __cplusplus
}
#endif

#endif
