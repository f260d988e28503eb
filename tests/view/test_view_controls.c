/* The demo's controls without a window: camera round trip, key bindings,
 * scripted key parsing, the panel's rotation angles and script parsing. */
#include "core/rotation.h"
#include "test.h"
#include "view/controls.h"
#include "view/ui_script.h"

static double rot_distance_from_identity(const double r[9])
{
    double d = 0;
    for (int i = 0; i < 9; i++)
        d = fmax(d, fabs(r[i] - ((i % 4 == 0) ? 1.0 : 0.0)));
    return d;
}

int main(void)
{
    prt_camera cam = {.width = 640, .height = 480};
    float bmin[3] = {-1, 0, -2}, bmax[3] = {3, 2, 1};
    prt_camera_frame_bounds(&cam, bmin, bmax);

    prt_view_state s;
    prt_view_state_init(&s, &cam, 3, 2);
    prt_camera back = cam;
    prt_view_state_camera(&s, &back);
    for (int i = 0; i < 3; i++) {
        CHECK_NEAR(back.pos[i], cam.pos[i], 1e-9, "orbit state reproduces the camera position");
        CHECK_NEAR(back.target[i], cam.target[i], 1e-12, "target");
    }
    CHECK(s.policy_index == 1, "starts on the last stored policy (most complete)");

    /* 24 presses of 15 degrees are a full turn. */
    for (int k = 0; k < 24; k++)
        prt_view_key(&s, PRT_KEY_RIGHT, false);
    CHECK(rot_distance_from_identity(s.env_rot) < 1e-12, "full turn of the environment");
    prt_view_key(&s, PRT_KEY_RIGHT, false);
    CHECK(rot_distance_from_identity(s.env_rot) > 0.1, "one press rotates");
    prt_view_key(&s, PRT_KEY_LEFT, false);
    CHECK(rot_distance_from_identity(s.env_rot) < 1e-12, "left undoes right");

    prt_view_key(&s, PRT_KEY_N, false);
    prt_view_key(&s, PRT_KEY_N, false);
    prt_view_key(&s, PRT_KEY_N, false);
    CHECK(s.env_index == 0, "environment index wraps: %d", s.env_index);
    prt_view_key(&s, PRT_KEY_B, false);
    CHECK(s.env_index == 2, "previous wraps backwards: %d", s.env_index);

    prt_view_key(&s, PRT_KEY_3, false);
    CHECK(s.policy_index == 1, "policy 3 is ignored when only 2 are stored");
    prt_view_key(&s, PRT_KEY_1, false);
    CHECK(s.policy_index == 0, "policy 1 selected");

    /* With a mask, keys name policies: a file holding shadowed and
     * interreflected only ignores 1. */
    prt_view_state_set_policies(&s, 6u, 2);
    prt_view_key(&s, PRT_KEY_1, false);
    CHECK(s.policy_index == 2, "unstored policy 1 ignored: %d", s.policy_index);
    prt_view_key(&s, PRT_KEY_2, false);
    CHECK(s.policy_index == 1, "policy 2 = shadowed: %d", s.policy_index);

    prt_view_key(&s, PRT_KEY_E, true);
    prt_view_key(&s, PRT_KEY_E, true);
    CHECK_NEAR(s.exposure_ev, 1.0, 1e-12, "shift+E raises exposure by 0.5 EV a press");
    prt_view_key(&s, PRT_KEY_G, false);
    CHECK(!s.glossy_on, "G toggles glossy");
    for (int k = 0; k < 20; k++)
        prt_view_key(&s, PRT_KEY_D, false);
    CHECK(s.diffuse_weight == 0, "diffuse weight clamps at 0");
    for (int k = 0; k < 10; k++)
        prt_view_key(&s, PRT_KEY_D, true);
    CHECK(s.diffuse_weight == 1, "ten shift+D from 0 give exactly 1: %.17g", s.diffuse_weight);
    for (int k = 0; k < 10; k++)
        prt_view_key(&s, PRT_KEY_L, false);
    CHECK(s.glossy_weight == 0, "ten L from 1 give exactly 0: %.17g", s.glossy_weight);
    prt_view_key(&s, PRT_KEY_L, true);
    prt_view_key(&s, PRT_KEY_L, true);
    prt_view_key(&s, PRT_KEY_L, true);
    CHECK(s.glossy_weight == 0.3, "three shift+L: 0.3 (%.17g)", s.glossy_weight);

    /* Orbit drag moves the camera; pitch is clamped short of the pole. */
    prt_view_mouse_button(&s, 0, true, false, 100, 100);
    prt_view_mouse_move(&s, 150, 100000, 480);
    prt_view_mouse_button(&s, 0, false, false, 150, 100000);
    CHECK(s.pitch_deg <= 89.0 + 1e-12, "pitch clamped: %g", s.pitch_deg);
    CHECK(fabs(s.yaw_deg - 0) > 1, "yaw changed");
    prt_view_state_camera(&s, &back);
    CHECK(isfinite(back.u[0]) && isfinite(back.v[1]), "camera basis finite near the pole");

    /* Object drag rotates the object, not the camera. */
    double yaw_before = s.yaw_deg;
    prt_view_mouse_button(&s, 1, true, false, 0, 0);
    prt_view_mouse_move(&s, 50, 20, 480);
    CHECK(rot_distance_from_identity(s.object_rot) > 0.01, "object rotated");
    CHECK(s.yaw_deg == yaw_before, "camera unchanged by object drag");
    double det = s.object_rot[0] * (s.object_rot[4] * s.object_rot[8] - s.object_rot[5] * s.object_rot[7]) -
                 s.object_rot[1] * (s.object_rot[3] * s.object_rot[8] - s.object_rot[5] * s.object_rot[6]) +
                 s.object_rot[2] * (s.object_rot[3] * s.object_rot[7] - s.object_rot[4] * s.object_rot[6]);
    CHECK_NEAR(det, 1, 1e-12, "object rotation stays a rotation");

    prt_view_key(&s, PRT_KEY_R, false);
    CHECK(rot_distance_from_identity(s.object_rot) < 1e-15, "reset object");
    prt_view_state_camera(&s, &back);
    CHECK_NEAR(back.pos[2], cam.pos[2], 1e-9, "reset camera");

    /* Panel and SH window keys. */
    CHECK(!s.ui_visible && s.sh_window == 0, "panel hidden, no window at first");
    prt_view_key(&s, PRT_KEY_TAB, false);
    CHECK(s.ui_visible, "Tab shows the panel");
    prt_view_key(&s, PRT_KEY_F1, false);
    CHECK(!s.ui_visible, "F1 hides it");
    prt_view_key(&s, PRT_KEY_W, false);
    CHECK(s.sh_window == 1, "W: Hann");
    prt_view_key(&s, PRT_KEY_W, false);
    prt_view_key(&s, PRT_KEY_W, false);
    CHECK(s.sh_window == 0, "W x 3: back to none");
    CHECK(!prt_view_set_policy(&s, 0) && s.policy_index == 1, "the panel cannot pick an unstored policy");
    CHECK(prt_view_set_policy(&s, 2) && s.policy_index == 2, "nor miss a stored one");

    /* Angles as the panel shows them: yaw for Right, pitch for Down, and a
     * round trip through the angles for a general rotation. */
    double r[9], deg[3], back_r[9];
    prt_rot_identity(r);
    for (int k = 0; k < 2; k++) {
        double q[9], axis[3] = {0, 1, 0};
        prt_rot_axis_angle(axis, 15, q);
        prt_rot_mul(q, r, r);
    }
    prt_view_rot_to_angles(r, deg);
    CHECK_NEAR(deg[0], 30, 1e-9, "two Right presses: yaw 30");
    CHECK_NEAR(deg[1], 0, 1e-9, "pitch 0");
    CHECK(!signbit(deg[1]) && !signbit(deg[2]), "no negative zeros");
    double general[3] = {-120, 35, 70};
    prt_view_rot_from_angles(general, r);
    prt_view_rot_to_angles(r, deg);
    for (int i = 0; i < 3; i++)
        CHECK_NEAR(deg[i], general[i], 1e-9, "angles round trip");
    prt_view_rot_from_angles(deg, back_r);
    for (int i = 0; i < 9; i++)
        CHECK_NEAR(back_r[i], r[i], 1e-12, "rotation round trip");
    double locked[3] = {40, 90, 0};
    prt_view_rot_from_angles(locked, r);
    prt_view_rot_to_angles(r, deg);
    prt_view_rot_from_angles(deg, back_r);
    for (int i = 0; i < 9; i++)
        CHECK_NEAR(back_r[i], r[i], 1e-9, "gimbal lock: same rotation");

    prt_view_key(&s, PRT_KEY_Q, false);
    CHECK(s.quit, "Q quits");

    /* Scripted keys. */
    prt_key keys[8];
    bool shift[8];
    int n;
    prt_error err;
    CHECK(prt_view_parse_keys("RIGHT,shift+e,wait,2,N", keys, shift, 8, &n, &err), "parse");
    CHECK(n == 5 && keys[0] == PRT_KEY_RIGHT && keys[1] == PRT_KEY_E && shift[1] &&
              keys[2] == PRT_KEY_NONE && keys[3] == PRT_KEY_2 && keys[4] == PRT_KEY_N,
          "parsed sequence");
    CHECK(!prt_view_parse_keys("RIGHT,bogus", keys, shift, 8, &n, &err), "unknown key rejected");
    CHECK(strstr(err.message, "bogus") != NULL, "message names the key: %s", err.message);
    CHECK(prt_view_parse_keys("tab,F1,w", keys, shift, 8, &n, &err) && n == 3 && keys[0] == PRT_KEY_TAB &&
              keys[1] == PRT_KEY_F1 && keys[2] == PRT_KEY_W,
          "tab, f1, w parse");

    /* Panel scripts. */
    static prt_ui_script us;
    CHECK(prt_ui_script_parse("click:shadowed,set:Diffuse weight=0.5,wait,click:pisa.hdr", &us, &err),
          "script parses: %s", err.message);
    CHECK(us.count == 4 && us.actions[0].kind == PRT_UI_CLICK && strcmp(us.actions[0].name, "shadowed") == 0 &&
              us.actions[1].kind == PRT_UI_SET && strcmp(us.actions[1].name, "Diffuse weight") == 0 &&
              us.actions[1].value == 0.5 && us.actions[2].kind == PRT_UI_WAIT,
          "parsed actions");
    CHECK(prt_ui_script_frames(&us) == 10, "3 frames a click, 1 a wait: %d", prt_ui_script_frames(&us));
    CHECK(!prt_ui_script_parse("click:shadowed,drag:x", &us, &err) && strstr(err.message, "drag:x"),
          "unknown action named: %s", err.message);
    CHECK(!prt_ui_script_parse("set:Exposure=bright", &us, &err) && strstr(err.message, "bright"),
          "bad value named: %s", err.message);
    CHECK(!prt_ui_script_parse("set:Exposure", &us, &err), "set needs a value");
    CHECK(!prt_ui_script_parse("click:", &us, &err), "click needs a name");
    return prt_test_end("test_view_controls");
}
