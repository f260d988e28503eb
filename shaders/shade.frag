#version 450
/* Exit radiance (CONVENTIONS.md "Shading model"), in object space:
 *   rho_d(p) * (interpolated sum_i T_i L_i)
 * + k_s * sum_lm f_l c_lm(p) Y_lm(R),  R = 2 (n.v) n - v,
 * rho_d = material x vertex colour x base-colour texture (sRGB decoded by
 * the image format), c(p) the barycentric blend of the corners' c = M L,
 * f_l the Phong lobe's zonal factors. Back faces reach here only for
 * double-sided materials; they use the flipped normal. */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

layout(constant_id = 0) const int SH_ORDER = 3;
layout(constant_id = 1) const int TEXTURES = 1;

#include "sh_eval.glsl"

PRT_FRAME_BLOCK(PRT_SHADE_BIND_FRAME)
layout(std430, set = 0, binding = PRT_SHADE_BIND_GLOSSY) readonly buffer Glossy { float gc[]; };
layout(std430, set = 0, binding = PRT_SHADE_BIND_MATERIALS) readonly buffer Materials { prt_gpu_material mats[]; };
layout(set = 0, binding = PRT_SHADE_BIND_TEXTURES) uniform sampler2D tex[TEXTURES];
layout(push_constant) uniform Push { uint material; uint flags; } pc;

layout(location = 0) in vec3 i_pos;
layout(location = 1) in vec3 i_nrm;
layout(location = 2) in vec2 i_uv;
layout(location = 3) in vec4 i_col;
layout(location = 4) in vec3 i_dif;
layout(location = 5) in vec3 i_bary;
layout(location = 6) flat in ivec3 i_slots;

layout(location = 0) out vec4 o_color;

vec3 coeff(int s, int j)
{
    uint b = (uint(s) * uint(SH_ORDER * SH_ORDER) + uint(j)) * 3u;
    return vec3(gc[b], gc[b + 1u], gc[b + 2u]);
}

void main()
{
    prt_gpu_material m = mats[pc.material];
    vec3 n = normalize(i_nrm);
    if (!gl_FrontFacing)
        n = -n;
    vec3 rho = m.rho_d.rgb * i_col.rgb;
    if (m.info.x >= 0)
        rho *= texture(tex[m.info.x], i_uv).rgb;
    vec3 color = frame.weights.x * rho * i_dif;
    if (m.info.z != 0 && min(i_slots.x, min(i_slots.y, i_slots.z)) >= 0) {
        vec3 v = normalize(frame.cam_pos_obj.xyz - i_pos);
        vec3 r = 2.0 * dot(n, v) * n - v;
        prt_sh_eval(normalize(r));
        vec3 acc = vec3(0.0);
        for (int l = 0; l < SH_ORDER; l++) {
            float f = m.phong[l / 4][l % 4];
            for (int k = -l; k <= l; k++) {
                int j = l * (l + 1) + k;
                vec3 c = i_bary.x * coeff(i_slots.x, j) + i_bary.y * coeff(i_slots.y, j) +
                         i_bary.z * coeff(i_slots.z, j);
                acc += (f * prt_sh_y[j]) * c;
            }
        }
        color += frame.weights.y * m.k_s.rgb * acc;
    }
    o_color = vec4(color, 1.0);
}
