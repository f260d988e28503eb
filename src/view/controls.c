#include "view/controls.h"

#include <math.h>
#include <string.h>
#include <strings.h>

#include "core/rotation.h"
#include "prtfile/transfer.h"

#define ENV_STEP_DEG 15.0
#define ORBIT_DEG_PER_PIXEL 0.4
#define PITCH_LIMIT_DEG 89.0

static double clamp(double x, double lo, double hi)
{
    return x < lo ? lo : x > hi ? hi : x;
}

void prt_view_state_init(prt_view_state *s, const prt_camera *cam, int env_count, int policy_count)
{
    memset(s, 0, sizeof *s);
    double d[3];
    for (int i = 0; i < 3; i++) {
        s->target[i] = cam->target[i];
        d[i] = cam->pos[i] - cam->target[i];
    }
    s->distance = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (!(s->distance > 0))
        s->distance = 1;
    s->pitch_deg = asin(clamp(d[1] / s->distance, -1, 1)) * 180 / M_PI;
    s->yaw_deg = atan2(d[0], d[2]) * 180 / M_PI; /* 0 = camera on +Z */
    s->fov_deg = cam->fov_deg > 0 ? cam->fov_deg : PRT_CAMERA_DEFAULT_FOV;
    prt_rot_identity(s->object_rot);
    prt_rot_identity(s->env_rot);
    s->env_count = env_count;
    s->policy_count = policy_count;
    s->policy_index = policy_count > 0 ? policy_count - 1 : 0;
    s->glossy_on = true;
    s->diffuse_weight = 1;
    s->glossy_weight = 1;
    s->vsync = true;
    s->changed = true;
    memcpy(s->home_target, s->target, sizeof s->target);
    s->home_yaw = s->yaw_deg;
    s->home_pitch = s->pitch_deg;
    s->home_distance = s->distance;
    memcpy(s->home_object_rot, s->object_rot, sizeof s->object_rot);
    memcpy(s->home_env_rot, s->env_rot, sizeof s->env_rot);
}

void prt_view_state_set_policies(prt_view_state *s, unsigned mask, int initial)
{
    s->policy_mask = mask;
    s->policy_count = PRT_POLICY_COUNT;
    s->policy_index = initial;
}

void prt_view_state_camera(const prt_view_state *s, prt_camera *cam)
{
    double yaw = s->yaw_deg * M_PI / 180, pitch = s->pitch_deg * M_PI / 180;
    double d[3] = {cos(pitch) * sin(yaw), sin(pitch), cos(pitch) * cos(yaw)};
    for (int i = 0; i < 3; i++) {
        cam->target[i] = s->target[i];
        cam->pos[i] = s->target[i] + s->distance * d[i];
    }
    cam->fov_deg = s->fov_deg;
    prt_camera_update(cam);
}

/* Pre-multiplies a rotation about a world axis onto r. */
static void rotate_world(double r[9], double ax, double ay, double az, double deg)
{
    double axis[3] = {ax, ay, az}, q[9];
    prt_rot_axis_angle(axis, deg, q);
    prt_rot_mul(q, r, r);
}

/* Weights move in steps of 0.1 on the grid k / 10, so that ten presses
 * reach exactly 0 and coming back gives exactly 1 (no drift from adding a
 * binary 0.1). */
static double weight_step(double w, double sign)
{
    return clamp(round(w * 10 + sign) / 10, 0, 4);
}

static int wrap(int i, int n)
{
    return n > 0 ? ((i % n) + n) % n : 0;
}

void prt_view_key(prt_view_state *s, prt_key key, bool shift)
{
    double sign = shift ? 1 : -1;
    s->changed = true;
    switch (key) {
    case PRT_KEY_LEFT: rotate_world(s->env_rot, 0, 1, 0, -ENV_STEP_DEG); break;
    case PRT_KEY_RIGHT: rotate_world(s->env_rot, 0, 1, 0, ENV_STEP_DEG); break;
    case PRT_KEY_UP: rotate_world(s->env_rot, 1, 0, 0, -ENV_STEP_DEG); break;
    case PRT_KEY_DOWN: rotate_world(s->env_rot, 1, 0, 0, ENV_STEP_DEG); break;
    case PRT_KEY_N: s->env_index = wrap(s->env_index + 1, s->env_count); break;
    case PRT_KEY_B: s->env_index = wrap(s->env_index - 1, s->env_count); break;
    case PRT_KEY_1:
    case PRT_KEY_2:
    case PRT_KEY_3:
    case PRT_KEY_4: prt_view_set_policy(s, key - PRT_KEY_1); break;
    case PRT_KEY_G: s->glossy_on = !s->glossy_on; break;
    case PRT_KEY_D: s->diffuse_weight = weight_step(s->diffuse_weight, sign); break;
    case PRT_KEY_L: s->glossy_weight = weight_step(s->glossy_weight, sign); break;
    case PRT_KEY_E: s->exposure_ev = clamp(s->exposure_ev + 0.5 * sign, -16, 16); break;
    case PRT_KEY_V: s->vsync = !s->vsync; break;
    case PRT_KEY_W: s->sh_window = (s->sh_window + 1) % 3; break; /* none, Hann, Lanczos */
    case PRT_KEY_TAB:
    case PRT_KEY_F1: s->ui_visible = !s->ui_visible; break;
    case PRT_KEY_P: s->screenshot_requests++; break;
    case PRT_KEY_R:
        memcpy(s->target, s->home_target, sizeof s->target);
        s->yaw_deg = s->home_yaw;
        s->pitch_deg = s->home_pitch;
        s->distance = s->home_distance;
        memcpy(s->object_rot, s->home_object_rot, sizeof s->object_rot);
        memcpy(s->env_rot, s->home_env_rot, sizeof s->env_rot);
        break;
    case PRT_KEY_Q:
    case PRT_KEY_ESCAPE: s->quit = true; break;
    case PRT_KEY_NONE: s->changed = false; break;
    }
}

