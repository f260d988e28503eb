#version 450
/* The glossy term of the exit radiance (CONVENTIONS.md "Shading model"),
 * added onto shade.frag's diffuse term in the second subpass:
 *   k_s sum_lm f_l c_lm(p) Y_lm(R),  R = 2 (n.v) n - v,
 * in object space, f_l the Phong lobe's zonal factors, c(p) and n(p) the
 * blends of the triangle's corners' c = M L (relight.comp's output, by
 * glossy slot) and normals. Back faces (the ray meets the triangle from
 * behind: Moeller-Trumbore's det < 0) read their own side's c where the
 * file stores it (slot + BACK_GLOSSY).
 *
 * The visibility attachment names the glossy triangle this pixel shows
 * (shade.frag). p is where the pixel centre's camera ray meets that
 * triangle's plane, so its
 * barycentrics are the perspective-correct weights the rasteriser would
 * interpolate varyings with. Deferred this way, each glossy pixel is shaded
 * once, in whole 4x4 blocks of a full-screen triangle, instead of once per
 * covering tiny triangle (lavapipe shades every touched block whole) and
 * per overdrawn layer, and the mesh pass carries no 3 N^2 varyings.
 * The stencil test (PRT_STENCIL_GLOSSY: a glossy surface is seen) keeps the
 * pass to glossy pixels: lavapipe runs a shader for every lane of a 4x4
 * block it does not reject before the shader, so returning early inside
 * would save nothing, and it tests late unless told otherwise here
 * (input attachments; measured: ~12 ms a frame on the bunny at 512^2). */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

layout(early_fragment_tests) in;
layout(constant_id = PRT_SPEC_SHADE_ORDER) const int SH_ORDER = 3;
layout(constant_id = PRT_SPEC_SHADE_BACK_GLOSSY) const int BACK_GLOSSY = 0;

PRT_FRAME_BLOCK(PRT_SHADE_BIND_FRAME)
layout(set = 0, binding = PRT_SHADE_BIND_TRIANGLES) uniform usamplerBuffer triangles;
layout(set = 0, binding = PRT_SHADE_BIND_POSITIONS) uniform samplerBuffer positions;
layout(set = 0, binding = PRT_SHADE_BIND_NORMALS) uniform samplerBuffer normals;
layout(set = 0, binding = PRT_SHADE_BIND_GLOSSY) uniform samplerBuffer glossy;
layout(std430, set = 0, binding = PRT_SHADE_BIND_MATERIALS) readonly buffer Materials {
    prt_gpu_material materials[];
};
layout(input_attachment_index = 0, set = 1, binding = PRT_TARGET_BIND_VIS) uniform usubpassInput vis;

#include "camera_ray.glsl"
#include "sh_eval.glsl"

layout(location = 0) out vec4 o_color;

void main()
{
    uint id = subpassLoad(vis).x;
    uvec4 t = texelFetch(triangles, int(id - 1u));
    ivec3 v = ivec3(t.xyz);
    vec3 p0 = texelFetch(positions, v.x).xyz, p1 = texelFetch(positions, v.y).xyz;
    vec3 p2 = texelFetch(positions, v.z).xyz;

    /* The camera ray through this pixel centre, in object space. */
    vec3 d = transpose(mat3(frame.model)) * prt_camera_dir(gl_FragCoord.xy);
    vec3 o = frame.cam_pos_obj.xyz;
    /* Barycentrics where it meets the triangle's plane (Moeller-Trumbore). */
    vec3 e1 = p1 - p0, e2 = p2 - p0, pv = cross(d, e2), tv = o - p0, qv = cross(tv, e1);
    float det = dot(e1, pv), inv = det != 0.0 ? 1.0 / det : 0.0;
    float b1 = dot(tv, pv) * inv, b2 = dot(d, qv) * inv;
    vec3 b = vec3(1.0 - b1 - b2, b1, b2);
    vec3 p = b.x * p0 + b.y * p1 + b.z * p2;

    vec4 n0 = texelFetch(normals, v.x), n1 = texelFetch(normals, v.y), n2 = texelFetch(normals, v.z);
    vec3 n = normalize(b.x * n0.xyz + b.y * n1.xyz + b.z * n2.xyz);
    /* A back face (double-sided materials) would flip n: R stays. */
    vec3 view = normalize(o - p);
    prt_sh_eval(normalize(2.0 * dot(n, view) * n - view));

    /* c is 3 N^2 floats [j][rgb] in GV4 texels: float e = 4 q + s is
     * coefficient e / 3 of channel e % 3. The channel of lane s repeats
     * with q mod 3, so texels are weighted lane-wise and summed into three
     * accumulators by q mod 3, whose lanes are then sorted into r, g, b. */
    prt_gpu_material m = materials[t.w];
    const int NC = SH_ORDER * SH_ORDER, GV4 = (3 * NC + 3) / 4;
    float fy[NC];
    for (int l = 0; l < SH_ORDER; l++)
        for (int k = -l; k <= l; k++)
            fy[l * (l + 1) + k] = m.phong[l / 4][l % 4] * prt_sh_y[l * (l + 1) + k];
    /* Corners without a glossy slot (w = -1) have c = 0. */
    ivec3 slot = ivec3(n0.w, n1.w, n2.w);
    if (BACK_GLOSSY > 0 && det < 0.0)
        slot = ivec3(slot.x >= 0 ? slot.x + BACK_GLOSSY : -1, slot.y >= 0 ? slot.y + BACK_GLOSSY : -1,
                     slot.z >= 0 ? slot.z + BACK_GLOSSY : -1);
    vec3 bc = vec3(slot.x >= 0 ? b.x : 0.0, slot.y >= 0 ? b.y : 0.0, slot.z >= 0 ? b.z : 0.0);
    ivec3 g = max(slot, ivec3(0)) * GV4;
    vec4 acc[3] = vec4[3](vec4(0.0), vec4(0.0), vec4(0.0));
    for (int q = 0; q < GV4; q++) {
        vec4 c = bc.x * texelFetch(glossy, g.x + q) + bc.y * texelFetch(glossy, g.y + q) +
                 bc.z * texelFetch(glossy, g.z + q);
        vec4 w;
        for (int s = 0; s < 4; s++)
            w[s] = 4 * q + s < 3 * NC ? fy[(4 * q + s) / 3] : 0.0;
        acc[q % 3] += c * w;
    }
    vec3 rgb = vec3(acc[0].x + acc[0].w + acc[1].z + acc[2].y, acc[0].y + acc[1].x + acc[1].w + acc[2].z,
                    acc[0].z + acc[1].y + acc[2].x + acc[2].w);
    o_color = vec4(frame.weights.y * m.k_s.rgb * rgb, 0.0);
}
