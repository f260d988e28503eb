/* prt view's panel overlay (overlay.h). */
#include "view/overlay.h"

#include <string.h>

bool prt_overlay_create(prt_overlay *o, prt_window *w, prt_gpu *gpu, const prt_overlay_params *p, prt_error *err)
{
    memset(o, 0, sizeof *o);
    o->gpu = gpu;
    o->fixed_scale = p->scale > 0;
    if (p->script) {
        if (!prt_ui_script_parse(p->script, &o->script, err))
            return false;
        o->scripted = true;
    }
    float scale = o->fixed_scale ? p->scale : prt_window_content_scale(w);
    if (!prt_lightview_create(&o->light, p->env_count, err) ||
        !prt_preview_create(&o->preview, gpu, PRT_LIGHTVIEW_ATLAS_W, PRT_LIGHTVIEW_ATLAS_H, p->frame_slots, err) ||
        !prt_ui_create(&o->ui, w->glfw, scale, err)) {
        prt_overlay_destroy(o);
        return false;
    }
    prt_ui_set_image_fn(o->ui, prt_preview_draw, &o->preview);
    w->ui = o->ui;
    return true;
}

bool prt_overlay_attach(prt_overlay *o, const prt_display *d, const prt_window *w, prt_error *err)
{
    return prt_ui_attach(o->ui, o->gpu, d->pass, w->format, w->image_count, err) &&
           prt_preview_attach(&o->preview, d->pass, w->format, w->hw_srgb, err);
}

/* Thumbnails of maps loaded since, and the previews of what is lit now. */
static void refresh_light(prt_overlay *o, const prt_panel_model *m, const prt_view_state *s)
{
    prt_env_loader *l = m->envs;
    for (int i = 0; i < l->count && i < PRT_LIGHTVIEW_MAX_THUMBS; i++)
        if (!o->light.has_thumb[i] && prt_env_loader_status(l, i) == PRT_ENV_READY)
            prt_lightview_thumbnail(&o->light, i, &l->slots[i].small); /* a ready slot is never written again */
    const prt_env_slot *shown = &l->slots[m->shown_env];
    prt_lightview_update(&o->light, m->shown_env, &shown->small, shown->coeffs, m->order, s->env_rot,
                         s->sh_window);
}

bool prt_overlay_frame(prt_overlay *o, prt_window *w, const prt_display *d, prt_panel_model *m, prt_view_state *s,
                       prt_error *err)
{
    if (w->scale_changed) {
        w->scale_changed = false;
        if (!o->fixed_scale) {
            prt_ui_set_scale(o->ui, prt_window_content_scale(w));
            if (!prt_overlay_attach(o, d, w, err)) /* rebuilds the fonts */
                return false;
        }
    }
    if (o->scripted && !prt_ui_script_step(&o->script, o->ui, err))
        return false;
    m->light = &o->light;
    if (s->ui_visible)
        refresh_light(o, m, s);
    prt_ui_begin_frame(o->ui);
    if (s->ui_visible)
        prt_panel_draw(m, s);
    prt_ui_end_frame(o->ui, s->ui_visible);
    return true;
}

void prt_overlay_record_upload(prt_overlay *o, VkCommandBuffer cmd, int slot)
{
    if (o->light.dirty) {
        prt_preview_upload(&o->preview, cmd, slot, o->light.atlas);
        o->light.dirty = false;
    }
}

bool prt_overlay_record(prt_overlay *o, VkCommandBuffer cmd, VkExtent2D extent, float exposure, prt_error *err)
{
    prt_preview_frame(&o->preview, extent, exposure);
    return prt_ui_record(o->ui, cmd, err);
}

bool prt_overlay_script_done(const prt_overlay *o)
{
    return !o->scripted || prt_ui_script_done(&o->script);
}

void prt_overlay_destroy(prt_overlay *o)
{
    if (!o)
        return;
    prt_ui_destroy(o->ui);
    prt_preview_destroy(&o->preview);
    prt_lightview_destroy(&o->light);
    memset(o, 0, sizeof *o);
}
