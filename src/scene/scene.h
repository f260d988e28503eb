/* A scene in world space: one indexed triangle mesh merging every primitive
 * of the glTF default scene (node transforms applied), its materials and
 * base-colour textures. This is what the bake traces, what the .prt file
 * stores and what the renderer draws.
 *
 * Vertices are never shared between primitives, so every vertex belongs to
 * exactly one material (vertex_material). */
#ifndef PRT_SCENE_SCENE_H
#define PRT_SCENE_SCENE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "core/error.h"

typedef struct prt_material {
    char name[64];
    float base_color[4]; /* linear RGBA factor (glTF baseColorFactor) */
    float metallic, roughness;
    float specular;      /* KHR_materials_specular factor, 1 when absent */
    int32_t texture;     /* index into prt_scene.textures, -1 for none */
    int32_t double_sided;
    /* Derived by prt_material_derive (CONVENTIONS.md "Shading model"): */
    float rho_d[3];      /* diffuse albedo factor (times texture and vertex colour) */
    float k_s[3];        /* glossy weight */
    float phong_s;       /* Phong exponent s = max(0, 1 / (2 alpha^2) - 1/2), alpha = roughness^2 */
} prt_material;

typedef struct prt_texture {
    int32_t width, height;
    uint8_t *rgba;       /* width * height * 4, sRGB-encoded as in the glTF file */
    float average[3];    /* linear average colour, used inside interreflection */
} prt_texture;

typedef struct prt_scene {
    uint32_t vertex_count, triangle_count;
    float *positions;        /* 3 * vertex_count, world space, metres */
    float *normals;          /* 3 * vertex_count, unit */
    float *uvs;              /* 2 * vertex_count, or NULL when no material has a texture */
    float *colors;           /* 4 * vertex_count linear vertex colour (COLOR_0), or NULL */
    uint32_t *indices;       /* 3 * triangle_count, counter-clockwise front faces */
    uint32_t *vertex_material; /* vertex_count indices into materials */
    uint32_t material_count;
    prt_material *materials;
    uint32_t texture_count;
    prt_texture *textures;
    float bounds_min[3], bounds_max[3];
} prt_scene;

/* Loads a .gltf (external or data-URI buffers) or .glb file: every mesh of
 * the default scene (glTF "scene", else scene 0, else every root node) with
 * node transforms applied. Primitives without a material get the glTF
 * default material (appended last, named "default": white, metallic 1,
 * roughness 1). On failure scene is left zeroed and err names the file. */
bool prt_scene_load_gltf(const char *path, prt_scene *scene, prt_error *err);

/* The same from memory (a .glb when it starts with "glTF", else JSON);
 * name is used in messages and its directory resolves external URIs. */
bool prt_scene_load_gltf_memory(const void *data, size_t size, const char *name,
                                prt_scene *scene, prt_error *err);

/* Writes the scene as .glb or .gltf (by extension; buffers embedded), one
 * primitive per material, through a temporary file and rename. */
bool prt_scene_write_gltf(const char *path, const prt_scene *scene, prt_error *err);

/* Builds the bundled default scene (`prt scene`, data/default.glb). */
bool prt_scene_build_default(prt_scene *scene, prt_error *err);

/* Angle-weighted smooth vertex normals of an indexed triangle mesh (vertices
 * shared by index only). A vertex used by no non-degenerate triangle gets
 * (0, 0, 0). */
void prt_mesh_generate_normals(const float *positions, uint32_t vertex_count,
                               const uint32_t *indices, uint32_t triangle_count,
                               float *normals);

/* Normalises normals in place; replaces zero-length, NaN or infinite ones by
 * the generated normal (or +Y where none exists). Returns how many were
 * replaced (the caller warns). */
uint32_t prt_mesh_repair_normals(const float *positions, uint32_t vertex_count,
                                 const uint32_t *indices, uint32_t triangle_count,
                                 float *normals);

/* Fills the derived fields of a material from its glTF factors. */
void prt_material_derive(prt_material *m);

/* True when the material has a glossy part (any k_s > 0). */
bool prt_material_is_glossy(const prt_material *m);

/* Recomputes bounds_min / bounds_max from the positions. */
void prt_scene_update_bounds(prt_scene *scene);

/* Splits every triangle into four at its edge midpoints, `levels` times
 * (triangles x 4^levels): finer vertices for per-vertex transfer, where
 * shadows and glossy light vary within the original triangles. The surface
 * is unchanged (flat midpoints); a midpoint's attributes are the averages of
 * its edge's ends, its normal renormalised (the direction the renderer
 * interpolates there); shared edges share their midpoint. */
bool prt_scene_subdivide(prt_scene *scene, int levels, prt_error *err);

/* The same connectivity and attributes, the new vertices moved onto the
 * smooth surface the normals describe: each level's edge midpoints by the
 * Phong tessellation (alpha 1/2) of their edge (subdivide_smooth.c), so the
 * facets converge to the shaded surface (the angle between a facet and its
 * shading normals halves with each level), which the flat subdivision never
 * does. Watertight; edges whose ends are duplicated with different normals
 * (hard edges) stay flat. Bounds are updated. */
bool prt_scene_subdivide_smooth(prt_scene *scene, int levels, prt_error *err);

/* Moves vertex mid, the flat midpoint of edge (a, b), onto the edge's Phong
 * tessellation (alpha 1/2) from a's and b's positions and normals: the step
 * of prt_scene_subdivide_smooth, also used by the bake's smooth refinement.
 * Symmetric in a, b bit for bit, so both sides of a shared edge move alike. */
void prt_scene_phong_midpoint(prt_scene *scene, uint32_t mid, uint32_t a, uint32_t b);

/* Frees everything and zeroes the struct; accepts a zeroed or half-built scene. */
void prt_scene_free(prt_scene *scene);

#endif
