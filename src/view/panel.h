/* prt view's control panel: what it shows and what its widgets change
 * (ui.h draws them). It edits the same prt_view_state the keys do, through
 * the same functions where there are some (prt_view_set_policy,
 * prt_view_key), so every key and its widget agree:
 *   Shading: the stored policies; glossy on/off; diffuse and glossy
 *            weights; exposure; the SH window (none, Hann, Lanczos);
 *   Light:   the environment maps with thumbnails (loading ones greyed);
 *            light and object rotation as yaw, pitch, roll; the view of
 *            the light (lightview.h): the map beside its order-N
 *            reconstruction, with the share of the sphere it makes
 *            negative and its error;
 *   Frame:   a graph of the last frames split into relight, raster,
 *            display + panel (GPU timestamps) and the rest of the frame;
 *            vsync; relight every frame; screenshot;
 *   File:    what the .prt holds: vertices, triangles, glossy vertices,
 *            per transfer its policy, order, channels, samples and bytes,
 *            the value type (float16 with its error), the file size.
 * Widget labels are what --ui-script names (ui_script.h). */
#ifndef PRT_VIEW_PANEL_H
#define PRT_VIEW_PANEL_H

#include <stdbool.h>
#include <stdint.h>

#include "prtfile/prtfile.h"
#include "view/controls.h"
#include "view/envload.h"
#include "view/lightview.h"
#include "view/timing.h"

#define PRT_PANEL_IMAGE_ATLAS 0   /* the image id the panel draws (preview.h) */

typedef struct prt_panel_model {
    const prt_file *file;
    const char *path;
    uint64_t file_bytes;
    unsigned stored;              /* bit p: policy p's transfer is stored */
    int order;                    /* of the transfer shown */
    prt_env_loader *envs;         /* statuses are read under its lock */
    int shown_env;
    const prt_lightview *light;
    const prt_timing *timing;
    uint32_t width, height;       /* framebuffer */
    const char *last_screenshot;  /* "" before the first */
} prt_panel_model;

/* Draws the panel (between prt_ui_begin_frame and prt_ui_end_frame). */
void prt_panel_draw(const prt_panel_model *m, prt_view_state *s);

#endif
