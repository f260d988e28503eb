#version 450
/* prt view's display pass: one texel of the float frame per window pixel
 * (same size, no filtering), scaled by the exposure 2^EV, and sRGB-encoded
 * here when the swapchain format is UNORM (an *_SRGB format is encoded by
 * the hardware on write). The float frame itself stays linear: it is what
 * screenshots save. */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

layout(constant_id = PRT_SPEC_DISPLAY_ENCODE_SRGB) const bool ENCODE_SRGB = false;

layout(set = 0, binding = 0) uniform sampler2D frame_image;
layout(push_constant) uniform Push { float scale; } pc;

layout(location = 0) out vec4 o_color;

float srgb(float x)
{
    x = clamp(x, 0.0, 1.0);
    return x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1.0 / 2.4) - 0.055;
}

void main()
{
    vec3 c = texelFetch(frame_image, ivec2(gl_FragCoord.xy), 0).rgb * pc.scale;
    if (ENCODE_SRGB)
        c = vec3(srgb(c.r), srgb(c.g), srgb(c.b));
    o_color = vec4(c, 1.0);
}
