#version 450
/* Compressed transfer, second relight stage: per item i (vertex, or glossy
 * slot) of cluster k, its exit data
 *     out_i = y_k0 + sum_p w_ip y_k(1+p),
 * y_kq the first stage's result for cluster k's basis item q (its mean for
 * q = 0): relight.comp applied to the basis, once per cluster. Linear in the
 * transfer, so it equals relight.comp on the reconstructed item; an item
 * reads its own cluster only (weights never mix clusters). Each output item
 * is STRIDE vec4s, the layout the raster pass reads (one vec4 per vertex for
 * diffuse, GLOSSY_VEC4 per glossy slot).
 *
 * One dispatch per cluster (relight_cpca.c): its results are a uniform
 * block bound at the cluster's offset, read at constant offsets, so every
 * lane reads the same address and lavapipe loads each value once for the
 * whole vector of lanes instead of gathering it lane by lane. The chunk's
 * records are sorted by cluster; this dispatch's are [first, first + count).
 * A record (RGBA32UI texel buffer, SoA by texel: texel e of record r at
 * e * stride + r) is the item's index in the chunk, then its P weights as
 * float32 bit patterns or, with HALF (weights that are exact float16, as
 * joint files store them), packed in pairs, the even weight in the low half.
 *
 * With STRIDE2 > 0 (a joint fit, prt compress --joint, whose every vertex
 * has the glossy slot of its own index) the same weights also sum the
 * second array's results Y2 into o2: one record fetch for both outputs. */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

layout(constant_id = PRT_SPEC_COMBINE_PCA) const int PCA = 1;
layout(constant_id = PRT_SPEC_COMBINE_STRIDE) const int STRIDE = 1;
layout(constant_id = PRT_SPEC_COMBINE_STRIDE2) const int STRIDE2 = 0;
layout(constant_id = PRT_SPEC_COMBINE_HALF) const int HALF = 0;

layout(local_size_x = PRT_RELIGHT_WG) in;

const int NY = (PCA + 1) * STRIDE;
const int NY2 = (PCA + 1) * (STRIDE2 > 0 ? STRIDE2 : 1);
const int WORDS = 1 + (HALF != 0 ? (PCA + 1) / 2 : PCA);
const int WT = (WORDS + 3) / 4; /* texels per record */

layout(set = 0, binding = PRT_COMBINE_BIND_RECORDS) uniform usamplerBuffer W;
layout(std140, set = 0, binding = PRT_COMBINE_BIND_BASIS) uniform Y { vec4 y[NY]; };
layout(std430, set = 0, binding = PRT_COMBINE_BIND_OUT) writeonly buffer Out { vec4 o[]; };
layout(std140, set = 0, binding = PRT_COMBINE_BIND_BASIS2) uniform Y2 { vec4 y2[NY2]; };
layout(std430, set = 0, binding = PRT_COMBINE_BIND_OUT2) writeonly buffer Out2 { vec4 o2[]; };
layout(push_constant) uniform Push { uint stride, first, count; } pc;

void main()
{
    uint l = gl_GlobalInvocationID.x;
    if (l >= pc.count)
        return;
    int rec = int(pc.first + l);
    uint words[4 * WT];
    for (int e = 0; e < WT; e++) {
        uvec4 u = texelFetch(W, e * int(pc.stride) + rec);
        words[4 * e] = u.x;
        words[4 * e + 1] = u.y;
        words[4 * e + 2] = u.z;
        words[4 * e + 3] = u.w;
    }
    uint item = words[0];
    float w[PCA > 0 ? PCA : 1];
    for (int p = 0; p < PCA; p++)
        w[p] = HALF != 0 ? unpackHalf2x16(words[1 + p / 2])[p % 2] : uintBitsToFloat(words[1 + p]);
    for (int q = 0; q < STRIDE; q++) {
        vec4 acc = y[q];
        for (int p = 0; p < PCA; p++)
            acc += w[p] * y[(p + 1) * STRIDE + q];
        o[item * uint(STRIDE) + uint(q)] = acc;
    }
    for (int q = 0; q < STRIDE2; q++) {
        vec4 acc = y2[q];
        for (int p = 0; p < PCA; p++)
            acc += w[p] * y2[(p + 1) * STRIDE2 + q];
        o2[item * uint(STRIDE2) + uint(q)] = acc;
    }
}
