/* The world direction of the camera ray through pixel px (gl_FragCoord.xy:
 * pixel centres at +0.5, y down), exactly as prt_camera_ray builds it.
 * Needs PRT_FRAME_BLOCK. */
vec3 prt_camera_dir(vec2 px)
{
    float sx = (2.0 * px.x / frame.viewport.x - 1.0) * frame.cam_u.w;
    float sy = (1.0 - 2.0 * px.y / frame.viewport.y) * frame.cam_v.w;
    return normalize(sx * frame.cam_u.xyz + sy * frame.cam_v.xyz - frame.cam_w.xyz);
}
