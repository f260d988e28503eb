/* Background loading and SH projection of environment maps (envload.h). */
#include "view/envload.h"

#include <stdlib.h>
#include <string.h>

#include "core/timer.h"
#include "image/envmap.h"
#include "sh/sh.h"
#include "view/lightview.h"

static void load_slot(prt_env_slot *s, int order, prt_image *img, prt_image *small, prt_error *err, bool *ok,
                      double *coeffs)
{
    double t0 = prt_now_seconds();
    *ok = prt_envmap_load(s->path, img, err);
    if (*ok)
        prt_sh_project_latlong(img, order, coeffs);
    if (*ok && !(*ok = prt_lightview_shrink(img, small, err)))
        prt_image_free(img);
    s->seconds = prt_now_seconds() - t0;
}

static void *worker(void *arg)
{
    prt_env_loader *l = arg;
    for (int i = 1; i < l->count; i++) {
        pthread_mutex_lock(&l->lock);
        bool stop = l->stop;
        pthread_mutex_unlock(&l->lock);
        if (stop)
            break;
        /* Work on locals; publish under the lock. */
        prt_image img = {0}, small = {0};
        prt_error err = {0};
        double coeffs[3 * PRT_GPU_MAX_COEFFS] = {0};
        bool ok;
        load_slot(&l->slots[i], l->order, &img, &small, &err, &ok, coeffs);
        pthread_mutex_lock(&l->lock);
        prt_env_slot *s = &l->slots[i];
        s->image = img;
        s->small = small;
        s->err = err;
        memcpy(s->coeffs, coeffs, sizeof coeffs);
        s->status = ok ? PRT_ENV_READY : PRT_ENV_FAILED;
        pthread_cond_broadcast(&l->changed);
        pthread_mutex_unlock(&l->lock);
    }
    return NULL;
}

bool prt_env_loader_start(prt_env_loader *l, const char *const *paths, int count, int order, prt_error *err)
{
    memset(l, 0, sizeof *l);
    if (count < 1)
        return prt_fail(err, "no environment map given");
    l->slots = calloc((size_t)count, sizeof *l->slots);
    if (!l->slots)
        return prt_fail(err, "out of memory");
    l->count = count;
    l->order = order;
    for (int i = 0; i < count; i++) {
        l->slots[i].path = paths[i];
        const char *slash = strrchr(paths[i], '/');
        l->slots[i].name = slash ? slash + 1 : paths[i];
    }
    bool ok;
    load_slot(&l->slots[0], order, &l->slots[0].image, &l->slots[0].small, err, &ok, l->slots[0].coeffs);
    if (!ok) {
        free(l->slots);
        memset(l, 0, sizeof *l);
        return false;
    }
    l->slots[0].status = PRT_ENV_READY;
    pthread_mutex_init(&l->lock, NULL);
    pthread_cond_init(&l->changed, NULL);
    if (count > 1) {
        if (pthread_create(&l->thread, NULL, worker, l) != 0) {
            prt_env_loader_stop(l);
            return prt_fail(err, "cannot start the environment loading thread");
        }
        l->started = true;
    }
    return true;
}

prt_env_status prt_env_loader_status(prt_env_loader *l, int index)
{
    pthread_mutex_lock(&l->lock);
    prt_env_status s = l->slots[index].status;
    pthread_mutex_unlock(&l->lock);
    return s;
}

prt_env_status prt_env_loader_wait(prt_env_loader *l, int index)
{
    pthread_mutex_lock(&l->lock);
    while (l->slots[index].status == PRT_ENV_PENDING)
        pthread_cond_wait(&l->changed, &l->lock);
    prt_env_status s = l->slots[index].status;
    pthread_mutex_unlock(&l->lock);
    return s;
}

void prt_env_loader_stop(prt_env_loader *l)
{
    if (!l || !l->slots)
        return;
    if (l->started) {
        pthread_mutex_lock(&l->lock);
        l->stop = true;
        pthread_mutex_unlock(&l->lock);
        pthread_join(l->thread, NULL);
    }
    pthread_cond_destroy(&l->changed);
    pthread_mutex_destroy(&l->lock);
    for (int i = 0; i < l->count; i++) {
        prt_image_free(&l->slots[i].image);
        prt_image_free(&l->slots[i].small);
    }
    free(l->slots);
    memset(l, 0, sizeof *l);
}
