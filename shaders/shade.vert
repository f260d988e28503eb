#version 450
/* Vertex pulling for non-indexed draws: vertex k of the draw is corner k % 3
 * of triangle k / 3 of the material-sorted index list. Each corner also
 * passes the glossy slots of all three corners (flat) and its barycentric
 * unit vector (perspective-correct after interpolation), so shade.frag can
 * interpolate the per-vertex glossy coefficients it fetches itself. */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

PRT_FRAME_BLOCK(PRT_SHADE_BIND_FRAME)
layout(std430, set = 0, binding = PRT_SHADE_BIND_INDICES) readonly buffer Indices { uint idx[]; };
layout(std430, set = 0, binding = PRT_SHADE_BIND_POSITIONS) readonly buffer Positions { float pos[]; };
layout(std430, set = 0, binding = PRT_SHADE_BIND_NORMALS) readonly buffer Normals { float nrm[]; };
layout(std430, set = 0, binding = PRT_SHADE_BIND_UVS) readonly buffer Uvs { float uvs[]; };
layout(std430, set = 0, binding = PRT_SHADE_BIND_COLORS) readonly buffer Colors { float cols[]; };
layout(std430, set = 0, binding = PRT_SHADE_BIND_DIFFUSE) readonly buffer Diffuse { vec4 dif[]; };
layout(std430, set = 0, binding = PRT_SHADE_BIND_SLOTS) readonly buffer Slots { int slot[]; };
layout(push_constant) uniform Push { uint material; uint flags; } pc;

layout(location = 0) out vec3 o_pos;
layout(location = 1) out vec3 o_nrm;
layout(location = 2) out vec2 o_uv;
layout(location = 3) out vec4 o_col;
layout(location = 4) out vec3 o_dif;
layout(location = 5) out vec3 o_bary;
layout(location = 6) flat out ivec3 o_slots;

void main()
{
    uint tri = uint(gl_VertexIndex) / 3u, corner = uint(gl_VertexIndex) % 3u;
    uint v = idx[gl_VertexIndex];
    vec3 p = vec3(pos[3u * v], pos[3u * v + 1u], pos[3u * v + 2u]);
    o_pos = p;
    o_nrm = vec3(nrm[3u * v], nrm[3u * v + 1u], nrm[3u * v + 2u]);
    o_uv = (pc.flags & PRT_SHADE_HAS_UVS) != 0u ? vec2(uvs[2u * v], uvs[2u * v + 1u]) : vec2(0.0);
    o_col = (pc.flags & PRT_SHADE_HAS_COLORS) != 0u
                ? vec4(cols[4u * v], cols[4u * v + 1u], cols[4u * v + 2u], cols[4u * v + 3u])
                : vec4(1.0);
    o_dif = dif[v].rgb;
    o_bary = vec3(corner == 0u ? 1.0 : 0.0, corner == 1u ? 1.0 : 0.0, corner == 2u ? 1.0 : 0.0);
    o_slots = ivec3(slot[idx[3u * tri]], slot[idx[3u * tri + 1u]], slot[idx[3u * tri + 2u]]);
    gl_Position = frame.proj * (frame.view * (frame.model * vec4(p, 1.0)));
}
