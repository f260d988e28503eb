/* A small hand-made prt_file for the .prt tests: a grid mesh with two
 * materials (one textured, one glossy), uvs, vertex colours and the three
 * policies' transfers filled with reproducible pseudo-random values. */
#ifndef PRT_TESTS_PRTFILE_SYNTHETIC_H
#define PRT_TESTS_PRTFILE_SYNTHETIC_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "prtfile/prtfile.h"

static uint32_t synth_rng(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}

/* Uniform in [-amp, amp], with some values spanning many binades so that
 * float16 is tested on small and subnormal magnitudes too. */
static float synth_value(uint32_t *s, float amp)
{
    float u = (float)synth_rng(s) / 16777216.0f * 2 - 1;
    float scale = (synth_rng(s) % 8 == 0) ? (float)ldexp(1.0, -(int)(synth_rng(s) % 20)) : 1.0f;
    return u * amp * scale;
}

static void synth_file(prt_file *f, int order, int grid)
{
    memset(f, 0, sizeof *f);
    prt_scene *s = &f->scene;
    uint32_t nv = (uint32_t)((grid + 1) * (grid + 1)), nt = (uint32_t)(2 * grid * grid);
    s->vertex_count = nv;
    s->triangle_count = nt;
    s->positions = calloc(3 * nv, sizeof(float));
    s->normals = calloc(3 * nv, sizeof(float));
    s->uvs = calloc(2 * nv, sizeof(float));
    s->colors = calloc(4 * nv, sizeof(float));
    s->indices = calloc(3 * nt, sizeof(uint32_t));
    s->vertex_material = calloc(nv, sizeof(uint32_t));
    for (int j = 0; j <= grid; j++)
        for (int i = 0; i <= grid; i++) {
            uint32_t v = (uint32_t)(j * (grid + 1) + i);
            s->positions[3 * v] = (float)i / grid;
            s->positions[3 * v + 2] = -(float)j / grid;
            s->normals[3 * v + 1] = 1;
            s->uvs[2 * v] = (float)i / grid;
            s->uvs[2 * v + 1] = (float)j / grid;
            for (int c = 0; c < 4; c++)
                s->colors[4 * v + c] = 0.25f * (float)(c + 1);
            s->vertex_material[v] = i < grid / 2 ? 0 : 1;
        }
    uint32_t *ix = s->indices;
    for (int j = 0; j < grid; j++)
        for (int i = 0; i < grid; i++) {
            uint32_t a = (uint32_t)(j * (grid + 1) + i), b = a + 1, c = a + (uint32_t)grid + 1, d = c + 1;
            *ix++ = a, *ix++ = b, *ix++ = d;
            *ix++ = a, *ix++ = d, *ix++ = c;
        }
    s->material_count = 2;
    s->materials = calloc(2, sizeof(prt_material));
    prt_material *m = s->materials;
    snprintf(m[0].name, sizeof m[0].name, "textured diffuse");
    m[0].base_color[0] = m[0].base_color[1] = m[0].base_color[2] = m[0].base_color[3] = 1;
    m[0].roughness = 1;
    m[0].specular = 0;
    m[0].texture = 0;
    snprintf(m[1].name, sizeof m[1].name, "glossy red");
    m[1].base_color[0] = 0.8f, m[1].base_color[1] = 0.1f, m[1].base_color[2] = 0.1f, m[1].base_color[3] = 1;
    m[1].roughness = 0.3f;
    m[1].specular = 1;
    m[1].texture = -1;
    m[1].double_sided = 1;
    prt_material_derive(&m[0]);
    prt_material_derive(&m[1]);
    s->texture_count = 1;
    s->textures = calloc(1, sizeof(prt_texture));
    s->textures[0].width = 3;
    s->textures[0].height = 2;
    s->textures[0].rgba = malloc(3 * 2 * 4);
    for (int k = 0; k < 24; k++)
        s->textures[0].rgba[k] = (uint8_t)(k * 11);
    s->textures[0].average[0] = 0.3f, s->textures[0].average[1] = 0.4f, s->textures[0].average[2] = 0.5f;
    prt_scene_update_bounds(s);
    snprintf(f->source, sizeof f->source, "synthetic/grid.gltf");

    uint32_t seed = 12345;
    f->transfer_count = 3;
    f->transfers = calloc(3, sizeof(prt_transfer));
    int n2 = order * order;
    for (int p = 0; p < 3; p++) {
        prt_transfer *t = &f->transfers[p];
        t->policy = (prt_policy)p;
        t->order = order;
        t->bounces = p == 2 ? 2 : 0;
        t->samples = 256 << p;
        t->seed = 7u + (uint32_t)p;
        t->channels = p == 2 ? 3 : 1;
        t->vertex_count = nv;
        t->diffuse_stderr = 0.001f * (float)(p + 1);
        t->glossy_stderr = 0.002f * (float)(p + 1);
        t->fit = p & 1 ? PRT_FIT_LEAST_SQUARES : PRT_FIT_VERTEX;
        t->refined_vertices = (uint32_t)p;
        t->refine_threshold = 0.01f * (float)p;
        if (t->fit == PRT_FIT_LEAST_SQUARES) /* the 'FITP' record; vertex sampling's stays zero (absent) */
            t->fit_record = (prt_fit_record){.sample_levels = 2, .sample_threshold = 0.03f, .dense_triangles = 17,
                                             .smoothness = 0.25f, .max_depth = 1, .vertex_budget = 1.5f,
                                             .smooth_refine = 1, .moved_samples = 1};
        size_t nd = (size_t)nv * (size_t)t->channels * (size_t)n2;
        t->diffuse = malloc(nd * sizeof(float));
        for (size_t i = 0; i < nd; i++)
            t->diffuse[i] = synth_value(&seed, 1.0f);
        t->glossy_slot = malloc(nv * sizeof(int32_t));
        for (uint32_t v = 0; v < nv; v++)
            t->glossy_slot[v] = s->vertex_material[v] == 1 ? (int32_t)t->glossy_count++ : -1;
        size_t ng = (size_t)t->glossy_count * (size_t)t->channels * (size_t)n2 * (size_t)n2;
        t->glossy = malloc(ng * sizeof(float));
        for (size_t i = 0; i < ng; i++)
            t->glossy[i] = synth_value(&seed, 2.0f);
    }
}

#endif
