/* The reference path tracer: scene set-up (Embree), the environment, and the
 * multi-threaded progressive render loop. Shading is in integrator.c. */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/cpu.h"
#include "core/rotation.h"
#include "image/envmap.h"
#include "reference/reference_internal.h"

static void embree_error(void *user, enum RTCError code, const char *str)
{
    prt_reference *ref = user;
    /* Keep the first message: later ones are usually consequences. */
    int expected = 0;
    if (atomic_compare_exchange_strong(&ref->embree_failed, &expected, 1))
        snprintf(ref->embree_error, sizeof ref->embree_error, "Embree error %d: %s", (int)code,
                 str ? str : "(no message)");
}

void prt_reference_destroy(prt_reference **pref)
{
    if (!pref || !*pref)
        return;
    prt_reference *ref = *pref;
    if (ref->rtc_scene)
        rtcReleaseScene(ref->rtc_scene);
    if (ref->device)
        rtcReleaseDevice(ref->device);
    free(ref->nrm);
    free(ref->uv);
    free(ref->col);
    free(ref->tri_ng);
    free(ref->tri_mat);
    free(ref->materials);
    free(ref->kernel);
    free(ref->cv_kernel);
    for (uint32_t i = 0; i < ref->texture_count; i++)
        free(ref->textures[i].rgb);
    free(ref->textures);
    prt_env_dist_free(&ref->env);
    prt_env_dist_free(&ref->sh_dist);
    free(ref);
    *pref = NULL;
}

static double srgb_decode(double c)
{
    return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
}

static bool copy_textures(prt_reference *ref, const prt_scene *scene, prt_error *err)
{
    if (!scene->texture_count)
        return true;
    ref->textures = calloc(scene->texture_count, sizeof *ref->textures);
    if (!ref->textures)
        return prt_fail(err, "scene: out of memory for textures");
    ref->texture_count = scene->texture_count;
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
        ref->textures[t] = (prt_ref_texture){src->width, src->height, rgb,
                                             {src->average[0], src->average[1], src->average[2]}};
    }
    return true;
}

/* Order-N coefficients of the map: sum over pixels of L Y(pixel centre) dw,
 * the same definition as the SH library's projection, computed here
 * independently so the reference can check it. */
static void project_env(const prt_image *env, int order, double *coeffs)
{
    int n = prt_sh_count(order);
    double y[PRT_SH_MAX_COEFFS];
    memset(coeffs, 0, sizeof(double) * 3 * n);
    for (int j = 0; j < env->height; j++) {
        double omega = prt_latlong_pixel_solid_angle(j, env->width, env->height);
        for (int i = 0; i < env->width; i++) {
            double d[3];
            prt_latlong_to_dir((i + 0.5) / env->width, (j + 0.5) / env->height, d);
            prt_sh_eval_d(order, d, y);
            const float *p = prt_image_pixel(env, i, j);
            for (int k = 0; k < n; k++)
                for (int c = 0; c < 3; c++)
                    coeffs[3 * k + c] += p[c] * y[k] * omega;
        }
    }
}

/* A sampling table of |L_N| (the largest channel magnitude) on a lat-long
 * grid fine enough for order N: 8N x 4N texels, at least 64 x 32. */
static bool build_sh_table(prt_reference *ref, prt_error *err)
{
    int h = 4 * ref->order < 32 ? 32 : 4 * ref->order, w = 2 * h;
    prt_image mag;
    if (!prt_image_create(&mag, w, h, 3, err))
        return false;
    int n = prt_sh_count(ref->order);
    double y[PRT_SH_MAX_COEFFS];
    for (int j = 0; j < h; j++)
        for (int i = 0; i < w; i++) {
            double d[3];
            prt_latlong_to_dir((i + 0.5) / w, (j + 0.5) / h, d);
            prt_sh_eval_d(ref->order, d, y);
            double m = 0;
            for (int c = 0; c < 3; c++) {
                double v = 0;
                for (int k = 0; k < n; k++)
                    v += ref->sh[3 * k + c] * y[k];
                m = fmax(m, fabs(v));
            }
            float *p = prt_image_pixel(&mag, i, j);
            p[0] = p[1] = p[2] = (float)m; /* luminance weights sum to 1 */
        }
    bool ok = prt_env_dist_build(&ref->sh_dist, &mag, err);
    prt_image_free(&mag);
    return ok;
}

