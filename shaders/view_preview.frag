#version 450
/* prt view's panel previews: linear radiance from the light-view atlas
 * times the exposure, sRGB-encoded as the display pass does (here for a
 * UNORM swapchain, by the hardware for an *_SRGB one). Where the SH
 * reconstruction is negative (ringing) the texel is drawn purple, brighter
 * the more negative, so the lobes show even against a dark map. */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"
#include "view_preview.h"

layout(constant_id = PRT_SPEC_DISPLAY_ENCODE_SRGB) const bool ENCODE_SRGB = false;

layout(set = 0, binding = 0) uniform sampler2D atlas;

layout(location = 0) in vec2 v_uv;
layout(location = 0) out vec4 o_color;

float srgb(float x)
{
    x = clamp(x, 0.0, 1.0);
    return x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1.0 / 2.4) - 0.055;
}

void main()
{
    vec3 t = texture(atlas, v_uv).rgb;
    float lum = dot(t, vec3(0.2126, 0.7152, 0.0722));
    vec3 c = t * pc.scale.x;
    if (lum < 0.0)
        c = vec3(0.55, 0.1, 0.75) * (0.4 + 0.6 * clamp(-lum * pc.scale.x, 0.0, 1.0));
    if (ENCODE_SRGB)
        c = vec3(srgb(c.r), srgb(c.g), srgb(c.b));
    o_color = vec4(c, 1.0);
}