bool prt_view_set_policy(prt_view_state *s, int p)
{
    if (p < 0 || p >= s->policy_count || (s->policy_mask && !(s->policy_mask >> p & 1u)))
        return false;
    s->policy_index = p;
    s->changed = true;
    return true;
}

void prt_view_rot_to_angles(const double r[9], double deg[3])
{
    /* R = Ry(a) Rx(b) Rz(c): r[5] = -sin b, r[2] / r[8] = tan a, r[3] / r[4] = tan c. */
    double sb = clamp(-r[5], -1, 1), a, c;
    if (fabs(sb) < 1 - 1e-12) {
        a = atan2(r[2], r[8]);
        c = atan2(r[3], r[4]);
    } else { /* gimbal lock: only a -+ c is defined; take c = 0 */
        a = atan2(-r[6], r[0]);
        c = 0;
    }
    deg[0] = a * 180 / M_PI + 0.0; /* + 0.0: no "-0.0" on the panel */
    deg[1] = asin(sb) * 180 / M_PI + 0.0;
    deg[2] = c * 180 / M_PI + 0.0;
}

void prt_view_rot_from_angles(const double deg[3], double r[9])
{
    prt_rot_identity(r);
    rotate_world(r, 0, 0, 1, deg[2]);
    rotate_world(r, 1, 0, 0, deg[1]);
    rotate_world(r, 0, 1, 0, deg[0]);
}

void prt_view_mouse_button(prt_view_state *s, int button, bool press, bool shift, double x, double y)
{
    s->last_x = x;
    s->last_y = y;
    if (!press) {
        s->dragging_orbit = s->dragging_object = false;
        return;
    }
    if (button == 1 || (button == 0 && shift))
        s->dragging_object = true;
    else if (button == 0)
        s->dragging_orbit = true;
}

void prt_view_mouse_move(prt_view_state *s, double x, double y, int window_height)
{
    double dx = x - s->last_x, dy = y - s->last_y;
    s->last_x = x;
    s->last_y = y;
    if (s->dragging_orbit) {
        s->yaw_deg -= dx * ORBIT_DEG_PER_PIXEL;
        s->pitch_deg = clamp(s->pitch_deg + dy * ORBIT_DEG_PER_PIXEL, -PITCH_LIMIT_DEG, PITCH_LIMIT_DEG);
        s->changed = true;
    } else if (s->dragging_object) {
        /* Horizontal drags turn the object about +Y, vertical ones about the
         * camera's right axis: it follows the mouse like a trackball. */
        double scale = 180.0 / (window_height > 0 ? window_height : 512);
        double yaw = s->yaw_deg * M_PI / 180;
        rotate_world(s->object_rot, 0, 1, 0, dx * scale);
        rotate_world(s->object_rot, cos(yaw), 0, -sin(yaw), dy * scale);
        s->changed = true;
    }
}

void prt_view_scroll(prt_view_state *s, double dy)
{
    s->distance *= pow(0.9, dy);
    s->changed = true;
}

static const struct {
    const char *name;
    prt_key key;
} key_names[] = {
    {"left", PRT_KEY_LEFT}, {"right", PRT_KEY_RIGHT}, {"up", PRT_KEY_UP}, {"down", PRT_KEY_DOWN},
    {"n", PRT_KEY_N}, {"b", PRT_KEY_B}, {"1", PRT_KEY_1}, {"2", PRT_KEY_2}, {"3", PRT_KEY_3}, {"4", PRT_KEY_4},
    {"g", PRT_KEY_G}, {"d", PRT_KEY_D}, {"l", PRT_KEY_L}, {"e", PRT_KEY_E}, {"v", PRT_KEY_V},
    {"p", PRT_KEY_P}, {"r", PRT_KEY_R}, {"q", PRT_KEY_Q}, {"escape", PRT_KEY_ESCAPE},
    {"w", PRT_KEY_W}, {"tab", PRT_KEY_TAB}, {"f1", PRT_KEY_F1},
    {"wait", PRT_KEY_NONE},
};

bool prt_view_parse_keys(const char *text, prt_key *keys, bool *shift, int max, int *count, prt_error *err)
{
    *count = 0;
    const char *p = text;
    while (*p) {
        const char *end = strchr(p, ',');
        size_t len = end ? (size_t)(end - p) : strlen(p);
        bool sh = false;
        if (len > 6 && strncasecmp(p, "shift+", 6) == 0) {
            sh = true;
            p += 6;
            len -= 6;
        }
        int found = -1;
        for (size_t k = 0; k < sizeof key_names / sizeof key_names[0]; k++)
            if (strlen(key_names[k].name) == len && strncasecmp(key_names[k].name, p, len) == 0)
                found = (int)k;
        if (found < 0)
            return prt_fail(err, "--keys: unknown key '%.*s' in '%s'", (int)len, p, text);
        if (*count >= max)
            return prt_fail(err, "--keys: more than %d keys", max);
        keys[*count] = key_names[found].key;
        shift[*count] = sh;
        (*count)++;
        if (!end)
            break;
        p = end + 1;
    }
    return true;
}
