/* Shared by the GPU tests: device with validation, skip rule, and an
 * in-memory prt_file of a tessellated unit sphere whose unshadowed diffuse
 * transfer is analytic, T_lm = (A_l / pi) Y_lm(n) (Ramamoorthi-Hanrahan
 * clamped-cosine factors A_l = pi, 2 pi / 3, pi / 4, 0, -pi / 24, ...). */
#ifndef PRT_TESTS_GPU_TEST_H
#define PRT_TESTS_GPU_TEST_H

#include <stdint.h>

#include "gpu/gpu.h"
#include "prtfile/prtfile.h"
#include "render/renderer.h"
#include "sh/sh.h"
#include "test.h"

/* Opens a device with validation on. No device at all: exit 77 (skip),
 * unless PRT_REQUIRE_GPU is set (CI), where it is a failure. */
static inline void prt_test_gpu_open(prt_gpu *gpu)
{
    prt_error err;
    prt_gpu_params p = {.validation = true};
    if (!prt_gpu_create(gpu, &p, &err)) {
        const char *req = getenv("PRT_REQUIRE_GPU");
        if (err.code == PRT_ERROR_NO_DEVICE && !(req && *req && strcmp(req, "0") != 0)) {
            printf("SKIP: %s\n", err.message);
            exit(77);
        }
        fprintf(stderr, "FAIL: %s\n", err.message);
        exit(1);
    }
}

/* Destroys and checks that validation said nothing. */
static inline void prt_test_gpu_close(prt_gpu *gpu)
{
    prt_gpu_destroy(gpu);
    CHECK(gpu->validation_messages == 0, "%d validation messages (see above)", gpu->validation_messages);
}

/* Clamped-cosine factor A_l (irradiance kernel) times 1 / pi. */
static inline double prt_test_cosine_lobe(int l)
{
    if (l == 0)
        return 1.0;
    if (l == 1)
        return 2.0 / 3.0;
    if (l % 2)
        return 0.0;
    /* A_l = 2 pi (-1)^(l/2 - 1) / ((l + 2)(l - 1)) * l! / (2^l ((l/2)!)^2) */
    double c = 1.0; /* l! / (2^l ((l/2)!)^2) = prod_{k=1}^{l/2} (2k - 1) / (2k) */
    for (int k = 1; k <= l / 2; k++)
        c *= (2.0 * k - 1) / (2.0 * k);
    return 2.0 * ((l / 2 - 1) % 2 ? -1.0 : 1.0) / ((l + 2.0) * (l - 1.0)) * c;
}

static inline uint32_t prt_test_rand(uint32_t *state)
{
    *state = *state * 1664525u + 1013904223u;
    return *state >> 8;
}
/* Uniform in [-1, 1). */
static inline float prt_test_randf(uint32_t *state)
{
    return (float)prt_test_rand(state) / 8388608.0f - 1.0f;
}

typedef enum prt_test_glossy {
    PRT_TEST_GLOSSY_NONE = 0,
    PRT_TEST_GLOSSY_RANDOM,     /* random matrices on every other vertex's slot (relight check only) */
    PRT_TEST_GLOSSY_HEMISPHERE, /* the unshadowed M's action on a constant environment: column 0 only */
    PRT_TEST_GLOSSY_IDENTITY,   /* M = I (L_in = L everywhere): rotation covariant */
    PRT_TEST_GLOSSY_RANDOM_ALL, /* random matrices on every vertex, slot v for vertex v (relight check only) */
} prt_test_glossy;

typedef struct prt_test_sphere_params {
    int order, channels;        /* channels 1 or 3 (3: the three channels differ by a factor) */
    int nlat, nlon;             /* rings and segments; poles on +-z */
    prt_test_glossy glossy;
    float rho_d, k_s, phong_s;
    bool random_diffuse;        /* random T instead of the analytic one */
    double radius;              /* 0: 1 */
} prt_test_sphere_params;

