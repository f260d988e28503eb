#version 450
/* The mesh, one draw per material, its data pulled from texel buffers
 * (position, uv, colour, diffuse exit = the relight output) by vertex.
 * PRT_VISIBILITY (the compilation for scenes with glossy materials) draws
 * without an index buffer: vertex k of a draw is corner k % 3 of triangle
 * k / 3 (firstVertex = 3 x the draw's first triangle) from the triangle
 * records, and the triangle goes to shade.frag's visibility output as a flat
 * varying; gl_PrimitiveID would need the geometryShader feature and costs
 * lavapipe ~4 ms a frame on the bunny. Otherwise the draw is indexed, so
 * that lavapipe's vertex cache shades each shared vertex once. Positions go
 * to the world through the model matrix (object rotation). A vertex with a
 * back side of its own (double-sided materials, every policy;
 * the row in the position's w, -1 for none) also passes the back side's
 * diffuse exit, which back faces show (shade.frag). */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

layout(constant_id = PRT_SPEC_SHADE_HAS_UVS) const bool HAS_UVS = false;
layout(constant_id = PRT_SPEC_SHADE_HAS_COLORS) const bool HAS_COLORS = false;

PRT_FRAME_BLOCK(PRT_SHADE_BIND_FRAME)
layout(set = 0, binding = PRT_SHADE_BIND_TRIANGLES) uniform usamplerBuffer triangles;
layout(set = 0, binding = PRT_SHADE_BIND_POSITIONS) uniform samplerBuffer positions;
layout(set = 0, binding = PRT_SHADE_BIND_UVS) uniform samplerBuffer uvs;
layout(set = 0, binding = PRT_SHADE_BIND_COLORS) uniform samplerBuffer colors;
layout(set = 0, binding = PRT_SHADE_BIND_DIFFUSE) uniform samplerBuffer diffuse;

/* Diffuse exit times vertex colour (which only scales rho_d), and the uv. */
layout(location = 0) out vec4 o_dif_u;
layout(location = 1) out float o_v;
layout(location = 3) out vec3 o_dif_back;
#if PRT_VISIBILITY
layout(location = 2) flat out uint o_tri;
#endif

void main()
{
#if PRT_VISIBILITY
    uint tri = uint(gl_VertexIndex) / 3u;
    int v = int(texelFetch(triangles, int(tri))[gl_VertexIndex % 3]);
#else
    int v = gl_VertexIndex; /* indexed draw: the vertex cache shades shared vertices once */
#endif
    vec3 col = HAS_COLORS ? texelFetch(colors, v).rgb : vec3(1.0);
    vec2 uv = HAS_UVS ? texelFetch(uvs, v).xy : vec2(0.0);
    vec4 pos = texelFetch(positions, v);
    vec3 front = texelFetch(diffuse, v).rgb;
    o_dif_u = vec4(front * col, uv.x);
    o_dif_back = (pos.w >= 0.0 ? texelFetch(diffuse, int(pos.w)).rgb : front) * col;
    o_v = uv.y;
#if PRT_VISIBILITY
    o_tri = tri;
#endif
    gl_Position = frame.proj * (frame.view * (frame.model * vec4(pos.xyz, 1.0)));
}