/* The control variate: the order-N projection of the map with every texel's
 * luminance clamped to PRT_REFERENCE_CV_CLAMP times the mean, so that a sun
 * does not ring through it. */
static bool setup_control_variate(prt_reference *ref, const prt_image *env, int order,
                                  prt_error *err)
{
    prt_image clamped;
    if (!prt_image_create(&clamped, env->width, env->height, 3, err))
        return false;
    double limit = PRT_REFERENCE_CV_CLAMP * ref->env.total / (4 * M_PI);
    for (size_t k = 0; k < (size_t)env->width * env->height; k++) {
        double l = ref->env.lum[k], scale = l > limit ? limit / l : 1;
        for (int c = 0; c < 3; c++)
            clamped.pixels[3 * k + c] = (float)(env->pixels[3 * k + c] * scale);
    }
    ref->cv_order = order;
    project_env(&clamped, order, ref->cv_sh);
    prt_image_free(&clamped);
    prt_ref_phong_factors(order, 1.0, ref->cv_cosine);
    ref->cv_kernel = malloc((size_t)(ref->material_count ? ref->material_count : 1) * order *
                            sizeof(double));
    if (!ref->cv_kernel)
        return prt_fail(err, "reference: out of memory");
    for (uint32_t m = 0; m < ref->material_count; m++)
        prt_ref_phong_factors(order, ref->materials[m].phong_s, ref->cv_kernel + (size_t)m * order);
    return true;
}

static bool build_geometry(prt_reference *ref, const prt_scene *scene, const double *rot,
                           prt_error *err)
{
    uint32_t nv = scene->vertex_count, nt = scene->triangle_count;
    ref->vertex_count = nv;
    ref->triangle_count = nt;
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
    ref->radius = 0;
    for (int i = 0; i < 3; i++) {
        ref->centre[i] = nv ? 0.5 * (lo[i] + hi[i]) : 0;
        double h = nv ? 0.5 * (hi[i] - lo[i]) : 0;
        ref->radius += h * h;
    }
    ref->radius = sqrt(ref->radius);
    if (!(ref->radius > 0))
        ref->radius = 1;
    ref->offset = PRT_REFERENCE_OFFSET * ref->radius;

    RTCGeometry geom = rtcNewGeometry(ref->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    if (!geom)
        return prt_fail(err, "scene: %s", ref->embree_error);
    float *pos = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                         3 * sizeof(float), nv ? nv : 1);
    uint32_t *idx = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                            3 * sizeof(uint32_t), nt ? nt : 1);
    ref->nrm = scene->normals ? malloc((size_t)nv * 3 * sizeof(float) + 1) : NULL;
    ref->uv = scene->uvs ? malloc((size_t)nv * 2 * sizeof(float) + 1) : NULL;
    ref->col = scene->colors ? malloc((size_t)nv * 4 * sizeof(float) + 1) : NULL;
    ref->tri_ng = malloc((size_t)nt * 3 * sizeof(double) + 1);
    ref->tri_mat = malloc((size_t)nt * sizeof(uint32_t) + 1);
    if (!pos || !idx || (scene->normals && !ref->nrm) || (scene->uvs && !ref->uv) ||
        (scene->colors && !ref->col) || !ref->tri_ng || !ref->tri_mat) {
        rtcReleaseGeometry(geom);
        return prt_fail(err, "scene: out of memory for %u triangles", nt);
    }
    for (uint32_t v = 0; v < nv; v++) {
        double p[3], q[3];
        for (int i = 0; i < 3; i++)
            p[i] = scene->positions[3 * (size_t)v + i] - ref->centre[i];
        prt_rot_apply(rot, p, q);
        for (int i = 0; i < 3; i++)
            pos[3 * (size_t)v + i] = (float)q[i];
        if (ref->nrm) {
            for (int i = 0; i < 3; i++)
                p[i] = scene->normals[3 * (size_t)v + i];
            prt_rot_apply(rot, p, q);
            for (int i = 0; i < 3; i++)
                ref->nrm[3 * (size_t)v + i] = (float)q[i];
        }
    }
    if (ref->uv)
        memcpy(ref->uv, scene->uvs, (size_t)nv * 2 * sizeof(float));
    if (ref->col)
        memcpy(ref->col, scene->colors, (size_t)nv * 4 * sizeof(float));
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
        ref->tri_mat[t] = m;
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
            ref->tri_ng[3 * (size_t)t + i] = l > 0 ? n[i] / l : 0;
    }
    ref->pos = nt ? pos : NULL; /* the buffers live as long as the attached geometry */
    ref->idx = nt ? idx : NULL;
    if (nt) {
        rtcCommitGeometry(geom);
        rtcAttachGeometry(ref->rtc_scene, geom);
    }
    rtcReleaseGeometry(geom);
    return true;
}

