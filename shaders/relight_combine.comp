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
 * gather per lane on lavapipe, where storage and uniform loads go per
 * component). That gather is the stage's cost, so each lane sums PER_LANE
 * items of one cluster and fetches each result once for all of them: the
 * chunk's records are sorted by cluster, each cluster's run padded to a
 * multiple of PER_LANE (relight_cpca.c), and lane l takes records
 * PER_LANE l + v. A record (RGBA32UI texel buffer, SoA by texel: texel e of
 * record r at e * stride + r) is the item's index in the chunk, its cluster,
 * then its P weights as float32 bit patterns or, with HALF (weights that are
 * exact float16, as joint files store them), packed in pairs, the
 * even weight in the low half.
 *
 * With STRIDE2 > 0 (a joint fit, prt compress --joint, whose vertex v has
 * glossy slot v) the same weights also sum the second array's results Y2
 * into o2: one record fetch for both outputs. */
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "prt_gpu_shared.h"

layout(constant_id = PRT_SPEC_COMBINE_PCA) const int PCA = 1;
layout(constant_id = PRT_SPEC_COMBINE_STRIDE) const int STRIDE = 1;
layout(constant_id = PRT_SPEC_COMBINE_STRIDE2) const int STRIDE2 = 0;
layout(constant_id = PRT_SPEC_COMBINE_HALF) const int HALF = 0;

layout(local_size_x = PRT_RELIGHT_WG) in;

const int V = PRT_COMBINE_PER_LANE;
const int PW = PCA > 0 ? PCA : 1;
const int WORDS = 2 + (HALF != 0 ? (PCA + 1) / 2 : PCA);
const int WT = (WORDS + 3) / 4; /* texels per record */

layout(set = 0, binding = PRT_COMBINE_BIND_RECORDS) uniform usamplerBuffer W;
layout(set = 0, binding = PRT_COMBINE_BIND_BASIS) uniform samplerBuffer Y;
layout(std430, set = 0, binding = PRT_COMBINE_BIND_OUT) writeonly buffer Out { vec4 o[]; };
layout(set = 0, binding = PRT_COMBINE_BIND_BASIS2) uniform samplerBuffer Y2;
layout(std430, set = 0, binding = PRT_COMBINE_BIND_OUT2) writeonly buffer Out2 { vec4 o2[]; };
layout(push_constant) uniform Push { uint stride, lanes; } pc;

void main()
{
    uint l = gl_GlobalInvocationID.x;
    if (l >= pc.lanes)
        return;
    uint item[V], cluster = 0u;
    float w[V * PW];
    [[unroll]] for (int v = 0; v < V; v++) {
        int rec = int(l) * V + v;
        uint words[4 * WT];
        [[unroll]] for (int e = 0; e < WT; e++) {
            uvec4 u = texelFetch(W, e * int(pc.stride) + rec);
            words[4 * e] = u.x;
            words[4 * e + 1] = u.y;
            words[4 * e + 2] = u.z;
            words[4 * e + 3] = u.w;
        }
        item[v] = words[0];
        cluster = words[1]; /* the same for the lane's records */
        [[unroll]] for (int p = 0; p < PCA; p++)
            w[v * PW + p] = HALF != 0 ? unpackHalf2x16(words[2 + p / 2])[p % 2] : uintBitsToFloat(words[2 + p]);
    }
    int base = int(cluster) * (PCA + 1) * STRIDE;
    [[unroll]] for (int q = 0; q < STRIDE; q++) {
        vec4 acc[V];
        vec4 mean = texelFetch(Y, base + q);
        [[unroll]] for (int v = 0; v < V; v++)
            acc[v] = mean;
        [[unroll]] for (int p = 0; p < PCA; p++) {
            vec4 b = texelFetch(Y, base + (p + 1) * STRIDE + q);
            [[unroll]] for (int v = 0; v < V; v++)
                acc[v] += w[v * PW + p] * b;
        }
        [[unroll]] for (int v = 0; v < V; v++)
            o[item[v] * uint(STRIDE) + uint(q)] = acc[v];
    }
    base = int(cluster) * (PCA + 1) * STRIDE2;
    [[unroll]] for (int q = 0; q < STRIDE2; q++) {
        vec4 acc[V];
        vec4 mean = texelFetch(Y2, base + q);
        [[unroll]] for (int v = 0; v < V; v++)
            acc[v] = mean;
        [[unroll]] for (int p = 0; p < PCA; p++) {
            vec4 b = texelFetch(Y2, base + (p + 1) * STRIDE2 + q);
            [[unroll]] for (int v = 0; v < V; v++)
                acc[v] += w[v * PW + p] * b;
        }
        [[unroll]] for (int v = 0; v < V; v++)
            o2[item[v] * uint(STRIDE2) + uint(q)] = acc[v];
    }
}
