#version 450
/* Per-vertex relighting: exit data = transfer x rotated environment light.
 *
 * GLOSSY = 0: out[v] = (sum_i T_ci L_ci)_c, one vec4 per vertex (rgb, 0).
 * GLOSSY = 1: for glossy item g of vertex v = gvert[g], the coefficients of
 *             L_in, c_j = sum_k M_cjk L_ck, as 3 N^2 floats [j][c] in
 *             GLOSSY_VEC4 vec4s at out[v * GLOSSY_VEC4] (the Phong lobe is
 *             applied per pixel in shade.frag, after interpolation).
 * With CHANNELS = 1 the one transfer channel multiplies each colour's light.
 *
 * The transfer arrives in chunks of `stride` items, each its own RGBA32F
 * texel buffer (so no binding exceeds the device's limits), laid out
 * structure-of-arrays by vec4: texel e of item i at e * stride + i, rows of
 * N^2 padded with zeros to K4 = ceil(N^2 / 4) texels. Diffuse e = c K4 + k4;
 * glossy e = (c N^2 + j) K4 + k4. Texel fetches are one vector gather per
 * lane on lavapipe, where storage-buffer loads are per component. */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

layout(constant_id = 0) const int ORDER = 3;
layout(constant_id = 1) const int CHANNELS = 1;
layout(constant_id = 2) const int GLOSSY = 0;

layout(local_size_x = PRT_RELIGHT_WG) in;

PRT_FRAME_BLOCK(PRT_RELIGHT_BIND_FRAME)
layout(set = 0, binding = PRT_RELIGHT_BIND_TRANSFER) uniform samplerBuffer T;
layout(std430, set = 0, binding = PRT_RELIGHT_BIND_OUT) writeonly buffer Out { vec4 o[]; };
layout(std430, set = 0, binding = PRT_RELIGHT_BIND_GVERT) readonly buffer GVert { uint gvert[]; };
layout(push_constant) uniform Push { uint first; uint count; uint stride; } pc;

const int NC = ORDER * ORDER;
const int K4 = (NC + 3) / 4;
const int P4 = PRT_GPU_MAX_COEFFS / 4; /* light plane stride */
const int GV4 = (3 * NC + 3) / 4;

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count)
        return;
    int S = int(pc.stride), ii = int(i);
    uint g = pc.first + i;
    if (GLOSSY == 0) {
        vec3 acc = vec3(0.0);
        for (int c = 0; c < CHANNELS; c++)
            for (int k4 = 0; k4 < K4; k4++) {
                vec4 t = texelFetch(T, (c * K4 + k4) * S + ii);
                if (CHANNELS == 1)
                    acc += vec3(dot(t, frame.light[k4]), dot(t, frame.light[P4 + k4]),
                                dot(t, frame.light[2 * P4 + k4]));
                else
                    acc[c] += dot(t, frame.light[c * P4 + k4]);
            }
        o[g] = vec4(acc, 0.0);
    } else {
        float outc[4 * GV4];
        for (int e = 3 * NC; e < 4 * GV4; e++)
            outc[e] = 0.0;
        for (int j = 0; j < NC; j++) {
            vec3 acc = vec3(0.0);
            for (int c = 0; c < CHANNELS; c++)
                for (int k4 = 0; k4 < K4; k4++) {
                    vec4 t = texelFetch(T, ((c * NC + j) * K4 + k4) * S + ii);
                    if (CHANNELS == 1)
                        acc += vec3(dot(t, frame.light[k4]), dot(t, frame.light[P4 + k4]),
                                    dot(t, frame.light[2 * P4 + k4]));
                    else
                        acc[c] += dot(t, frame.light[c * P4 + k4]);
                }
            outc[3 * j] = acc.r;
            outc[3 * j + 1] = acc.g;
            outc[3 * j + 2] = acc.b;
        }
        uint base = gvert[g] * uint(GV4);
        for (int q = 0; q < GV4; q++)
            o[base + uint(q)] = vec4(outc[4 * q], outc[4 * q + 1], outc[4 * q + 2], outc[4 * q + 3]);
    }
}
