#version 450
/* The environment itself behind the scene: the camera ray of this pixel
 * centre (camera_ray.glsl) taken back to the unrotated map (R_env^-1 d) and
 * looked up in the full-resolution lat-long map without filtering (the
 * texel whose solid angle contains the direction, the same
 * piecewise-constant map the SH projection integrates). Drawn first in
 * scenes without glossy materials; in the others after the mesh, where the
 * stencil says nothing was drawn. Alpha 0: not covered. */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

/* Stencil-rejected blocks (glossy scenes) skip the shader. */
layout(early_fragment_tests) in;

PRT_FRAME_BLOCK(PRT_SHADE_BIND_FRAME)
layout(set = 0, binding = PRT_SHADE_BIND_ENV) uniform sampler2D env;

#include "camera_ray.glsl"

layout(location = 0) out vec4 o_color;

void main()
{
    vec3 d = mat3(frame.env_inv) * prt_camera_dir(gl_FragCoord.xy);
    const float PI = 3.14159265358979;
    float u = 0.5 + atan(d.z, d.x) / (2.0 * PI);
    float v = acos(clamp(d.y, -1.0, 1.0)) / PI;
    ivec2 size = textureSize(env, 0);
    int i = clamp(int(floor(u * float(size.x))), 0, size.x - 1);
    int j = clamp(int(floor(v * float(size.y))), 0, size.y - 1);
    o_color = vec4(texelFetch(env, ivec2(i, j), 0).rgb, 0.0);
}
