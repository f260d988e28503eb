/* Layouts shared by the C renderer and the GLSL shaders: workgroup size,
 * descriptor bindings, the per-frame uniform block and the material record.
 * GLSL sees the VULKAN macro (glslang defines it for --target-env vulkan*);
 * C sees the struct mirrors, whose sizes and offsets are checked with
 * _Static_assert against the std140 / std430 rules. */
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

#ifdef VULKAN
/* Per-frame data (std140). model: object to world (rotation about the box
 * centre). cam_pos_obj: the eye in object space (glossy shading works in
 * object space, where the transfer and the rotated light live). cam_u/v/w:
 * the world camera basis as prt_camera (u.w = tan(fov/2) aspect, v.w =
 * tan(fov/2)), for the background rays. env_inv: world direction to the
 * unrotated map's direction (R_env^-1). viewport: width, height. light:
 * environment coefficients rotated into object space, one plane per colour
 * (channel c's coefficient i at light[c N4 + i / 4][i % 4], N4 =
 * PRT_GPU_MAX_COEFFS / 4), zero beyond N^2, ready for vec4 dot products.
 * weights: the diffuse and glossy terms' factors (1, 1 unless
 * prt_render_view.weighted; prt view's D/L/G keys). */
#define PRT_FRAME_BLOCK(binding_)                                                   \
    layout(std140, set = 0, binding = binding_) uniform Frame {                     \
        mat4 view; mat4 proj; mat4 model;                                           \
        vec4 cam_pos_obj; vec4 cam_u; vec4 cam_v; vec4 cam_w;                       \
        mat4 env_inv; vec4 viewport;                                                \
        vec4 light[3 * PRT_GPU_MAX_COEFFS / 4];                                     \
        vec4 weights;                                                               \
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

typedef struct prt_gpu_frame {
    float view[16], proj[16], model[16]; /* column-major */
    float cam_pos_obj[4], cam_u[4], cam_v[4], cam_w[4];
    float env_inv[16];
    float viewport[4];
    float light[3 * PRT_GPU_MAX_COEFFS];
    float weights[4]; /* diffuse, glossy, 0, 0 */
} prt_gpu_frame;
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

#endif

#endif
