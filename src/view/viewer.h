/* prt view's frame loop: a .prt lit by environment maps in a window, with
 * the same shading as `prt render` (the same prt_renderer, into an offscreen
 * RGBA32F target), then a display pass (exposure, sRGB) into the swapchain.
 * Screenshots read back the float target: linear scene-referred radiance,
 * exactly what `prt render` writes for the same view, panel or not (the
 * panel is drawn in the display pass, over the swapchain image only). */
#ifndef PRT_VIEW_VIEWER_H
#define PRT_VIEW_VIEWER_H

#include <stdbool.h>

#include "core/error.h"

/* Most scripted keys (--keys) one run takes. */
#define PRT_VIEW_MAX_KEYS 4096

typedef struct prt_viewer_params {
    const char *prt_path;
    const char *const *env_paths;  /* already expanded (directories listed) */
    int env_count;
    int width, height;             /* window size */
    bool have_pos, have_target;    /* camera flags, as prt render */
    double pos[3], target[3], fov;
    double env_rotation[9], object_rotation[9];
    int frames;                    /* 0: until the window is closed */
    const char *screenshot;        /* written from the last frame; NULL: none */
    const char *keys;              /* scripted keys, one per frame from the first */
    bool no_vsync;
    int policy;                    /* -1: the file's most complete */
    const char *device;
    /* The control panel (overlay.h): none at all with no_ui; shown from
     * the start when ui_shown (else Tab / F1, or TAB in keys, shows it). */
    bool no_ui, ui_shown;
    double ui_scale;               /* 0: the window's content scale */
    const char *ui_script;         /* --ui-script, or NULL */
    const char *window_png;        /* with frames: the last frame as the window shows it */
} prt_viewer_params;

/* Runs the viewer until the window closes, Q/Escape, or params->frames.
 * Returns false with err set ("no display: ..." when there is no window
 * system); validation messages (PRT_VALIDATION=1) also make it fail. */
bool prt_viewer_run(const prt_viewer_params *params, prt_error *err);

#endif
