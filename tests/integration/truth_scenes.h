/* Scenes the truth harness builds in code (test_prt_truth.c, model names
 * besides "default") and the material override it applies to a loaded
 * model. Only test_prt_truth.c includes this. */
#ifndef PRT_TESTS_INTEGRATION_TRUTH_SCENES_H
#define PRT_TESTS_INTEGRATION_TRUTH_SCENES_H

#include <math.h>
#include <stdio.h>

#include "../reference/ref_scenes.h"
#include "scene/scene.h"

/* "sphere-plate": a glossy sphere (rho_d 0.2, k_s 0.4, Phong 4; radius 0.5,
 * its bottom 0.15 above the plate) over a Lambertian plate (rho_d 0.6, 2.4 x
 * 2.4), so that the light the sphere's lobe sends onto the plate (glossy to
 * diffuse, the caustic of issue 18) is a large part of the plate's light near
 * the sphere and glossy-interreflected visibly differs from interreflected.
 * Smooth, shared vertices (a 128 x 64 UV sphere, a 40 x 40 plate grid). The
 * whole set is tilted by 50 degrees about X toward +Z, so that the default
 * camera (on +Z, looking along -Z at the bounds' centre) looks down onto the
 * plate instead of along it. */
#define TRUTH_SPHERE_PLATE_TILT_DEG 50.0

static inline void truth_tilt(double p[3])
{
    double a = TRUTH_SPHERE_PLATE_TILT_DEG * M_PI / 180, y = p[1], z = p[2];
    p[1] = y * cos(a) - z * sin(a);
    p[2] = y * sin(a) + z * cos(a);
}

static inline uint32_t truth_vertex(prt_scene *s, const double p[3], const double n[3], uint32_t material)
{
    double tp[3] = {p[0], p[1], p[2]}, tn[3] = {n[0], n[1], n[2]};
    truth_tilt(tp);
    truth_tilt(tn);
    return ref_scene_vertex(s, tp, tn, material);
}

static inline bool truth_scene_sphere_plate(prt_scene *s, prt_error *err)
{
    memset(s, 0, sizeof *s);
    const uint32_t sphere = ref_scene_material(s, 0.2, 0.4, 4, 0);
    const uint32_t plate = ref_scene_material(s, 0.6, 0, 0, 0);
    snprintf(s->materials[sphere].name, sizeof s->materials[sphere].name, "glossy sphere");
    snprintf(s->materials[plate].name, sizeof s->materials[plate].name, "diffuse plate");
    const int grid = 40, nu = 128, nv = 64;
    const double half = 1.2, radius = 0.5, centre[3] = {0, 0.65, 0};
    /* Plate: (grid + 1)^2 vertices in y = 0, facing +Y. */
    const double up[3] = {0, 1, 0};
    for (int i = 0; i <= grid; i++)
        for (int k = 0; k <= grid; k++) {
            double p[3] = {-half + 2 * half * i / grid, 0, -half + 2 * half * k / grid};
            truth_vertex(s, p, up, plate);
        }
    for (int i = 0; i < grid; i++)
        for (int k = 0; k < grid; k++) {
            uint32_t a = (uint32_t)(i * (grid + 1) + k), b = a + 1, c = a + (grid + 1) + 1, d = a + (grid + 1);
            ref_scene_triangle(s, a, b, c); /* counter-clockwise seen from +Y */
            ref_scene_triangle(s, a, c, d);
        }
    /* Sphere: one vertex per pole, nv - 1 rings of nu, normals outward. */
    const uint32_t top = truth_vertex(s, (double[3]){centre[0], centre[1] + radius, centre[2]}, up, sphere);
    const uint32_t ring0 = s->vertex_count;
    for (int j = 1; j < nv; j++)
        for (int i = 0; i < nu; i++) {
            double d[3], p[3];
            ref_sphere_point((double[3]){0, 0, 0}, 1, M_PI * j / nv, 2 * M_PI * i / nu, d);
            for (int k = 0; k < 3; k++)
                p[k] = centre[k] + radius * d[k];
            truth_vertex(s, p, d, sphere);
        }
    const uint32_t bottom =
        truth_vertex(s, (double[3]){centre[0], centre[1] - radius, centre[2]}, (double[3]){0, -1, 0}, sphere);
    /* Ring j's vertex i (azimuth from +X toward +Z); every triangle below is
     * counter-clockwise seen from outside. */
#define RING(j, i) (ring0 + (uint32_t)(((j) - 1) * nu + ((i) % nu)))
    for (int i = 0; i < nu; i++) {
        ref_scene_triangle(s, top, RING(1, i + 1), RING(1, i));
        ref_scene_triangle(s, bottom, RING(nv - 1, i), RING(nv - 1, i + 1));
        for (int j = 1; j < nv - 1; j++) {
            ref_scene_triangle(s, RING(j, i), RING(j, i + 1), RING(j + 1, i + 1));
            ref_scene_triangle(s, RING(j, i), RING(j + 1, i + 1), RING(j + 1, i));
        }
    }
#undef RING
    prt_scene_update_bounds(s);
    if (!s->positions || !s->normals || !s->indices || !s->vertex_material || !s->materials)
        return prt_fail(err, "sphere-plate: out of memory");
    return true;
}

/* PRT_TRUTH_GLOSSY=KS,S: every material glossy with weight KS (grey) and
 * Phong exponent S, its diffuse albedo scaled by 1 - KS (so that rho_d + k_s
 * stays at most what it was plus KS, <= 1 for albedos <= 1). Applied to the
 * scene before the bake, so the bake and the reference see the same
 * materials (a glossy teapot: its glTF material is k_s 0.04, s 0). */
static inline void truth_override_glossy(prt_scene *s, double ks, double phong_s)
{
    for (uint32_t i = 0; i < s->material_count; i++) {
        prt_material *m = &s->materials[i];
        for (int c = 0; c < 3; c++) {
            m->rho_d[c] *= (float)(1 - ks);
            m->k_s[c] = (float)ks;
        }
        m->phong_s = (float)phong_s;
    }
}

#endif
