/* The world direction of the camera ray through pixel px (gl_FragCoord.xy:
 * pixel centres at +0.5, y down), exactly as prt_camera_ray builds it, and
 * the environment seen along a direction: the full-resolution lat-long map
 * without filtering (the texel whose solid angle contains the direction,
 * the same piecewise-constant map the SH projection integrates), after
 * taking the direction back to the unrotated map (R_env^-1 d). Needs
 * PRT_FRAME_BLOCK and, for prt_env_radiance, the sampler2D env. */
vec3 prt_camera_dir(vec2 px)
{
    float sx = (2.0 * px.x / frame.viewport.x - 1.0) * frame.cam_u.w;
    float sy = (1.0 - 2.0 * px.y / frame.viewport.y) * frame.cam_v.w;
    return normalize(sx * frame.cam_u.xyz + sy * frame.cam_v.xyz - frame.cam_w.xyz);
}

vec3 prt_env_radiance(vec3 world_dir)
{
    vec3 d = mat3(frame.env_inv) * world_dir;
    const float PI = 3.14159265358979;
    float u = 0.5 + atan(d.z, d.x) / (2.0 * PI);
    float v = acos(clamp(d.y, -1.0, 1.0)) / PI;
    ivec2 size = textureSize(env, 0);
    int i = clamp(int(floor(u * float(size.x))), 0, size.x - 1);
    int j = clamp(int(floor(v * float(size.y))), 0, size.y - 1);
    return texelFetch(env, ivec2(i, j), 0).rgb;
}
