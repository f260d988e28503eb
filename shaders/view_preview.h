/* prt view's panel previews (view_preview.vert/.frag; src/view/preview.c):
 * one textured rectangle of the light-view atlas per draw, everything in
 * push constants. Shared by C and GLSL. */
#ifndef PRT_VIEW_PREVIEW_SHARED_H
#define PRT_VIEW_PREVIEW_SHARED_H

/* rect: x0, y0, x1, y1 in normalised device coordinates; uv: the atlas
 * coordinates at its corners; scale.x: the exposure 2^EV. */
#ifdef VULKAN
layout(push_constant) uniform PreviewPush {
    vec4 rect;
    vec4 uv;
    vec4 scale;
} pc;
#else
typedef struct prt_view_preview_push {
    float rect[4];
    float uv[4];
    float scale[4];
} prt_view_preview_push;
_Static_assert(sizeof(prt_view_preview_push) == 48, "push constant layout");
#endif

#endif
