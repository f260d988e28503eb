#version 450
/* Exit radiance (CONVENTIONS.md "Shading model"), in object space:
 *   rho_d(p) * (interpolated vertex colour x sum_i T_i L_i)
 * + k_s * sum_lm f_l c_lm(p) Y_lm(R),  R = 2 (n.v) n - v,
 * rho_d = material x base-colour texture (sRGB decoded by the image format)
 * x vertex colour; c(p) the blend of the triangle's corners' c = M L with
 * the barycentrics of the interpolated position p (the same weights the
 * rasteriser uses for every other varying); f_l the Phong lobe's zonal
 * factors. Back faces reach here only for double-sided materials; they use
 * the flipped normal. PRT_DIFFUSE_ONLY: the variant without the glossy term. */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

layout(constant_id = 0) const int TEXTURES = 1;
layout(constant_id = 1) const int SH_ORDER = 3;

PRT_FRAME_BLOCK(PRT_SHADE_BIND_FRAME)
layout(set = 0, binding = PRT_SHADE_BIND_TEXTURES) uniform sampler2D tex[TEXTURES];
layout(push_constant) uniform Push { prt_gpu_material m; uint first_triangle; } pc;

#if PRT_DIFFUSE_ONLY
layout(location = 0) in vec4 i_dif_u;
layout(location = 1) in float i_v;
#define UV vec2(i_dif_u.w, i_v)
#define DIF i_dif_u.rgb
#else
layout(set = 0, binding = PRT_SHADE_BIND_TRI_INDICES) uniform usamplerBuffer tri_indices;
layout(set = 0, binding = PRT_SHADE_BIND_POSITIONS) uniform samplerBuffer positions;
layout(set = 0, binding = PRT_SHADE_BIND_GLOSSY) uniform samplerBuffer glossy;
layout(location = 0) in vec4 i_pos_u;
layout(location = 1) in vec4 i_nrm_v;
layout(location = 2) in vec3 i_dif;
#define UV vec2(i_pos_u.w, i_nrm_v.w)
#define DIF i_dif
#include "sh_eval.glsl"
#endif

layout(location = 0) out vec4 o_color;

void main()
{
    prt_gpu_material m = pc.m;
    vec3 rho = m.rho_d.rgb;
    if (m.info.x >= 0)
        rho *= texture(tex[m.info.x], UV).rgb;
    vec3 color = frame.weights.x * rho * DIF;
#if !PRT_DIFFUSE_ONLY
    if (m.info.z != 0) {
        int tri = int(pc.first_triangle) + gl_PrimitiveID;
        ivec3 v = ivec3(texelFetch(tri_indices, 3 * tri).x, texelFetch(tri_indices, 3 * tri + 1).x,
                        texelFetch(tri_indices, 3 * tri + 2).x);
        vec3 p0 = texelFetch(positions, v.x).xyz, p1 = texelFetch(positions, v.y).xyz;
        vec3 p2 = texelFetch(positions, v.z).xyz;
        /* Barycentrics of p in its triangle (p lies in the plane). */
        vec3 e1 = p1 - p0, e2 = p2 - p0, d = i_pos_u.xyz - p0;
        float d11 = dot(e1, e1), d12 = dot(e1, e2), d22 = dot(e2, e2);
        float d1 = dot(d, e1), d2 = dot(d, e2), den = d11 * d22 - d12 * d12;
        float b1 = den != 0.0 ? (d22 * d1 - d12 * d2) / den : 0.0;
        float b2 = den != 0.0 ? (d11 * d2 - d12 * d1) / den : 0.0;
        vec3 b = vec3(1.0 - b1 - b2, b1, b2);

        vec3 n = normalize(i_nrm_v.xyz);
        if (!gl_FrontFacing)
            n = -n;
        vec3 view = normalize(frame.cam_pos_obj.xyz - i_pos_u.xyz);
        prt_sh_eval(normalize(2.0 * dot(n, view) * n - view));
        /* y_j f_l, then sum over the flattened [j][rgb] floats, texel by texel. */
        const int NC = SH_ORDER * SH_ORDER, GV4 = (3 * NC + 3) / 4;
        float w[4 * GV4];
        for (int l = 0; l < SH_ORDER; l++) {
            float f = m.phong[l / 4][l % 4];
            for (int k = -l; k <= l; k++) {
                int j = l * (l + 1) + k;
                w[3 * j] = w[3 * j + 1] = w[3 * j + 2] = f * prt_sh_y[j];
            }
        }
        for (int e = 3 * NC; e < 4 * GV4; e++)
            w[e] = 0.0;
        vec3 acc3 = vec3(0.0);
        for (int q = 0; q < GV4; q++) {
            vec4 c = b.x * texelFetch(glossy, v.x * GV4 + q) + b.y * texelFetch(glossy, v.y * GV4 + q) +
                     b.z * texelFetch(glossy, v.z * GV4 + q);
            /* float e = 4q + s belongs to coefficient e / 3, channel e % 3 */
            for (int s = 0; s < 4; s++) {
                int e = 4 * q + s;
                float t = c[s] * w[e];
                if (e % 3 == 0)
                    acc3.r += t;
                else if (e % 3 == 1)
                    acc3.g += t;
                else
                    acc3.b += t;
            }
        }
        color += frame.weights.y * m.k_s.rgb * acc3;
    }
#endif
    o_color = vec4(color, 1.0);
}
