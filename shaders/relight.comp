#version 450
/* Per-vertex relighting: exit data = transfer x rotated environment light.
 *
 * GLOSSY = 0: out[v] = (sum_i T_ci L_ci)_c, one vec4 per vertex (rgb, 0).
 * GLOSSY = 1: for glossy slot g, the coefficients of L_in,
 *             c_j = sum_k M_cjk L_ck, as 3 N^2 floats [j][c] in GLOSSY_VEC4
 *             vec4s at out[g * GLOSSY_VEC4] (the Phong lobe is applied per
 *             pixel in glossy.frag, after interpolation).
 * With CHANNELS = 1 the one transfer channel multiplies each colour's light.
 *
 * Work comes in chunks of pc.count items (relight.c plan_chunks), so that
 * no binding exceeds the device's limits: the chunk's transfer is its own
 * RGBA32UI texel buffer, and `o` is bound to the chunk's slice of the
 * output, so item i of the chunk writes o[i] (diffuse) or o[i GV4 + q].
 * The transfer is laid out structure-of-arrays by texel: texel e of item i
 * at e * count + i, rows of N^2 values padded with zeros to KT texels: 4
 * float32 bit patterns each (KT = ceil(N^2 / 4)), or with HALF (files that
 * store float16) 8 float16 values packed in pairs, low half first
 * (KT = ceil(N^2 / 8)): half the memory and half the fetches. Diffuse
 * e = c KT + q; glossy e = (c N^2 + j) KT + q. Texel fetches are one vector
 * gather per lane on lavapipe, where storage-buffer loads are per
 * component. */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

layout(constant_id = PRT_SPEC_RELIGHT_ORDER) const int ORDER = 3;
layout(constant_id = PRT_SPEC_RELIGHT_CHANNELS) const int CHANNELS = 1;
layout(constant_id = PRT_SPEC_RELIGHT_GLOSSY) const int GLOSSY = 0;
layout(constant_id = PRT_SPEC_RELIGHT_HALF) const int HALF = 0;

layout(local_size_x = PRT_RELIGHT_WG) in;

PRT_FRAME_BLOCK(PRT_RELIGHT_BIND_FRAME)
layout(set = 0, binding = PRT_RELIGHT_BIND_TRANSFER) uniform usamplerBuffer T;
layout(std430, set = 0, binding = PRT_RELIGHT_BIND_OUT) writeonly buffer Out { vec4 o[]; };
layout(push_constant) uniform Push { uint count; } pc;

const int NC = ORDER * ORDER;
const int KT = HALF != 0 ? (NC + 7) / 8 : (NC + 3) / 4;
const int P4 = PRT_GPU_MAX_COEFFS / 4; /* light plane stride */
const int GV4 = (3 * NC + 3) / 4;

/* Texel q of a row, fetched (u), dotted with colour plane c's light. */
float texel_dot(uvec4 u, int q, int c)
{
    if (HALF != 0)
        return dot(vec4(unpackHalf2x16(u.x), unpackHalf2x16(u.y)), frame.light[c * P4 + 2 * q]) +
               dot(vec4(unpackHalf2x16(u.z), unpackHalf2x16(u.w)), frame.light[c * P4 + 2 * q + 1]);
    return dot(uintBitsToFloat(u), frame.light[c * P4 + q]);
}

/* Row `row` of item ii (transfer channel c) applied to the light: with one
 * channel it lights r, g and b; with three only its own colour. */
vec3 row_light(int row, int c, int S, int ii)
{
    vec3 acc = vec3(0.0);
    for (int q = 0; q < KT; q++) {
        uvec4 u = texelFetch(T, (row * KT + q) * S + ii);
        if (CHANNELS == 1)
            acc += vec3(texel_dot(u, q, 0), texel_dot(u, q, 1), texel_dot(u, q, 2));
        else
            acc[c] += texel_dot(u, q, c);
    }
    return acc;
}

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count)
        return;
    int S = int(pc.count), ii = int(i);
    if (GLOSSY == 0) {
        vec3 acc = vec3(0.0);
        for (int c = 0; c < CHANNELS; c++)
            acc += row_light(c, c, S, ii);
        o[i] = vec4(acc, 0.0);
    } else {
        float outc[4 * GV4];
        for (int e = 3 * NC; e < 4 * GV4; e++)
            outc[e] = 0.0;
        for (int j = 0; j < NC; j++) {
            vec3 acc = vec3(0.0);
            for (int c = 0; c < CHANNELS; c++)
                acc += row_light(c * NC + j, c, S, ii);
            outc[3 * j] = acc.r;
            outc[3 * j + 1] = acc.g;
            outc[3 * j + 2] = acc.b;
        }
        uint base = i * uint(GV4);
        for (int q = 0; q < GV4; q++)
            o[base + uint(q)] = vec4(outc[4 * q], outc[4 * q + 1], outc[4 * q + 2], outc[4 * q + 3]);
    }
}
