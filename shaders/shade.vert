#version 450
/* The mesh, drawn indexed per material, in object space; positions go to
 * the world through the model matrix (the object rotation). The relight
 * outputs arrive as vertex attributes: the diffuse exit (times the vertex
 * colour, which only scales rho_d) and, for glossy variants (PRT_SH_ORDER >
 * 0, set by the build: one source, one SPIR-V per order), the per-vertex
 * coefficients c = M L, passed on as varyings so the rasteriser interpolates
 * them (perspective-correct: the barycentric blend of the corners' c). */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

PRT_FRAME_BLOCK(PRT_SHADE_BIND_FRAME)

layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_nrm;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec4 a_col;
layout(location = 4) in vec4 a_dif;
#if PRT_SH_ORDER > 0
layout(location = 5) in vec4 a_gc[PRT_GPU_GLOSSY_VEC4(PRT_SH_ORDER)];
layout(location = 3) out vec4 o_gc[PRT_GPU_GLOSSY_VEC4(PRT_SH_ORDER)];
#endif

layout(location = 0) out vec4 o_pos_u;
layout(location = 1) out vec4 o_nrm_v;
layout(location = 2) out vec3 o_dif;

void main()
{
    o_pos_u = vec4(a_pos, a_uv.x);
    o_nrm_v = vec4(a_nrm, a_uv.y);
    o_dif = a_dif.rgb * a_col.rgb;
#if PRT_SH_ORDER > 0
    for (int q = 0; q < PRT_GPU_GLOSSY_VEC4(PRT_SH_ORDER); q++)
        o_gc[q] = a_gc[q];
#endif
    gl_Position = frame.proj * (frame.view * (frame.model * vec4(a_pos, 1.0)));
}