static inline void prt_test_file_free(prt_file *f)
{
    free(f->scene.positions);
    free(f->scene.normals);
    free(f->scene.indices);
    free(f->scene.vertex_material);
    free(f->scene.materials);
    for (uint32_t i = 0; i < f->transfer_count; i++)
        prt_transfer_free(&f->transfers[i]); /* with any compressed forms */
    free(f->transfers);
    memset(f, 0, sizeof *f);
}

/* Funk-Hecke: the hemisphere about n has coefficients h_l Y_lm(n), h_l =
 * 2 pi int_0^1 P_l(t) dt; returns int_0^1 P_l. */
static inline double prt_test_legendre_half_integral(int l)
{
    if (l == 0)
        return 1.0;
    if (l % 2 == 0)
        return 0.0;
    /* int_0^1 P_l = (P_(l-1)(0) - P_(l+1)(0)) / (2l + 1) */
    double p[40];
    p[0] = 1;
    p[1] = 0;
    for (int k = 1; k < l + 1; k++)
        p[k + 1] = -(double)k / (k + 1) * p[k - 1];
    return (p[l - 1] - p[l + 1]) / (2.0 * l + 1);
}

static inline void prt_test_sphere(prt_file *f, const prt_test_sphere_params *p)
{
    memset(f, 0, sizeof *f);
    prt_scene *s = &f->scene;
    int nlat = p->nlat, nlon = p->nlon, nc = p->order * p->order, ch = p->channels;
    double rad = p->radius > 0 ? p->radius : 1.0;
    uint32_t nv = (uint32_t)(2 + (nlat - 1) * nlon), nt = (uint32_t)(2 * nlon * (nlat - 1));
    s->vertex_count = nv;
    s->triangle_count = nt;
    s->positions = calloc(3 * nv, sizeof(float));
    s->normals = calloc(3 * nv, sizeof(float));
    s->indices = calloc(3 * nt, sizeof(uint32_t));
    s->vertex_material = calloc(nv, sizeof(uint32_t));
    s->material_count = 1;
    s->materials = calloc(1, sizeof(prt_material));
    prt_material *m = &s->materials[0];
    snprintf(m->name, sizeof m->name, "test");
    m->texture = -1;
    for (int c = 0; c < 3; c++) {
        m->rho_d[c] = p->rho_d;
        m->k_s[c] = p->k_s;
    }
    m->phong_s = p->phong_s;
    /* glTF factors that prt_material_derive maps to the same rho_d / k_s
     * (files re-derive on read): pure Lambertian, or pure metal for k_s. */
    m->metallic = p->k_s > 0 && p->rho_d == 0 ? 1.0f : 0.0f;
    m->specular = p->k_s > 0 ? 1.0f : 0.0f;
    m->roughness = 1.0f;
    for (int c = 0; c < 3; c++)
        m->base_color[c] = p->k_s > 0 && p->rho_d == 0 ? p->k_s : p->rho_d;
    m->base_color[3] = 1.0f;
    uint32_t v = 0;
    for (int j = 0; j <= nlat; j++) {
        int segs = (j == 0 || j == nlat) ? 1 : nlon;
        for (int i = 0; i < segs; i++, v++) {
            double th = M_PI * j / nlat, ph = 2 * M_PI * i / nlon;
            double n[3] = {sin(th) * cos(ph), sin(th) * sin(ph), cos(th)};
            if (j == 0 || j == nlat)
                n[0] = n[1] = 0, n[2] = j == 0 ? 1 : -1;
            for (int k = 0; k < 3; k++) {
                s->normals[3 * v + k] = (float)n[k];
                s->positions[3 * v + k] = (float)(rad * n[k]);
            }
        }
    }
    /* ring j (1..nlat-1), segment i -> vertex index */
#define RING(j, i) (1u + (uint32_t)((j) - 1) * (uint32_t)nlon + (uint32_t)(((i) % nlon)))
    uint32_t t = 0, south = nv - 1;
    for (int i = 0; i < nlon; i++) { /* counter-clockwise seen from outside */
        uint32_t *tri = &s->indices[3 * t++];
        tri[0] = 0, tri[1] = RING(1, i), tri[2] = RING(1, i + 1);
    }
    for (int j = 1; j < nlat - 1; j++)
        for (int i = 0; i < nlon; i++) {
            uint32_t a = RING(j, i), b = RING(j + 1, i), c = RING(j + 1, i + 1), d = RING(j, i + 1);
            uint32_t *tri = &s->indices[3 * t++];
            tri[0] = a, tri[1] = b, tri[2] = c;
            tri = &s->indices[3 * t++];
            tri[0] = a, tri[1] = c, tri[2] = d;
        }
    for (int i = 0; i < nlon; i++) {
        uint32_t *tri = &s->indices[3 * t++];
        tri[0] = RING(nlat - 1, i), tri[1] = south, tri[2] = RING(nlat - 1, i + 1);
    }
#undef RING
    for (int k = 0; k < 3; k++) {
        s->bounds_min[k] = (float)-rad;
        s->bounds_max[k] = (float)rad;
    }

    f->transfer_count = 1;
    f->transfers = calloc(1, sizeof(prt_transfer));
    prt_transfer *tr = &f->transfers[0];
    tr->policy = PRT_POLICY_UNSHADOWED;
    tr->order = p->order;
    tr->channels = ch;
    tr->vertex_count = nv;
    tr->diffuse = calloc((size_t)nv * ch * nc, sizeof(float));
    tr->glossy_slot = malloc(sizeof(int32_t) * nv);
    uint32_t state = 12345u + (uint32_t)(p->order * 7 + ch);
    for (uint32_t vv = 0; vv < nv; vv++) {
        double n[3] = {s->normals[3 * vv], s->normals[3 * vv + 1], s->normals[3 * vv + 2]};
        double y[PRT_SH_MAX_COEFFS];
        prt_sh_eval_d(p->order, n, y);
        for (int c = 0; c < ch; c++)
            for (int l = 0; l < p->order; l++)
                for (int mm = -l; mm <= l; mm++) {
                    int i = l * (l + 1) + mm;
                    float val = (float)(prt_test_cosine_lobe(l) * y[i] * (1.0 - 0.2 * c));
                    if (p->random_diffuse)
                        val = prt_test_randf(&state);
                    tr->diffuse[((size_t)vv * ch + c) * nc + i] = val;
                }
    }
    uint32_t g = 0;
    for (uint32_t vv = 0; vv < nv; vv++) {
        bool has = p->glossy != PRT_TEST_GLOSSY_NONE && (p->glossy != PRT_TEST_GLOSSY_RANDOM || vv % 2 == 0);
        tr->glossy_slot[vv] = has ? (int32_t)g++ : -1;
    }
    tr->glossy_count = g;
    if (g) {
        size_t per = (size_t)ch * nc * nc;
        tr->glossy = calloc(g * per, sizeof(float));
        for (uint32_t vv = 0; vv < nv; vv++) {
            int32_t slot = tr->glossy_slot[vv];
            if (slot < 0)
                continue;
            float *mat = tr->glossy + slot * per;
            double n[3] = {s->normals[3 * vv], s->normals[3 * vv + 1], s->normals[3 * vv + 2]};
            double y[PRT_SH_MAX_COEFFS];
            prt_sh_eval_d(p->order, n, y);
            for (int c = 0; c < ch; c++)
                for (int j = 0; j < nc; j++)
                    for (int k = 0; k < nc; k++) {
                        float val = 0;
                        if (p->glossy == PRT_TEST_GLOSSY_RANDOM || p->glossy == PRT_TEST_GLOSSY_RANDOM_ALL)
                            val = prt_test_randf(&state);
                        else if (p->glossy == PRT_TEST_GLOSSY_IDENTITY)
                            val = j == k;
                        else if (k == 0) { /* M_j0 = Y_00 int_H(n) Y_j = Y_00 2 pi I_l Y_j(n) */
                            int l = (int)sqrt((double)j);
                            val = (float)(0.28209479177387814 * 2 * M_PI * prt_test_legendre_half_integral(l) * y[j]);
                        }
                        mat[((size_t)c * nc + j) * nc + k] = val;
                    }
        }
    }
}

#endif
