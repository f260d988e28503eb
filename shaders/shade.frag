#version 450
/* Exit radiance (CONVENTIONS.md "Shading model"), in object space:
 *   rho_d(p) * (interpolated vertex colour x sum_i T_i L_i)
 * + k_s * sum_lm f_l c_lm(p) Y_lm(R),  R = 2 (n.v) n - v,
 * rho_d = material x base-colour texture (sRGB decoded by the image format)
 * x vertex colour, c(p) the interpolated c = M L, f_l the Phong lobe's zonal
 * factors. Back faces reach here only for double-sided materials; they use
 * the flipped normal. PRT_SH_ORDER = 0: a diffuse-only variant. */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

layout(constant_id = 0) const int TEXTURES = 1;

PRT_FRAME_BLOCK(PRT_SHADE_BIND_FRAME)
layout(set = 0, binding = PRT_SHADE_BIND_TEXTURES) uniform sampler2D tex[TEXTURES];
layout(push_constant) uniform Push { prt_gpu_material m; } pc;

layout(location = 0) in vec4 i_pos_u;
layout(location = 1) in vec4 i_nrm_v;
layout(location = 2) in vec3 i_dif;
#if PRT_SH_ORDER > 0
layout(location = 3) in vec4 i_gc[PRT_GPU_GLOSSY_VEC4(PRT_SH_ORDER)];
const int SH_ORDER = PRT_SH_ORDER;
#include "sh_eval.glsl"

float gc(int e)
{
    return i_gc[e / 4][e % 4];
}
#endif

layout(location = 0) out vec4 o_color;

void main()
{
    prt_gpu_material m = pc.m;
    vec3 rho = m.rho_d.rgb;
    if (m.info.x >= 0)
        rho *= texture(tex[m.info.x], vec2(i_pos_u.w, i_nrm_v.w)).rgb;
    vec3 color = frame.weights.x * rho * i_dif;
#if PRT_SH_ORDER > 0
    if (m.info.z != 0) {
        vec3 n = normalize(i_nrm_v.xyz);
        if (!gl_FrontFacing)
            n = -n;
        vec3 v = normalize(frame.cam_pos_obj.xyz - i_pos_u.xyz);
        vec3 r = 2.0 * dot(n, v) * n - v;
        prt_sh_eval(normalize(r));
        vec3 acc = vec3(0.0);
        for (int l = 0; l < SH_ORDER; l++) {
            vec3 band = vec3(0.0);
            for (int k = -l; k <= l; k++) {
                int j = l * (l + 1) + k;
                band += prt_sh_y[j] * vec3(gc(3 * j), gc(3 * j + 1), gc(3 * j + 2));
            }
            acc += m.phong[l / 4][l % 4] * band;
        }
        color += frame.weights.y * m.k_s.rgb * acc;
    }
#endif
    o_color = vec4(color, 1.0);
}
