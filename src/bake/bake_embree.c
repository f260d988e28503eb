/* The Embree scene of the bake: one device with one error callback, one
 * triangle geometry holding the whole model, re-centred on its bounding box
 * (so a model far from the origin keeps its float precision). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bake/bake_internal.h"
#include "core/cpu.h"

static void device_error(void *user, enum RTCError code, const char *message)
{
    prt_bake_device *d = user;
    if (!d->failed) {
        snprintf(d->error, sizeof d->error, "Embree error %d: %s", (int)code,
                 message ? message : "(no message)");
        d->failed = 1;
    }
}

/* The widest packet the device runs natively (rtcOccluded16 on AVX-512,
 * 8 on AVX2; measured 1.8x and 1.4x the one-ray loop's rays per CPU second
 * on the bunny, README "Performance"); PRT_BAKE_PACKET = 1, 4, 8 or 16
 * overrides it (tests compare packets with the one-ray loop). */
static int prt_bake_packet_width(RTCDevice device)
{
    const char *want = getenv("PRT_BAKE_PACKET");
    if (want && want[0]) {
        int w = atoi(want);
        return w == 1 || w == 4 || w == 8 || w == 16 ? w : -1;
    }
    if (rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED))
        return 16;
    if (rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY8_SUPPORTED))
        return 8;
    if (rtcGetDeviceProperty(device, RTC_DEVICE_PROPERTY_NATIVE_RAY4_SUPPORTED))
        return 4;
    return 1;
}

bool prt_bake_device_create(prt_bake_device *d, const prt_scene *scene, int threads, prt_error *err)
{
    memset(d, 0, sizeof *d);
    if (scene->vertex_count == 0 || scene->triangle_count == 0)
        return prt_fail(err, "bake: the scene has no triangles");
    char config[64];
    if (!prt_embree_config(config, sizeof config, threads, err))
        return false;
    d->device = rtcNewDevice(config);
    if (!d->device)
        return prt_fail(err, "bake: cannot create the Embree device (error %d)", (int)rtcGetDeviceError(NULL));
    rtcSetDeviceErrorFunction(d->device, device_error, d);

    /* Bounds from the positions themselves (the scene's may be stale). */
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t v = 0; v < scene->vertex_count; v++)
        for (int k = 0; k < 3; k++) {
            float p = scene->positions[3 * v + k];
            if (!isfinite(p)) {
                prt_bake_device_destroy(d);
                return prt_fail(err, "bake: vertex %u has a non-finite position", v);
            }
            lo[k] = fminf(lo[k], p);
            hi[k] = fmaxf(hi[k], p);
        }
    d->extent = 0;
    for (int k = 0; k < 3; k++) {
        d->center[k] = 0.5f * lo[k] + 0.5f * hi[k];
        d->extent = fmaxf(d->extent, hi[k] - lo[k]);
    }
    if (!(d->extent > 0)) {
        prt_bake_device_destroy(d);
        return prt_fail(err, "bake: the scene has zero extent");
    }

    RTCGeometry geom = rtcNewGeometry(d->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    if (!geom) {
        prt_bake_device_destroy(d);
        return prt_fail(err, "bake: %s", d->error);
    }
    /* Embree reads 16 bytes at the last vertex: one float of padding. */
    float *pos = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                         3 * sizeof(float), (size_t)scene->vertex_count + 1);
    uint32_t *idx = rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                            3 * sizeof(uint32_t), scene->triangle_count);
    d->positions = malloc(sizeof(float) * 3 * ((size_t)scene->vertex_count + 1));
    if (!pos || !idx || !d->positions) {
        rtcReleaseGeometry(geom);
        prt_bake_device_destroy(d);
        return prt_fail(err, "bake: out of memory for the Embree scene");
    }
    /* p - c is exact for p and c within a factor of two (Sterbenz), which is
     * the case whenever the model is small against its distance. */
    for (uint32_t v = 0; v < scene->vertex_count; v++)
        for (int k = 0; k < 3; k++)
            d->positions[3 * v + k] = scene->positions[3 * v + k] - d->center[k];
    for (int k = 0; k < 3; k++)
        d->positions[3 * (size_t)scene->vertex_count + k] = 0;
    memcpy(pos, d->positions, sizeof(float) * 3 * ((size_t)scene->vertex_count + 1));
    for (uint32_t t = 0; t < 3 * scene->triangle_count; t++) {
        if (scene->indices[t] >= scene->vertex_count) {
            rtcReleaseGeometry(geom);
            prt_bake_device_destroy(d);
            return prt_fail(err, "bake: triangle %u has vertex index %u out of range", t / 3,
                            scene->indices[t]);
        }
        idx[t] = scene->indices[t];
    }
    rtcCommitGeometry(geom);
    d->scene = rtcNewScene(d->device);
    /* Robust: no shortcuts that could let rays slip through shared edges. */
    rtcSetSceneFlags(d->scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(d->scene, RTC_BUILD_QUALITY_HIGH);
    rtcAttachGeometry(d->scene, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(d->scene);
    d->packet = prt_bake_packet_width(d->device);
    if (d->packet < 0) {
        prt_fail(err, "PRT_BAKE_PACKET=%s: not 1, 4, 8 or 16", getenv("PRT_BAKE_PACKET"));
        prt_bake_device_destroy(d);
        return false;
    }
    if (d->failed) {
        prt_fail(err, "bake: %s", d->error);
        prt_bake_device_destroy(d);
        return false;
    }
    return true;
}

void prt_bake_device_destroy(prt_bake_device *d)
{
    if (d->scene)
        rtcReleaseScene(d->scene);
    if (d->device)
        rtcReleaseDevice(d->device);
    free(d->positions);
    memset(d, 0, sizeof *d);
}
