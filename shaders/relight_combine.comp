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
 * The first stage's results are read as an RGBA32F texel buffer (one vector
 * gather per lane on lavapipe, where storage loads go per component).
 * Work comes in chunks as in relight.comp: the chunk's (cluster id, P
 * weights) records are its own RGBA32UI texel buffer, SoA by texel (texel e
 * of item i at e * count + i; word 0 the cluster id, words 1 .. P the
 * weights' float32 bit patterns, zero-padded), and `o` is the chunk's slice
 * of the output. */
#extension GL_GOOGLE_include_directive : require
#include "prt_gpu_shared.h"

layout(constant_id = PRT_SPEC_COMBINE_PCA) const int PCA = 1;
layout(constant_id = PRT_SPEC_COMBINE_STRIDE) const int STRIDE = 1;

layout(local_size_x = PRT_RELIGHT_WG) in;

layout(set = 0, binding = PRT_COMBINE_BIND_WEIGHTS) uniform usamplerBuffer W;
layout(set = 0, binding = PRT_COMBINE_BIND_BASIS) uniform samplerBuffer Y;
layout(std430, set = 0, binding = PRT_COMBINE_BIND_OUT) writeonly buffer Out { vec4 o[]; };
layout(push_constant) uniform Push { uint count; } pc;

const int WT = (PCA + 4) / 4; /* texels per record */

void main()
{
    uint i = gl_GlobalInvocationID.x;
    if (i >= pc.count)
        return;
    uint words[4 * WT];
    for (int e = 0; e < WT; e++) {
        uvec4 u = texelFetch(W, e * int(pc.count) + int(i));
        words[4 * e] = u.x;
        words[4 * e + 1] = u.y;
        words[4 * e + 2] = u.z;
        words[4 * e + 3] = u.w;
    }
    int base = int(words[0]) * (PCA + 1) * STRIDE;
    for (int q = 0; q < STRIDE; q++) {
        vec4 acc = texelFetch(Y, base + q);
        for (int p = 0; p < PCA; p++)
            acc += uintBitsToFloat(words[p + 1]) * texelFetch(Y, base + (p + 1) * STRIDE + q);
        o[i * uint(STRIDE) + uint(q)] = acc;
    }
}
