/* Layouts shared by the C renderer and the GLSL shaders: workgroup size,
 * descriptor bindings, the per-frame uniform block and the material record.
 * GLSL sees the VULKAN macro (glslang defines it for --target-env vulkan*);
 * C sees the struct mirrors, whose sizes and offsets are checked with
 * _Static_assert against the std140 / std430 rules. The Frame block's
 * members are listed once (PRT_FRAME_MEMBERS) for both; specialization
 * constant ids are named here (PRT_SPEC_*) for the shaders and the
 * VkSpecializationMapEntry tables. */
#ifndef PRT_GPU_SHARED_H
#define PRT_GPU_SHARED_H

/* Invocations per relight workgroup: one vertex (or glossy vertex) each. */
#define PRT_RELIGHT_WG 64
/* Largest SH order the renderer supports (bands 0..7, 64 coefficients). */
#define PRT_GPU_MAX_ORDER 8
#define PRT_GPU_MAX_COEFFS (PRT_GPU_MAX_ORDER * PRT_GPU_MAX_ORDER)

/* vec4s holding 3 N^2 floats: the glossy output's stride per glossy slot. */
#define PRT_GPU_GLOSSY_VEC4(order) ((3 * (order) * (order) + 3) / 4)
/* Glossy slots reach glossy.frag as floats in the normals' w: exact below
 * 2^24, the most glossy vertices a renderer takes. */
#define PRT_GPU_MAX_GLOSSY (1u << 24)

/* Relight (compute) descriptor set 0. */
#define PRT_RELIGHT_BIND_FRAME 0    /* uniform Frame */
#define PRT_RELIGHT_BIND_TRANSFER 1 /* one chunk of transfer data: RGBA32UI texel buffer, SoA */
#define PRT_RELIGHT_BIND_OUT 2      /* the chunk's slice of the exit data, vec4[] */
#define PRT_RELIGHT_BINDINGS 3

/* Compressed transfer, second relight stage (relight_combine.comp) set 0.
 * The first stage is relight.comp run over the clusters' K (P + 1) basis
 * items; the second sums, per item, its cluster's results with its weights. */
#define PRT_COMBINE_BIND_RECORDS 0  /* one chunk of (item, P weights) records sorted by cluster: RGBA32UI texel buffer, SoA */
#define PRT_COMBINE_BIND_BASIS 1    /* samplerBuffer RGBA32F: the first stage's output, all clusters */
#define PRT_COMBINE_BIND_OUT 2      /* the chunk's slice of the exit data, vec4[] */
#define PRT_COMBINE_BIND_BASIS2 3   /* joint: the second array's first-stage output (else BASIS again) */
#define PRT_COMBINE_BIND_OUT2 4     /* joint: the chunk's slice of the second array's exit data (else OUT again) */
#define PRT_COMBINE_BINDINGS 5
/* Items one second-stage invocation sums (of one cluster, each result
 * fetched once for all of them). */
#define PRT_COMBINE_PER_LANE 4

/* Raster descriptor set 0 (shade.vert, shade.frag, background.frag,
 * glossy.frag). There are no vertex attributes: shade.vert pulls its
 * vertex's data from texel buffers (one draw per material; in glossy
 * scenes without an index buffer, so every fragment knows its triangle). */
#define PRT_SHADE_BIND_FRAME 0
#define PRT_SHADE_BIND_TEXTURES 1   /* sampler2D[max(1, texture count)], sRGB */
#define PRT_SHADE_BIND_ENV 2        /* sampler2D lat-long environment, RGBA32F */
#define PRT_SHADE_BIND_TRIANGLES 3  /* usamplerBuffer RGBA32UI: corners i0 i1 i2, material; sorted by material */
#define PRT_SHADE_BIND_POSITIONS 4  /* samplerBuffer RGBA32F: object-space positions */
#define PRT_SHADE_BIND_NORMALS 5    /* samplerBuffer RGBA32F: object-space normal, w = glossy slot or -1 (glossy scenes) */
#define PRT_SHADE_BIND_UVS 6        /* samplerBuffer RG32F: texture coordinates (one 0 if none) */
#define PRT_SHADE_BIND_COLORS 7     /* samplerBuffer RGBA32F: vertex colours (one white if none) */
#define PRT_SHADE_BIND_DIFFUSE 8    /* samplerBuffer RGBA32F: per-vertex diffuse exit (relight output) */
#define PRT_SHADE_BIND_GLOSSY 9     /* samplerBuffer RGBA32F: per glossy slot c, GLOSSY_VEC4 texels each */
#define PRT_SHADE_BIND_MATERIALS 10 /* readonly buffer prt_gpu_material[] (glossy.frag) */
#define PRT_SHADE_BINDINGS 11
/* Raster descriptor set 1, per render target, in scenes with glossy
 * materials only: the visibility attachment, read by glossy.frag. Its
 * texel is (triangle + 1) where a glossy surface is seen, else 0. (Which
 * face does not matter: the reflection direction R = 2 (n.v) n - v is the
 * same for n and -n.) The stencil says what the pixel shows: PRT_STENCIL_*
 * (set by the mesh pass). */
