#version 450
/* Per-vertex relighting: exit data = transfer x rotated environment light.
 *
 * GLOSSY = 0: out[v] = (sum_i T_ci L_ci)_c, a vec4 per vertex (rgb, 0).
 * GLOSSY = 1: out[g][j][c] = sum_k M_cjk L_ck, the coefficients of L_in
 *             (the Phong lobe is applied per pixel in shade.frag).
 * With CHANNELS = 1 the one transfer channel multiplies each colour's light.
 *
 * The transfer arrives in chunks of `stride` items (one binding each, so no
 * binding exceeds maxStorageBufferRange), each chunk structure-of-arrays:
 * element e of item i at t[e * stride + i], so neighbouring invocations read
 * neighbouring addresses. Diffuse e = c N^2 + k; glossy e = (c N^2 + j) N^2 + k. */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

layout(constant_id = 0) const int ORDER = 3;
layout(constant_id = 1) const int CHANNELS = 1;
layout(constant_id = 2) const int GLOSSY = 0;

layout(local_size_x = PRT_RELIGHT_WG) in;

PRT_FRAME_BLOCK(PRT_RELIGHT_BIND_FRAME)
layout(std430, set = 0, binding = PRT_RELIGHT_BIND_TRANSFER) readonly buffer Transfer { float t[]; };
layout(std430, set = 0, binding = PRT_RELIGHT_BIND_OUT) writeonly buffer Out { float o[]; };
layout(push_constant) uniform Push { uint first; uint count; uint stride; } pc;

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count)
        return;
    const int NC = ORDER * ORDER;
    uint S = pc.stride;
    uint g = pc.first + i;
    if (GLOSSY == 0) {
        vec3 acc = vec3(0.0);
        if (CHANNELS == 1) {
            for (int k = 0; k < NC; k++)
                acc += t[uint(k) * S + i] * frame.light[k].rgb;
        } else {
            for (int c = 0; c < 3; c++) {
                float a = 0.0;
                for (int k = 0; k < NC; k++)
                    a += t[uint(c * NC + k) * S + i] * frame.light[k][c];
                acc[c] = a;
            }
        }
        o[4 * g + 0] = acc.r;
        o[4 * g + 1] = acc.g;
        o[4 * g + 2] = acc.b;
        o[4 * g + 3] = 0.0;
    } else {
        for (int j = 0; j < NC; j++) {
            vec3 acc = vec3(0.0);
            if (CHANNELS == 1) {
                for (int k = 0; k < NC; k++)
                    acc += t[uint(j * NC + k) * S + i] * frame.light[k].rgb;
            } else {
                for (int c = 0; c < 3; c++) {
                    float a = 0.0;
                    for (int k = 0; k < NC; k++)
                        a += t[uint((c * NC + j) * NC + k) * S + i] * frame.light[k][c];
                    acc[c] = a;
                }
            }
            uint base = (g * uint(NC) + uint(j)) * 3u;
            o[base + 0u] = acc.r;
            o[base + 1u] = acc.g;
            o[base + 2u] = acc.b;
        }
    }
}
