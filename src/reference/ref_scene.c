/* The reference object and its scene: prt_reference_create/destroy (which
 * also call ref_light.c for the environment), the Embree device and scene,
 * the geometry rebased to the bounding-box centre, the copies of materials and
 * textures shading reads, and prt_ref_surface_at, the shading data at a hit.
 * The scene is most of what the object holds, so its lifecycle lives here. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/cpu.h"
#include "core/rotation.h"
#include "reference/reference_internal.h"

static void embree_error(void *user, enum RTCError code, const char *str)
{
    prt_reference *ref = user;
    /* Keep the first message: later ones are usually consequences. */
    int expected = 0;
    if (atomic_compare_exchange_strong(&ref->scene.embree_failed, &expected, 1))
        snprintf(ref->scene.embree_error, sizeof ref->scene.embree_error, "Embree error %d: %s",
                 (int)code, str ? str : "(no message)");
}

void prt_reference_destroy(prt_reference **pref)
{
    if (!pref || !*pref)
        return;
    prt_reference *ref = *pref;
    prt_ref_scene *sc = &ref->scene;
    if (sc->rtc)
        rtcReleaseScene(sc->rtc);
    if (sc->device)
        rtcReleaseDevice(sc->device);
    free(sc->nrm);
    free(sc->uv);
    free(sc->col);
    free(sc->tri_ng);
    free(sc->tri_mat);
    free(sc->materials);
    for (uint32_t i = 0; i < sc->texture_count; i++)
        free(sc->textures[i].rgb);
    free(sc->textures);
    prt_ref_light_free(ref);
    free(ref);
    *pref = NULL;
}

static double srgb_decode(double c)
{
    return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
}

static bool copy_textures(prt_ref_scene *sc, const prt_scene *scene, prt_error *err)
{
    if (!scene->texture_count)
        return true;
    sc->textures = calloc(scene->texture_count, sizeof *sc->textures);
    if (!sc->textures)
        return prt_fail(err, "scene: out of memory for textures");
    sc->texture_count = scene->texture_count;
    float lut[256];
    for (int i = 0; i < 256; i++)
        lut[i] = (float)srgb_decode(i / 255.0);
    for (uint32_t t = 0; t < scene->texture_count; t++) {
        const prt_texture *src = &scene->textures[t];
        if (src->width < 1 || src->height < 1 || !src->rgba)
            return prt_fail(err, "scene: texture %u is empty", t);
        size_t n = (size_t)src->width * (size_t)src->height;
        float *rgb = malloc(n * 3 * sizeof(float));
        if (!rgb)
            return prt_fail(err, "scene: out of memory for texture %u", t);
        for (size_t k = 0; k < n; k++)
            for (int c = 0; c < 3; c++)
                rgb[3 * k + c] = lut[src->rgba[4 * k + c]];
        sc->textures[t] = (prt_ref_texture){src->width, src->height, rgb,
                                            {src->average[0], src->average[1], src->average[2]}};
    }
    return true;
}

static bool copy_materials(prt_ref_scene *sc, const prt_scene *scene, prt_error *err)
{
    if (!scene->material_count)
        return true;
    sc->materials = malloc(scene->material_count * sizeof *sc->materials);
    if (!sc->materials)
        return prt_fail(err, "scene: out of memory for materials");
    memcpy(sc->materials, scene->materials, scene->material_count * sizeof *sc->materials);
    sc->material_count = scene->material_count;
    for (uint32_t m = 0; m < sc->material_count; m++) {
        const prt_material *mat = &sc->materials[m];
        bool finite = isfinite(mat->rho_d[0]) && isfinite(mat->rho_d[1]) &&
                      isfinite(mat->rho_d[2]) && isfinite(mat->k_s[0]) &&
                      isfinite(mat->k_s[1]) && isfinite(mat->k_s[2]) && !isnan(mat->phong_s);
        if (!finite || mat->phong_s < 0)
            return prt_fail(err, "scene: material %u ('%s') has invalid shading factors", m,
                            mat->name);
    }
    return true;
}

