#version 450
/* The diffuse term of the exit radiance (CONVENTIONS.md "Shading model"):
 *   rho_d(p) x (interpolated vertex colour x sum_i T_i L_i),
 * rho_d = material x base-colour texture (sRGB decoded by the image format).
 * The glossy term is glossy.frag's, in the next subpass: PRT_VISIBILITY (the
 * compilation for scenes with glossy materials) also writes which glossy
 * triangle this pixel shows (prt_gpu_shared.h);
 * the draw's stencil reference marks the pixel glossy or not.
 * Back faces reach here only for double-sided materials; they show their
 * own side's transfer where the file stores it (shade.vert). */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

layout(constant_id = PRT_SPEC_SHADE_TEXTURES) const int TEXTURES = 1;

PRT_FRAME_BLOCK(PRT_SHADE_BIND_FRAME)
layout(set = 0, binding = PRT_SHADE_BIND_TEXTURES) uniform sampler2D tex[TEXTURES];
layout(push_constant) uniform Push { prt_gpu_material m; } pc;

layout(location = 0) in vec4 i_dif_u;
layout(location = 1) in float i_v;
layout(location = 3) in vec3 i_dif_back;
#if PRT_VISIBILITY
layout(location = 2) flat in uint i_tri;
layout(location = 1) out uint o_vis;
#endif
layout(location = 0) out vec4 o_color;

void main()
{
    prt_gpu_material m = pc.m;
    vec3 rho = m.rho_d.rgb;
    if (m.info.x >= 0)
        rho *= texture(tex[m.info.x], vec2(i_dif_u.w, i_v)).rgb;
    o_color = vec4(frame.weights.x * rho * (gl_FrontFacing ? i_dif_u.rgb : i_dif_back), 1.0);
#if PRT_VISIBILITY
    o_vis = m.info.z != 0 ? i_tri + 1u : 0u;
#endif
}
