/* Scripted panel input (--ui-script): mouse clicks on named widgets, as a
 * user makes them, so that tests drive the panel through ImGui's own
 * input handling rather than around it.
 *
 *   --ui-script ACTION,ACTION,...
 *     click:NAME        hover the widget labelled NAME, press, release
 *     set:NAME=VALUE    the same on the point of slider NAME that means VALUE
 *     wait              one frame with the mouse away and up
 * NAME is the label as shown (case-insensitive; no ',' or '='). A click
 * takes three frames (hover, press, release); the first waits until the
 * panel has been shown for a few frames, so that its layout has settled.
 * A widget that does not appear within PRT_UI_SCRIPT_PATIENCE frames fails
 * the run. Scripted runs ignore the real pointer over the panel. */
#ifndef PRT_VIEW_UI_SCRIPT_H
#define PRT_VIEW_UI_SCRIPT_H

#include <stdbool.h>

#include "core/error.h"
#include "view/ui.h"

#define PRT_UI_SCRIPT_MAX 256
#define PRT_UI_SCRIPT_PATIENCE 60

typedef enum prt_ui_action_kind {
    PRT_UI_CLICK = 0,
    PRT_UI_SET,
    PRT_UI_WAIT,
} prt_ui_action_kind;

typedef struct prt_ui_action {
    prt_ui_action_kind kind;
    char name[64];
    double value;            /* PRT_UI_SET */
} prt_ui_action;

typedef struct prt_ui_script {
    prt_ui_action actions[PRT_UI_SCRIPT_MAX];
    int count;
    int current, phase, waited;
    float x, y;              /* where the current action aims */
} prt_ui_script;

/* Parses text; errors name the offending action (usage errors). */
bool prt_ui_script_parse(const char *text, prt_ui_script *s, prt_error *err);
/* Frames the script takes at least (3 a click or set, 1 a wait). */
int prt_ui_script_frames(const prt_ui_script *s);
bool prt_ui_script_done(const prt_ui_script *s);
/* Before the frame's prt_ui_begin_frame: sets the scripted mouse for this
 * frame and advances. Fails when a widget never appears. */
bool prt_ui_script_step(prt_ui_script *s, prt_ui *ui, prt_error *err);

#endif
