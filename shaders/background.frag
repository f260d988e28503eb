#version 450
/* The environment itself behind the scene (camera_ray.glsl), drawn first in
 * scenes without glossy materials (glossy.frag fills it in the others).
 * Alpha 0: not covered. */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

PRT_FRAME_BLOCK(PRT_SHADE_BIND_FRAME)
layout(set = 0, binding = PRT_SHADE_BIND_ENV) uniform sampler2D env;

#include "camera_ray.glsl"

layout(location = 0) out vec4 o_color;

void main()
{
    o_color = vec4(prt_env_radiance(prt_camera_dir(gl_FragCoord.xy)), 0.0);
}
