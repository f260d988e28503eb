#version 450
/* prt view's panel previews: one rectangle (two triangles) from push
 * constants (view_preview.h). */
#extension GL_GOOGLE_include_directive : require
#include "view_preview.h"

layout(location = 0) out vec2 v_uv;

void main()
{
    const vec2 corners[6] = vec2[](vec2(0, 0), vec2(1, 0), vec2(0, 1), vec2(0, 1), vec2(1, 0), vec2(1, 1));
    vec2 c = corners[gl_VertexIndex];
    gl_Position = vec4(mix(pc.rect.xy, pc.rect.zw, c), 0.0, 1.0);
    v_uv = mix(pc.uv.xy, pc.uv.zw, c);
}
