#version 450
/* The mesh, drawn indexed per material, in object space; positions go to
 * the world through the model matrix (the object rotation). The relight
 * output arrives as a vertex attribute: the diffuse exit (times the vertex
 * colour, which only scales rho_d). PRT_DIFFUSE_ONLY (a second compilation
 * of this source) passes only what diffuse shading reads: lavapipe's
 * per-triangle setup cost grows with every interpolated component. */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

PRT_FRAME_BLOCK(PRT_SHADE_BIND_FRAME)

layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec4 a_col;
layout(location = 4) in vec4 a_dif;

#if PRT_DIFFUSE_ONLY
layout(location = 0) out vec4 o_dif_u;
layout(location = 1) out float o_v;
#else
layout(location = 0) out vec4 o_pos_u;
layout(location = 1) out vec4 o_nrm_v;
layout(location = 2) out vec3 o_dif;
#endif

void main()
{
#if PRT_DIFFUSE_ONLY
    o_dif_u = vec4(a_dif.rgb * a_col.rgb, a_uv.x);
    o_v = a_uv.y;
#else
    o_pos_u = vec4(a_pos, a_uv.x);
    o_nrm_v = vec4(a_nrm, a_uv.y);
    o_dif = a_dif.rgb * a_col.rgb;
#endif
    gl_Position = frame.proj * (frame.view * (frame.model * vec4(a_pos, 1.0)));
}