static bool build_geometry(prt_ref_scene *sc, const prt_scene *scene, const double *rot,
                           prt_error *err)
{
    uint32_t nv = scene->vertex_count, nt = scene->triangle_count;
    sc->vertex_count = nv;
    sc->triangle_count = nt;
    if (nt && (!scene->positions || !scene->indices || !scene->vertex_material))
        return prt_fail(err, "scene: triangles without positions, indices or materials");
    if (nt && !scene->material_count)
        return prt_fail(err, "scene: triangles but no materials");

    /* Centre and radius from the positions themselves (bounds_* may be stale). */
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t v = 0; v < nv; v++)
        for (int i = 0; i < 3; i++) {
            double x = scene->positions[3 * (size_t)v + i];
            if (!isfinite(x))
                return prt_fail(err, "scene: vertex %u has a non-finite position", v);
            lo[i] = fmin(lo[i], x);
            hi[i] = fmax(hi[i], x);
        }
    sc->radius = 0;
    for (int i = 0; i < 3; i++) {
        sc->centre[i] = nv ? 0.5 * (lo[i] + hi[i]) : 0;
        double h = nv ? 0.5 * (hi[i] - lo[i]) : 0;
        sc->radius += h * h;
    }
    sc->radius = sqrt(sc->radius);
    if (!(sc->radius > 0))
        sc->radius = 1;
    sc->offset = PRT_REFERENCE_OFFSET * sc->radius;

    RTCGeometry geom = rtcNewGeometry(sc->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    if (!geom)
        return prt_fail(err, "scene: %s", sc->embree_error);
    float *pos = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                         3 * sizeof(float), nv ? nv : 1);
    uint32_t *idx = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                            3 * sizeof(uint32_t), nt ? nt : 1);
    sc->nrm = scene->normals ? malloc((size_t)nv * 3 * sizeof(float) + 1) : NULL;
    sc->uv = scene->uvs ? malloc((size_t)nv * 2 * sizeof(float) + 1) : NULL;
    sc->col = scene->colors ? malloc((size_t)nv * 4 * sizeof(float) + 1) : NULL;
    sc->tri_ng = malloc((size_t)nt * 3 * sizeof(double) + 1);
    sc->tri_mat = malloc((size_t)nt * sizeof(uint32_t) + 1);
    if (!pos || !idx || (scene->normals && !sc->nrm) || (scene->uvs && !sc->uv) ||
        (scene->colors && !sc->col) || !sc->tri_ng || !sc->tri_mat) {
        rtcReleaseGeometry(geom);
        return prt_fail(err, "scene: out of memory for %u triangles", nt);
    }
    for (uint32_t v = 0; v < nv; v++) {
        double p[3], q[3];
        for (int i = 0; i < 3; i++)
            p[i] = scene->positions[3 * (size_t)v + i] - sc->centre[i];
        prt_rot_apply(rot, p, q);
        for (int i = 0; i < 3; i++)
            pos[3 * (size_t)v + i] = (float)q[i];
        if (sc->nrm) {
            for (int i = 0; i < 3; i++)
                p[i] = scene->normals[3 * (size_t)v + i];
            prt_rot_apply(rot, p, q);
            for (int i = 0; i < 3; i++)
                sc->nrm[3 * (size_t)v + i] = (float)q[i];
        }
    }
    if (sc->uv)
        memcpy(sc->uv, scene->uvs, (size_t)nv * 2 * sizeof(float));
    if (sc->col)
        memcpy(sc->col, scene->colors, (size_t)nv * 4 * sizeof(float));
    for (uint32_t t = 0; t < nt; t++) {
        const uint32_t *tri = scene->indices + 3 * (size_t)t;
        for (int k = 0; k < 3; k++)
            if (tri[k] >= nv) {
                rtcReleaseGeometry(geom);
                return prt_fail(err, "scene: triangle %u uses vertex %u of %u", t, tri[k], nv);
            }
        uint32_t m = scene->vertex_material[tri[0]];
        if (m >= scene->material_count) {
            rtcReleaseGeometry(geom);
            return prt_fail(err, "scene: vertex %u has material %u of %u", tri[0], m,
                            scene->material_count);
        }
        sc->tri_mat[t] = m;
        memcpy(idx + 3 * (size_t)t, tri, 3 * sizeof(uint32_t));
        double e1[3], e2[3], n[3];
        for (int i = 0; i < 3; i++) {
            e1[i] = (double)pos[3 * (size_t)tri[1] + i] - pos[3 * (size_t)tri[0] + i];
            e2[i] = (double)pos[3 * (size_t)tri[2] + i] - pos[3 * (size_t)tri[0] + i];
        }
        n[0] = e1[1] * e2[2] - e1[2] * e2[1];
        n[1] = e1[2] * e2[0] - e1[0] * e2[2];
        n[2] = e1[0] * e2[1] - e1[1] * e2[0];
        double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int i = 0; i < 3; i++)
            sc->tri_ng[3 * (size_t)t + i] = l > 0 ? n[i] / l : 0;
    }
    sc->pos = nt ? pos : NULL; /* the buffers live as long as the attached geometry */
    sc->idx = nt ? idx : NULL;
    if (nt) {
        rtcCommitGeometry(geom);
        rtcAttachGeometry(sc->rtc, geom);
    }
    rtcReleaseGeometry(geom);
    return true;
}

