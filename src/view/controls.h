/* The demo's interaction state and its key/mouse bindings, independent of
 * GLFW and Vulkan so it can be tested (and scripted) without a window.
 *
 * Controls (also printed by `prt view --help`):
 *   left drag            orbit the camera around the target
 *   right drag, or shift + left drag   rotate the object
 *   scroll               zoom
 *   Left / Right         rotate the environment about +Y (15 degrees a press)
 *   Up / Down            tilt the environment about +X (15 degrees a press)
 *   N / B                next / previous environment map
 *   1 2 3                policy: unshadowed, shadowed, interreflected (if stored)
 *   G                    glossy term on / off
 *   D / Shift+D          diffuse weight -/+ 0.1
 *   L / Shift+L          glossy weight -/+ 0.1
 *   E / Shift+E          exposure -/+ 0.5 EV
 *   V                    vsync on / off
 *   W                    SH window of the light: none, Hann, Lanczos
 *   Tab / F1             show / hide the control panel
 *   P                    save a screenshot (EXR) as prt-view-NNN.exr
 *   R                    reset camera, object and environment rotation
 *   Escape / Q           quit */
#ifndef PRT_VIEW_CONTROLS_H
#define PRT_VIEW_CONTROLS_H

#include <stdbool.h>

#include "core/camera.h"
#include "core/error.h"

/* Keys the controls understand (mapped from GLFW key codes by the window). */
typedef enum prt_key {
    PRT_KEY_NONE = 0,
    PRT_KEY_LEFT, PRT_KEY_RIGHT, PRT_KEY_UP, PRT_KEY_DOWN,
    PRT_KEY_N, PRT_KEY_B, PRT_KEY_1, PRT_KEY_2, PRT_KEY_3, PRT_KEY_4,
    PRT_KEY_G, PRT_KEY_D, PRT_KEY_L, PRT_KEY_E, PRT_KEY_V, PRT_KEY_P, PRT_KEY_R,
    PRT_KEY_Q, PRT_KEY_ESCAPE, PRT_KEY_W, PRT_KEY_TAB, PRT_KEY_F1,
} prt_key;

typedef struct prt_view_state {
    /* Orbit camera about target: yaw about +Y, pitch above the horizon, distance. */
    double target[3];
    double yaw_deg, pitch_deg, distance, fov_deg;
    double object_rot[9];  /* --rotate-object, composed with mouse rotation */
    double env_rot[9];     /* --rotate-env, composed with arrow keys */
    int env_index, env_count;
    int policy_index;      /* index into the .prt's transfers, or the prt_policy
                            * when policy_mask is set */
    int policy_count;
    unsigned policy_mask;  /* 0: indices 0 .. policy_count-1 all exist; else bit p
                            * set when policy p is stored (keys 1 2 3 = p 0 1 2) */
    bool glossy_on;
    double diffuse_weight, glossy_weight;
    double exposure_ev;
    int sh_window;         /* prt_sh_window applied to the light (W, panel) */
    bool ui_visible;       /* the control panel is shown (Tab / F1) */
    bool always_relight;   /* relight every frame (panel; for the timings) */
    bool vsync;
    bool quit;
    int screenshot_requests; /* incremented by P; the window saves and clears */
    bool changed;            /* something visible changed since last frame */
    /* Mouse drag bookkeeping. */
    bool dragging_orbit, dragging_object;
    double last_x, last_y;
    /* Initial values for R (reset). */
    double home_target[3], home_yaw, home_pitch, home_distance;
    double home_object_rot[9], home_env_rot[9];
} prt_view_state;

/* Starts from a camera (e.g. prt_camera_frame_bounds or the camera flags). */
void prt_view_state_init(prt_view_state *s, const prt_camera *cam, int env_count, int policy_count);
/* Keys 1 2 3 select the policy of that enum value (unshadowed, shadowed,
 * interreflected) when its bit is in mask; starts on `initial` (a stored one). */
void prt_view_state_set_policies(prt_view_state *s, unsigned mask, int initial);
/* Writes the orbit camera into cam (pos, target, fov; size untouched) and updates it. */
void prt_view_state_camera(const prt_view_state *s, prt_camera *cam);

void prt_view_key(prt_view_state *s, prt_key key, bool shift);
/* Selects policy p (a prt_policy, or an index without a mask) if stored;
 * returns whether it did. Keys 1 2 3 and the panel both go through it. */
bool prt_view_set_policy(prt_view_state *s, int p);

/* Rotations as the panel shows them: yaw about +Y, then pitch about +X,
 * then roll about +Z, R = Ry(yaw) Rx(pitch) Rz(roll), degrees. Arrow keys
 * change yaw (Left/Right) and pitch (Up/Down, about world +X) of an
 * environment that has no roll. to_angles picks roll 0 at pitch +-90. */
void prt_view_rot_to_angles(const double r[9], double deg[3]);
void prt_view_rot_from_angles(const double deg[3], double r[9]);
/* Mouse: button 0 = left, 1 = right; press/release at (x, y) in pixels. */
void prt_view_mouse_button(prt_view_state *s, int button, bool press, bool shift, double x, double y);
void prt_view_mouse_move(prt_view_state *s, double x, double y, int window_height);
void prt_view_scroll(prt_view_state *s, double dy);

/* Parses a scripted key sequence "RIGHT,RIGHT,2,N,shift+E" (names as in
 * prt_key without the prefix, case-insensitive, "wait" = no key that frame).
 * keys/shift have capacity max; *count is set. */
bool prt_view_parse_keys(const char *text, prt_key *keys, bool *shift, int max, int *count, prt_error *err);

#endif