#define PRT_TARGET_BIND_VIS 0
#define PRT_VIS_MAX_TRIANGLES 0xfffffffeu
#define PRT_STENCIL_NOTHING 0u
#define PRT_STENCIL_GLOSSY 1u
#define PRT_STENCIL_OTHER 2u
/* The draw's material is shade.frag's push constant (prt_gpu_shade_push):
 * uniform for the draw, and cheap on lavapipe, where storage-buffer loads
 * go lane by lane. */

/* Specialization constant ids (layout(constant_id = ...)), one group per
 * VkSpecializationInfo; each constant is a 32-bit value at offset 4 x id.
 * relight.comp: */
#define PRT_SPEC_RELIGHT_ORDER 0    /* int: SH order N */
#define PRT_SPEC_RELIGHT_CHANNELS 1 /* int: transfer channels, 1 or 3 */
#define PRT_SPEC_RELIGHT_GLOSSY 2   /* int: 0 diffuse, 1 glossy (transfer matrices) */
#define PRT_SPEC_RELIGHT_HALF 3     /* int: transfer stored as packed float16 */
#define PRT_SPEC_RELIGHT_COUNT 4
/* relight_combine.comp: */
#define PRT_SPEC_COMBINE_PCA 0      /* int: P, basis vectors per cluster */
#define PRT_SPEC_COMBINE_STRIDE 1   /* int: vec4s per output item (1 diffuse, GLOSSY_VEC4 glossy) */
#define PRT_SPEC_COMBINE_STRIDE2 2  /* int: vec4s per item of the second output (joint), 0 for none */
#define PRT_SPEC_COMBINE_HALF 3     /* int: weights packed as float16 pairs */
#define PRT_SPEC_COMBINE_COUNT 4
/* The raster pipelines (shade.vert, shade.frag, glossy.frag; background.*
 * take none): one VkSpecializationInfo for both stages. */
#define PRT_SPEC_SHADE_TEXTURES 0   /* int: sampler2D array size, max(1, texture count) */
#define PRT_SPEC_SHADE_ORDER 1      /* int: SH order N (glossy.frag) */
#define PRT_SPEC_SHADE_HAS_UVS 2    /* bool: the mesh has texture coordinates */
#define PRT_SPEC_SHADE_HAS_COLORS 3 /* bool: the mesh has vertex colours */
#define PRT_SPEC_SHADE_BACK_GLOSSY 4 /* int: > 0, back faces read glossy slot + this (glossy.frag) */
#define PRT_SPEC_SHADE_COUNT 5
/* prt view's display pass (view_display.frag; src/view/display.c). */
#define PRT_SPEC_DISPLAY_ENCODE_SRGB 0 /* bool: sRGB-encode in the shader (UNORM swapchain) */
#define PRT_SPEC_DISPLAY_COUNT 1

/* Per-frame data (std140): the one list of members, expanded into both the
 * GLSL block (PRT_FRAME_BLOCK) and the C struct (prt_gpu_frame). model:
 * object to world (rotation about the box centre). cam_pos_obj: the eye in
 * object space (glossy shading works in object space, where the transfer and
 * the rotated light live). cam_u/v/w: the world camera basis as prt_camera
 * (u.w = tan(fov/2) aspect, v.w = tan(fov/2)), for the background rays.
 * env_inv: world direction to the unrotated map's direction (R_env^-1).
 * viewport: width, height. light: environment coefficients rotated into
 * object space, one plane per colour (channel c's coefficient i at
 * light[c N4 + i / 4][i % 4], N4 = PRT_GPU_MAX_COEFFS / 4), zero beyond N^2,
 * ready for vec4 dot products. weights: the diffuse and glossy terms' factors (1, 1
 * unless prt_render_view.weighted; prt view's D/L/G keys). */
#define PRT_FRAME_MEMBERS(MAT4, VEC4, VEC4_ARRAY)                                   \
    MAT4(view) MAT4(proj) MAT4(model)                                               \
    VEC4(cam_pos_obj) VEC4(cam_u) VEC4(cam_v) VEC4(cam_w)                           \
    MAT4(env_inv) VEC4(viewport)                                                    \
    VEC4_ARRAY(light, 3 * PRT_GPU_MAX_COEFFS / 4)                                   \
    VEC4(weights)

