/* prt view's control panel (panel.h). */
#include "view/panel.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "view/ui.h"

/* Sizes in unscaled panel units (the adapter scales them). */
#define PANEL_X 10
#define PANEL_Y 10
#define PANEL_W 410
#define PREVIEW_W 180
#define PREVIEW_H 90
#define THUMB_W 48
#define THUMB_H 22
#define GRAPH_H 64

/* 0xAABBGGRR */
static const uint32_t series_colors[PRT_TIMING_SERIES] = {0xff3a8ce6, 0xffe6a03a, 0xff5cc85c, 0xff7a7a7a};
static const char *const series_names[PRT_TIMING_SERIES] = {"relight", "raster", "display + panel", "rest"};
#define NEGATIVE_COLOR 0xffbf1a8c /* as view_preview.frag draws negative light */
static const char *const windows[3] = {"none", "Hann", "Lanczos"}; /* by prt_sh_window */

static const char *base_name(const char *path)
{
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

static void format_bytes(double bytes, char *out, size_t n)
{
    if (bytes >= 1024.0 * 1024 * 1024)
        snprintf(out, n, "%.2f GiB", bytes / (1024.0 * 1024 * 1024));
    else if (bytes >= 1024.0 * 1024)
        snprintf(out, n, "%.1f MiB", bytes / (1024.0 * 1024));
    else if (bytes >= 1024)
        snprintf(out, n, "%.1f KiB", bytes / 1024);
    else
        snprintf(out, n, "%.0f B", bytes);
}

static void shading(const prt_panel_model *m, prt_view_state *s)
{
    if (!prt_ui_section("Shading", true))
        return;
    prt_ui_label("Policy");
    for (int p = 0; p < PRT_POLICY_COUNT; p++) {
        prt_ui_same_line(-1);
        prt_ui_disabled_begin(!(m->stored >> p & 1u));
        if (prt_ui_radio(prt_policy_name((prt_policy)p), s->policy_index == p))
            prt_view_set_policy(s, p);
        prt_ui_disabled_end();
    }
    bool glossy = s->glossy_on;
    if (prt_ui_checkbox("Glossy term", &glossy)) {
        s->glossy_on = glossy;
        s->changed = true;
    }
    /* Every slider is drawn each frame (no short circuit). */
    bool moved = prt_ui_slider("Diffuse weight", &s->diffuse_weight, 0, 4, "%.2f");
    moved = prt_ui_slider("Glossy weight", &s->glossy_weight, 0, 4, "%.2f") || moved;
    moved = prt_ui_slider("Exposure", &s->exposure_ev, -16, 16, "%+.1f EV") || moved;
    if (moved)
        s->changed = true;
    prt_ui_label("SH window");
    for (int w = 0; w < 3; w++) {
        prt_ui_same_line(-1);
        if (prt_ui_radio(windows[w], s->sh_window == w)) {
            s->sh_window = w;
            s->changed = true;
        }
    }
}

static void environments(const prt_panel_model *m, prt_view_state *s)
{
    for (int i = 0; i < m->envs->count; i++) {
        prt_env_status st = prt_env_loader_status(m->envs, i);
        float uv[4] = {0, 0, 0, 0};
        int image = prt_lightview_uv(m->light, PRT_LIGHTVIEW_THUMB, i, uv) ? PRT_PANEL_IMAGE_ATLAS : -1;
        char label[160];
        const char *note = st == PRT_ENV_PENDING ? "  (loading)" : st == PRT_ENV_FAILED ? "  (unreadable)" : "";
        const char *showing = i != m->shown_env && i == s->env_index ? "  (next)" : "";
        snprintf(label, sizeof label, "%s%s%s##map%d", m->envs->slots[i].name, note, showing, i);
        prt_ui_disabled_begin(st == PRT_ENV_FAILED);
        if (prt_ui_image_row(label, i == m->shown_env, image, THUMB_W, THUMB_H, uv) && s->env_index != i) {
            s->env_index = i; /* shown once loaded, as N/B */
            s->changed = true;
        }
        prt_ui_disabled_end();
    }
}

static void light(const prt_panel_model *m, prt_view_state *s)
{
    if (!prt_ui_section("Light", true))
        return;
    environments(m, s);
    double a[3];
    prt_view_rot_to_angles(s->env_rot, a);
    if (prt_ui_angles("Light rotation", a)) {
        prt_view_rot_from_angles(a, s->env_rot);
        s->changed = true;
    }
    prt_view_rot_to_angles(s->object_rot, a);
    if (prt_ui_angles("Object rotation", a)) {
        prt_view_rot_from_angles(a, s->object_rot);
        s->changed = true;
    }
    if (prt_ui_button("Reset view"))
        prt_view_key(s, PRT_KEY_R, false);
    prt_ui_same_line(-1);
    prt_ui_text_dim("angles: yaw about +Y, pitch +X, roll +Z");

    /* The light as the renderer sees it, beside the map. */
    prt_ui_separator();
    const prt_lightview *lv = m->light;
    prt_ui_text("Map, rotated");
    prt_ui_same_line_at(PREVIEW_W + 12);
    prt_ui_text("Order %d SH, %s", m->order, s->sh_window ? windows[s->sh_window] : "no window");
    float uv[4];
    prt_lightview_uv(lv, PRT_LIGHTVIEW_MAP, 0, uv);
    prt_ui_image(PRT_PANEL_IMAGE_ATLAS, PREVIEW_W, PREVIEW_H, uv);
    prt_ui_same_line(8);
    prt_lightview_uv(lv, PRT_LIGHTVIEW_SH, 0, uv);
    prt_ui_image(PRT_PANEL_IMAGE_ATLAS, PREVIEW_W, PREVIEW_H, uv);
    if (lv->valid) {
        char text[96];
        snprintf(text, sizeof text, "negative (ringing) on %.1f%% of the sphere", 100 * lv->negative_fraction);
        prt_ui_legend(NEGATIVE_COLOR, text);
        prt_ui_text_dim("lowest value %.0f%% of the highest", 100 * lv->min_over_max);
    }
}

static int compare_floats(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return x < y ? -1 : x > y;
}

/* The graph's top: the next of 1, 2, 5 x 10^k above nearly all frames (a
 * few slow ones, such as the first, are clipped rather than flattening
 * the rest). */
static float graph_top(const float *values)
{
    float totals[PRT_TIMING_HISTORY];
    int n = 0;
    for (int i = 0; i < PRT_TIMING_HISTORY; i++) {
        float sum = 0;
        for (int k = 0; k < PRT_TIMING_SERIES; k++)
            sum += values[k * PRT_TIMING_HISTORY + i];
        if (sum > 0)
            totals[n++] = sum;
    }
    if (n == 0)
        return 1;
    qsort(totals, (size_t)n, sizeof *totals, compare_floats);
    float top = totals[(n - 1) * 95 / 100];
    if (!(top > 0))
        return 1;
    double p = pow(10, floor(log10(top)));
    return (float)(top <= p ? p : top <= 2 * p ? 2 * p : top <= 5 * p ? 5 * p : 10 * p);
}

static void frame(const prt_panel_model *m, prt_view_state *s)
{
    if (!prt_ui_section("Frame", true))
        return;
    const prt_timing *t = m->timing;
    static float values[PRT_TIMING_SERIES * PRT_TIMING_HISTORY];
    prt_timing_series_copy(t, values);
    float top = graph_top(values);
    char label[96];
    snprintf(label, sizeof label, "last %d frames, top %g ms", PRT_TIMING_HISTORY, (double)top);
    prt_ui_stacked_graph(label, values, PRT_TIMING_SERIES, PRT_TIMING_HISTORY, series_colors, top, GRAPH_H);
    double total = 0;
    for (int k = 0; k < PRT_TIMING_SERIES; k++) {
        char text[64];
        snprintf(text, sizeof text, "%s %.2f ms", series_names[k], t->mean[k]);
        if (k % 2)
            prt_ui_same_line_at(PANEL_W * 0.56f);
        prt_ui_legend(series_colors[k], text);
        total += t->mean[k];
    }
    if (!t->pool)
        prt_ui_text_dim("(no GPU timestamps on this queue: wall time only)");
    prt_ui_text("%.2f ms a frame (%.0f fps), %ux%u", total, total > 0 ? 1000 / total : 0.0, m->width, m->height);
    bool vsync = s->vsync;
    if (prt_ui_checkbox("vsync", &vsync))
        s->vsync = vsync;
    prt_ui_same_line(16);
    bool always = s->always_relight;
    if (prt_ui_checkbox("Relight every frame", &always))
        s->always_relight = always;
    if (prt_ui_button("Screenshot"))
        s->screenshot_requests++;
    prt_ui_same_line(-1);
    prt_ui_text_dim("%s", m->last_screenshot[0] ? m->last_screenshot : "linear EXR of the frame (P)");
}

static void file(const prt_panel_model *m)
{
    if (!prt_ui_section("File", false))
        return;
    const prt_file *f = m->file;
    const prt_scene *sc = &f->scene;
    char size[32];
    format_bytes((double)m->file_bytes, size, sizeof size);
    prt_ui_text("%s, %s", base_name(m->path), size);
    prt_ui_text("%u vertices, %u triangles, %u materials", sc->vertex_count, sc->triangle_count, sc->material_count);
    double value = f->stored_half ? 2 : 4;
    for (uint32_t i = 0; i < f->transfer_count; i++) {
        const prt_transfer *t = &f->transfers[i];
        double n2 = (double)t->order * t->order;
        char bytes[32];
        format_bytes(value * t->channels * n2 * ((double)t->vertex_count + (double)t->glossy_count * n2), bytes,
                     sizeof bytes);
        char bounces[32] = "";
        if (prt_policy_interreflects(t->policy))
            snprintf(bounces, sizeof bounces, ", %d bounce%s", t->bounces, t->bounces == 1 ? "" : "s");
        prt_ui_text("%s: order %d, %s, %d samples%s", prt_policy_name(t->policy), t->order,
                    t->channels == 3 ? "RGB" : "1 channel", t->samples, bounces);
        prt_ui_text_dim("    %u glossy vertices, transfer %s", t->glossy_count, bytes);
    }
    if (f->stored_half && f->transfer_count > 0)
        prt_ui_text("Values float16 (max relative error %.2g)", (double)f->transfers[0].half_max_rel_error);
    else
        prt_ui_text("Values float32");
    prt_ui_text_dim("No fitted or compressed transfer (not in .prt version 1)");
}

void prt_panel_draw(const prt_panel_model *m, prt_view_state *s)
{
    if (prt_ui_panel_begin("prt view", PANEL_X, PANEL_Y, PANEL_W)) {
        prt_ui_text("%s  |  order %d  |  %s", base_name(m->path), m->order,
                    prt_policy_name((prt_policy)s->policy_index));
        prt_ui_text_dim("Tab or F1 hides the panel; every key still works");
        shading(m, s);
        light(m, s);
        frame(m, s);
        file(m);
    }
    prt_ui_panel_end();
}