/* The Embree device (configured by prt_embree_config) and an empty scene;
 * the error callback records into ref->scene. */
static bool create_device(prt_reference *ref, int build_threads, prt_error *err)
{
    prt_ref_scene *sc = &ref->scene;
    char config[64];
    if (!prt_embree_config(config, sizeof config, build_threads, err))
        return false;
    sc->device = rtcNewDevice(config);
    if (!sc->device)
        return prt_fail(err, "reference: cannot create the Embree device (error %d)",
                        (int)rtcGetDeviceError(NULL));
    rtcSetDeviceErrorFunction(sc->device, embree_error, ref);
    sc->rtc = rtcNewScene(sc->device);
    if (!sc->rtc)
        return prt_fail(err, "reference: %s", sc->embree_error);
    rtcSetSceneFlags(sc->rtc, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    rtcSetSceneBuildQuality(sc->rtc, RTC_BUILD_QUALITY_HIGH);
    return true;
}

bool prt_reference_create(prt_reference **out, const prt_scene *scene, const prt_image *env,
                          const prt_reference_params *params, prt_error *err)
{
    *out = NULL;
    prt_reference_params p = params ? *params : (prt_reference_params){0};
    if (p.policy < PRT_POLICY_UNSHADOWED || p.policy >= PRT_POLICY_COUNT)
        return prt_fail(err, "reference: unknown policy %d", (int)p.policy);
    if (p.bounces < 0 || p.bounces > 1000)
        return prt_fail(err, "reference: bounces must be 0 .. 1000, not %d", p.bounces);
    if (p.control_variate_order < 0 || p.control_variate_order > PRT_SH_MAX_ORDER)
        return prt_fail(err, "reference: control variate order must be 0 .. %d, not %d",
                        PRT_SH_MAX_ORDER, p.control_variate_order);
    if (p.env_order < 0 || p.env_order > PRT_SH_MAX_ORDER)
        return prt_fail(err, "reference: env order must be 0 .. %d, not %d", PRT_SH_MAX_ORDER,
                        p.env_order);
    prt_reference *ref = calloc(1, sizeof *ref);
    if (!ref)
        return prt_fail(err, "reference: out of memory");
    ref->opt.policy = p.policy;
    ref->opt.bounces = prt_policy_interreflects(p.policy) ? p.bounces : 0;
    ref->opt.sampling = p.sampling;
    ref->opt.indirect_texture_average = p.indirect_texture_average;
    double obj_rot[9];
    if (p.rotate_object)
        memcpy(obj_rot, p.rotate_object, sizeof obj_rot);
    else
        prt_rot_identity(obj_rot);

    bool ok = create_device(ref, p.build_threads, err);
    if (ok)
        ok = build_geometry(&ref->scene, scene, obj_rot, err);
    if (ok)
        ok = copy_materials(&ref->scene, scene, err);
    if (ok)
        ok = copy_textures(&ref->scene, scene, err);
    if (ok)
        ok = prt_ref_light_build(ref, env, &p, err);
    if (ok) {
        rtcCommitScene(ref->scene.rtc);
        if (ref->scene.embree_failed)
            ok = prt_fail(err, "reference: %s", ref->scene.embree_error);
    }
    if (!ok) {
        prt_reference_destroy(&ref);
        return false;
    }
    *out = ref;
    return true;
}

double prt_reference_scene_radius(const prt_reference *ref)
{
    return ref->scene.radius;
}

/* ---- Shading data at a hit ----------------------------------------------- */

/* Bilinear, repeat-wrapped lookup of a linear texture at glTF UV (v down). */
static void texture_sample(const prt_ref_texture *t, double u, double v, double out[3])
{
    double x = u * t->width - 0.5, y = v * t->height - 0.5;
    double fx = floor(x), fy = floor(y);
    double ax = x - fx, ay = y - fy;
    long x0 = (long)fx, y0 = (long)fy;
    out[0] = out[1] = out[2] = 0;
    for (int k = 0; k < 4; k++) {
        long xi = x0 + (k & 1), yi = y0 + (k >> 1);
        xi %= t->width;
        yi %= t->height;
        if (xi < 0)
            xi += t->width;
        if (yi < 0)
            yi += t->height;
        double wgt = ((k & 1) ? ax : 1 - ax) * ((k >> 1) ? ay : 1 - ay);
        const float *p = t->rgb + ((size_t)yi * t->width + xi) * 3;
        for (int c = 0; c < 3; c++)
            out[c] += wgt * p[c];
    }
}

bool prt_ref_surface_at(const prt_reference *ref, unsigned prim, double bu, double bv,
                        const double wo[3], bool primary, prt_ref_surface *s)
{
    const prt_ref_scene *sc = &ref->scene;
    const uint32_t *tri = sc->idx + 3 * (size_t)prim;
    double b[3] = {1.0 - bu - bv, bu, bv};
    const prt_material *m = &sc->materials[sc->tri_mat[prim]];
    for (int i = 0; i < 3; i++) {
        s->p[i] = 0;
        s->n[i] = 0;
        s->ng[i] = sc->tri_ng[3 * (size_t)prim + i];
    }
    for (int k = 0; k < 3; k++)
        for (int i = 0; i < 3; i++) {
            s->p[i] += b[k] * sc->pos[3 * (size_t)tri[k] + i];
            if (sc->nrm)
                s->n[i] += b[k] * sc->nrm[3 * (size_t)tri[k] + i];
        }
    if (!sc->nrm || !prt_ref_normalize3(s->n))
        memcpy(s->n, s->ng, sizeof s->n);
    if (prt_ref_dot3(s->ng, wo) < 0) {
        if (!m->double_sided)
            return false;
        for (int i = 0; i < 3; i++) {
            s->ng[i] = -s->ng[i];
            s->n[i] = -s->n[i];
        }
    }
    for (int c = 0; c < 3; c++) {
        s->rho[c] = m->rho_d[c];
        s->ks[c] = m->k_s[c];
    }
    if (sc->col)
        for (int c = 0; c < 3; c++) {
            double v = 0;
            for (int k = 0; k < 3; k++)
                v += b[k] * sc->col[4 * (size_t)tri[k] + c];
            s->rho[c] *= v;
        }
    if (sc->uv && m->texture >= 0 && (uint32_t)m->texture < sc->texture_count) {
        double uv[2] = {0, 0}, t[3];
        for (int k = 0; k < 3; k++)
            for (int i = 0; i < 2; i++)
                uv[i] += b[k] * sc->uv[2 * (size_t)tri[k] + i];
        const prt_ref_texture *tex = &sc->textures[m->texture];
        if (!primary && ref->opt.indirect_texture_average)
            memcpy(t, tex->average, sizeof t);
        else
            texture_sample(tex, uv[0], uv[1], t);
        for (int c = 0; c < 3; c++)
            s->rho[c] *= t[c];
    }
    s->s = m->phong_s;
    /* The light's zonal kernels are per material (ref_light.c). */
    s->kernel = ref->kernel ? ref->kernel + (size_t)sc->tri_mat[prim] * ref->order : NULL;
    s->cv_kernel = ref->cv.kernel ? ref->cv.kernel + (size_t)sc->tri_mat[prim] * ref->cv.order
                                  : NULL;
    return true;
}