#ifdef VULKAN
#define PRT_FRAME_GLSL_MAT4(name_) mat4 name_;
#define PRT_FRAME_GLSL_VEC4(name_) vec4 name_;
#define PRT_FRAME_GLSL_VEC4_ARRAY(name_, n_) vec4 name_[n_];
#define PRT_FRAME_BLOCK(binding_)                                                   \
    layout(std140, set = 0, binding = binding_) uniform Frame {                     \
        PRT_FRAME_MEMBERS(PRT_FRAME_GLSL_MAT4, PRT_FRAME_GLSL_VEC4,                 \
                          PRT_FRAME_GLSL_VEC4_ARRAY)                                \
    } frame;

/* Push-constant layout (std430 rules): rho_d (rgb), k_s (rgb), phong f_l for
 * l = 0..7, info = (texture or -1, double sided, glossy, 0). */
struct prt_gpu_material {
    vec4 rho_d;
    vec4 k_s;
    vec4 phong[2];
    ivec4 info;
};
#else
#include <stddef.h>
#include <stdint.h>

/* Column-major matrices; light: channel c's coefficient i at
 * [c PRT_GPU_MAX_COEFFS + i]; weights: diffuse, glossy, 0, 0. Every member
 * is whole vec4s, so std140 puts each right after the one before, as C does
 * without padding (checked below). */
#define PRT_FRAME_C_MAT4(name_) float name_[16];
#define PRT_FRAME_C_VEC4(name_) float name_[4];
#define PRT_FRAME_C_VEC4_ARRAY(name_, n_) float name_[4 * (n_)];
typedef struct prt_gpu_frame {
    PRT_FRAME_MEMBERS(PRT_FRAME_C_MAT4, PRT_FRAME_C_VEC4, PRT_FRAME_C_VEC4_ARRAY)
} prt_gpu_frame;
#define PRT_FRAME_SIZE_MAT4(name_) + 64
#define PRT_FRAME_SIZE_VEC4(name_) + 16
#define PRT_FRAME_SIZE_VEC4_ARRAY(name_, n_) + 16 * (n_)
_Static_assert(sizeof(prt_gpu_frame) ==
                   0 PRT_FRAME_MEMBERS(PRT_FRAME_SIZE_MAT4, PRT_FRAME_SIZE_VEC4, PRT_FRAME_SIZE_VEC4_ARRAY),
               "std140 Frame: no padding between members");
_Static_assert(offsetof(prt_gpu_frame, proj) == 64, "std140 Frame layout");
_Static_assert(offsetof(prt_gpu_frame, model) == 128, "std140 Frame layout");
_Static_assert(offsetof(prt_gpu_frame, cam_pos_obj) == 192, "std140 Frame layout");
_Static_assert(offsetof(prt_gpu_frame, env_inv) == 256, "std140 Frame layout");
_Static_assert(offsetof(prt_gpu_frame, light) == 336, "std140 Frame layout");
_Static_assert(offsetof(prt_gpu_frame, weights) == 336 + 12 * PRT_GPU_MAX_COEFFS, "std140 Frame layout");
_Static_assert(sizeof(prt_gpu_frame) == 352 + 12 * PRT_GPU_MAX_COEFFS, "std140 Frame size");
_Static_assert(PRT_GPU_MAX_COEFFS % 4 == 0, "light planes are whole vec4s");


typedef struct prt_gpu_material {
    float rho_d[4];
    float k_s[4];
    float phong[8];
    int32_t info[4];
} prt_gpu_material;
_Static_assert(sizeof(prt_gpu_material) == 80, "std430 material size");
_Static_assert(offsetof(prt_gpu_material, info) == 64, "std430 material layout");

typedef struct prt_gpu_shade_push {
    prt_gpu_material material;
} prt_gpu_shade_push;
_Static_assert(sizeof(prt_gpu_shade_push) <= 128, "guaranteed push-constant size");

typedef struct prt_gpu_relight_push {
    uint32_t count; /* items in this chunk, also the SoA stride of its transfer data */
} prt_gpu_relight_push;

/* relight_combine.comp: a chunk's `stride` records (the SoA stride), the
 * first `lanes` x PRT_COMBINE_PER_LANE of them summed, PER_LANE per lane. */
typedef struct prt_gpu_combine_push {
    uint32_t stride, lanes;
} prt_gpu_combine_push;

#endif

#endif
