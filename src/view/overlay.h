/* prt view's panel overlay, as the frame loop sees it: the toolkit
 * (ui.h), the view of the light (lightview.h) and its GPU images
 * (preview.h), and the panel script (ui_script.h), made, attached to the
 * display pass, stepped once a frame and recorded together. Absent with
 * --no-ui: then nothing of ImGui is created and the window's input is the
 * viewer's alone. */
#ifndef PRT_VIEW_OVERLAY_H
#define PRT_VIEW_OVERLAY_H

#include <stdbool.h>

#include "core/error.h"
#include "gpu/gpu.h"
#include "view/display.h"
#include "view/lightview.h"
#include "view/panel.h"
#include "view/preview.h"
#include "view/ui.h"
#include "view/ui_script.h"
#include "view/window.h"

typedef struct prt_overlay {
    prt_ui *ui;
    prt_gpu *gpu;
    prt_lightview light;
    prt_preview preview;
    prt_ui_script script;
    bool scripted;
    bool fixed_scale;          /* --ui-scale: the window's content scale is not followed */
} prt_overlay;

typedef struct prt_overlay_params {
    int env_count;
    int frame_slots;           /* frames in flight: staging buffers */
    float scale;               /* 0: the window's content scale */
    const char *script;        /* --ui-script, or NULL */
} prt_overlay_params;

/* After the window and the device exist; hooks the window's input. */
bool prt_overlay_create(prt_overlay *o, prt_window *w, prt_gpu *gpu, const prt_overlay_params *p, prt_error *err);
/* After each prt_display_attach (the swapchain's format may change). */
bool prt_overlay_attach(prt_overlay *o, const prt_display *d, const prt_window *w, prt_error *err);
/* Once a frame, before anything is recorded: follows content-scale
 * changes, steps the script, refreshes thumbnails and the view of the
 * light (when shown), and builds the panel, which edits s. m->light is
 * filled in here. */
bool prt_overlay_frame(prt_overlay *o, prt_window *w, const prt_display *d, prt_panel_model *m, prt_view_state *s,
                       prt_error *err);
/* Outside a render pass: uploads the previews if they changed. */
void prt_overlay_record_upload(prt_overlay *o, VkCommandBuffer cmd, int slot);
/* Inside the display pass: the panel (when shown) and its previews. */
bool prt_overlay_record(prt_overlay *o, VkCommandBuffer cmd, VkExtent2D extent, float exposure, prt_error *err);
/* Whether the script has done all its actions (true without one). */
bool prt_overlay_script_done(const prt_overlay *o);
void prt_overlay_destroy(prt_overlay *o); /* NULL-safe; device idle; before the window closes */

#endif
