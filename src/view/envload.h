/* prt view's environment maps, loaded and projected to SH in the background.
 *
 * One pthread worker loads each map in turn (prt_envmap_load) and projects
 * it at the .prt's order (prt_sh_project_latlong) and shrinks a copy for
 * the panel's previews (prt_lightview_shrink); the first map is done
 * synchronously before the worker starts, so that the first frame is lit.
 * A slot, once ready, is never written again: the frame loop reads its image
 * and coefficients without the lock after seeing `ready` under it. All maps
 * stay in memory (W x H x 3 floats each) so that switching back is instant. */
#ifndef PRT_VIEW_ENVLOAD_H
#define PRT_VIEW_ENVLOAD_H

#include <pthread.h>
#include <stdbool.h>

#include "core/error.h"
#include "image/image.h"
#include "prt_gpu_shared.h"

typedef enum prt_env_status {
    PRT_ENV_PENDING = 0,
    PRT_ENV_READY,
    PRT_ENV_FAILED,
} prt_env_status;

typedef struct prt_env_slot {
    const char *path;                    /* not owned */
    const char *name;                    /* file name part of path */
    prt_env_status status;
    prt_image image;
    prt_image small;                     /* preview-size copy for the panel (lightview.h) */
    double coeffs[3 * PRT_GPU_MAX_COEFFS]; /* world frame, [3 i + c] */
    double seconds;                      /* load + projection time */
    prt_error err;
    bool reported;                       /* failure printed once (frame loop) */
} prt_env_slot;

typedef struct prt_env_loader {
    prt_env_slot *slots;
    int count, order;
    pthread_t thread;
    bool started, stop;
    pthread_mutex_t lock;
    pthread_cond_t changed;
} prt_env_loader;

/* Loads paths[0] now (fails if it cannot be read) and starts the worker on
 * the rest. paths must outlive the loader. */
bool prt_env_loader_start(prt_env_loader *l, const char *const *paths, int count, int order, prt_error *err);
prt_env_status prt_env_loader_status(prt_env_loader *l, int index);
/* Blocks until slot index is no longer pending (scripted runs). */
prt_env_status prt_env_loader_wait(prt_env_loader *l, int index);
/* Asks the worker to stop after the map it is on, joins it, frees all. */
void prt_env_loader_stop(prt_env_loader *l);

#endif