bool prt_reference_create(prt_reference **out, const prt_scene *scene, const prt_image *env,
                          const prt_reference_params *params, prt_error *err)
{
    *out = NULL;
    prt_reference_params p = params ? *params : (prt_reference_params){0};
    if (p.policy < PRT_POLICY_UNSHADOWED || p.policy > PRT_POLICY_INTERREFLECTED)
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
    ref->policy = p.policy;
    ref->bounces = p.policy == PRT_POLICY_INTERREFLECTED ? p.bounces : 0;
    ref->sampling = p.sampling;
    ref->indirect_texture_average = p.indirect_texture_average;
    ref->order = p.env_order;
    if (p.rotate_env)
        memcpy(ref->env_rot, p.rotate_env, sizeof ref->env_rot);
    else
        prt_rot_identity(ref->env_rot);
    prt_rot_transpose(ref->env_rot, ref->env_rot_inv);
    double obj_rot[9];
    if (p.rotate_object)
        memcpy(obj_rot, p.rotate_object, sizeof obj_rot);
    else
        prt_rot_identity(obj_rot);

    char config[64];
    if (!prt_embree_config(config, sizeof config, p.build_threads, err)) {
        prt_reference_destroy(&ref);
        return false;
    }
    ref->device = rtcNewDevice(config);
    if (!ref->device) {
        prt_fail(err, "reference: cannot create the Embree device (error %d)",
                 (int)rtcGetDeviceError(NULL));
        prt_reference_destroy(&ref);
        return false;
    }
    rtcSetDeviceErrorFunction(ref->device, embree_error, ref);
    ref->rtc_scene = rtcNewScene(ref->device);
    if (!ref->rtc_scene) {
        prt_fail(err, "reference: %s", ref->embree_error);
        prt_reference_destroy(&ref);
        return false;
    }
    rtcSetSceneFlags(ref->rtc_scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
    rtcSetSceneBuildQuality(ref->rtc_scene, RTC_BUILD_QUALITY_HIGH);

    bool ok = build_geometry(ref, scene, obj_rot, err);
    if (ok && scene->material_count) {
        ref->materials = malloc(scene->material_count * sizeof *ref->materials);
        ok = ref->materials != NULL;
        if (!ok)
            prt_fail(err, "scene: out of memory for materials");
        else {
            memcpy(ref->materials, scene->materials, scene->material_count * sizeof *ref->materials);
            ref->material_count = scene->material_count;
        }
        for (uint32_t m = 0; ok && m < ref->material_count; m++) {
            const prt_material *mat = &ref->materials[m];
            bool finite = isfinite(mat->rho_d[0]) && isfinite(mat->rho_d[1]) &&
                          isfinite(mat->rho_d[2]) && isfinite(mat->k_s[0]) &&
                          isfinite(mat->k_s[1]) && isfinite(mat->k_s[2]) && !isnan(mat->phong_s);
            if (!finite || mat->phong_s < 0)
                ok = prt_fail(err, "scene: material %u ('%s') has invalid shading factors", m,
                              mat->name);
        }
    }
    if (ok)
        ok = copy_textures(ref, scene, err);
    if (ok)
        ok = prt_env_dist_build(&ref->env, env, err);
    if (ok && ref->order > 0) {
        project_env(env, ref->order, ref->sh);
        prt_ref_phong_factors(ref->order, 1.0, ref->cosine_factors); /* P_1 = cos / pi */
        ok = build_sh_table(ref, err);
        ref->kernel = malloc((size_t)(ref->material_count ? ref->material_count : 1) * ref->order *
                             sizeof(double));
        if (!ref->kernel)
            ok = prt_fail(err, "reference: out of memory");
        for (uint32_t m = 0; ok && m < ref->material_count; m++)
            prt_ref_phong_factors(ref->order, ref->materials[m].phong_s,
                                  ref->kernel + (size_t)m * ref->order);
    }
    if (ok && ref->order == 0 && ref->sampling == PRT_REFERENCE_SAMPLE_MIS && ref->env.total > 0 &&
        p.control_variate_order > 0)
        ok = setup_control_variate(ref, env, p.control_variate_order, err);
    if (ok) {
        rtcCommitScene(ref->rtc_scene);
        if (ref->embree_failed)
            ok = prt_fail(err, "reference: %s", ref->embree_error);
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
    return ref->radius;
}

void prt_reference_env_radiance(const prt_reference *ref, const double w[3], double out[3])
{
    prt_ref_env(ref, w, true, out);
}

/* ---- Render loop ------------------------------------------------------- */

/* Rejects hits on back faces of single-sided materials (camera rays only). */
static void camera_filter(const struct RTCFilterFunctionNArguments *args)
{
    const prt_ref_camera_context *cc = (const prt_ref_camera_context *)args->context;
    const prt_reference *ref = cc->ref;
    unsigned n = args->N;
    for (unsigned i = 0; i < n; i++) {
        if (args->valid[i] != -1)
            continue;
        const float *ray = (const float *)args->ray;
        const unsigned *hit = (const unsigned *)args->hit;
        unsigned prim = hit[5 * n + i];
        const double *ng = ref->tri_ng + 3 * (size_t)prim;
        double d = ray[4 * n + i] * ng[0] + ray[5 * n + i] * ng[1] + ray[6 * n + i] * ng[2];
        if (d > 0 && !ref->materials[ref->tri_mat[prim]].double_sided)
            args->valid[i] = 0;
    }
}

typedef struct render_job {
    const prt_reference *ref;
    const prt_camera *cam;
    const prt_reference_render_params *rp;
    double *accum;           /* width * height * 4 */
    int sample_begin, sample_end;
    _Atomic int next_row;
    _Atomic long samples_done;
    long samples_total;
    pthread_mutex_t progress_lock;
} render_job;

static void render_pixel(const render_job *job, int x, int y, double acc[4])
{
    const prt_reference *ref = job->ref;
    const prt_camera *cam = job->cam;
    int bounces = ref->policy == PRT_POLICY_INTERREFLECTED ? ref->bounces : 0;
    uint64_t pixel = (uint64_t)y * (uint64_t)cam->width + (uint64_t)x;
    double org_d[3];
    for (int i = 0; i < 3; i++)
        org_d[i] = cam->pos[i] - ref->centre[i];
    for (int k = job->sample_begin; k < job->sample_end; k++) {
        prt_ref_rng rng = prt_ref_rng_seed(job->rp->seed, pixel, (uint64_t)k);
        double jx = 0.5, jy = 0.5;
        if (!job->rp->pixel_centers) {
            jx = prt_ref_rand(&rng);
            jy = prt_ref_rand(&rng);
        }
        double dir[3];
        prt_camera_ray(cam, x + jx, y + jy, dir);
        prt_ref_camera_context cc;
        rtcInitIntersectContext(&cc.ctx);
        cc.ctx.filter = camera_filter;
        cc.ref = ref;
        struct RTCRayHit rh = {0};
        rh.ray.org_x = (float)org_d[0];
        rh.ray.org_y = (float)org_d[1];
        rh.ray.org_z = (float)org_d[2];
        rh.ray.dir_x = (float)dir[0];
        rh.ray.dir_y = (float)dir[1];
        rh.ray.dir_z = (float)dir[2];
        rh.ray.tnear = 0;
        rh.ray.tfar = INFINITY;
        rh.ray.mask = 0xFFFFFFFFu;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(ref->rtc_scene, &cc.ctx, &rh);
        double l[3];
        prt_ref_surface s;
        double wo[3] = {-dir[0], -dir[1], -dir[2]};
        if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID &&
            prt_ref_surface_at(ref, rh.hit.primID, rh.hit.u, rh.hit.v, wo, true, &s)) {
            prt_ref_shade(ref, &s, wo, bounces, &rng, l);
            acc[3] += 1;
        } else {
            prt_ref_env(ref, dir, false, l); /* the background is the map itself */
        }
        for (int c = 0; c < 3; c++)
            acc[c] += l[c];
    }
}

static void *render_worker(void *arg)
{
    render_job *job = arg;
    const prt_camera *cam = job->cam;
    int n = job->sample_end - job->sample_begin;
    for (;;) {
        int y = atomic_fetch_add(&job->next_row, 1);
        if (y >= cam->height)
            break;
        for (int x = 0; x < cam->width; x++)
            render_pixel(job, x, y, job->accum + ((size_t)y * cam->width + x) * 4);
        long done = atomic_fetch_add(&job->samples_done, (long)n * cam->width) + (long)n * cam->width;
        if (job->rp->on_progress) {
            pthread_mutex_lock(&job->progress_lock);
            job->rp->on_progress(job->rp->user, (double)done / (double)job->samples_total);
            pthread_mutex_unlock(&job->progress_lock);
        }
    }
    return NULL;
}

static int default_threads(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (int)(n < 256 ? n : 256) : 1;
}

bool prt_reference_render(const prt_reference *ref, const prt_camera *cam,
                          const prt_reference_render_params *params, prt_image *out,
                          prt_error *err)
{
    *out = (prt_image){0};
    prt_reference_render_params rp = params ? *params : (prt_reference_render_params){0};
    if (rp.spp <= 0)
        rp.spp = 64;
    if (rp.pass_spp <= 0)
        rp.pass_spp = rp.spp / 8 > 0 ? rp.spp / 8 : 1;
    int threads = rp.threads > 0 ? rp.threads : default_threads();
    if (cam->width < 1 || cam->height < 1 || cam->width > 65536 || cam->height > 65536)
        return prt_fail(err, "reference: image size %dx%d out of range", cam->width, cam->height);
    size_t npix = (size_t)cam->width * (size_t)cam->height;
    double *accum = calloc(npix * 4, sizeof(double));
    if (!accum)
        return prt_fail(err, "reference: out of memory for a %dx%d image", cam->width, cam->height);
    if (!prt_image_create(out, cam->width, cam->height, 4, err)) {
        free(accum);
        return false;
    }
    pthread_t *tids = malloc((size_t)threads * sizeof *tids);
    if (!tids) {
        free(accum);
        prt_image_free(out);
        return prt_fail(err, "reference: out of memory");
    }
    render_job job = {.ref = ref, .cam = cam, .rp = &rp, .accum = accum,
                      .samples_total = (long)npix * rp.spp};
    pthread_mutex_init(&job.progress_lock, NULL);
    for (int begin = 0; begin < rp.spp;) {
        int end = begin + rp.pass_spp < rp.spp ? begin + rp.pass_spp : rp.spp;
        job.sample_begin = begin;
        job.sample_end = end;
        atomic_store(&job.next_row, 0);
        int started = 0;
        for (; started < threads - 1; started++)
            if (pthread_create(&tids[started], NULL, render_worker, &job) != 0)
                break;
        render_worker(&job); /* the calling thread works too */
        for (int t = 0; t < started; t++)
            pthread_join(tids[t], NULL);
        begin = end;
        double inv = 1.0 / end;
        for (size_t k = 0; k < npix * 4; k++)
            out->pixels[k] = (float)(accum[k] * inv);
        if (rp.on_pass && !rp.on_pass(rp.user, out, end))
            break;
    }
    pthread_mutex_destroy(&job.progress_lock);
    free(tids);
    free(accum);
    return true;
}
