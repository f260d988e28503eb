/* prt view's frame timings for the panel's graph: GPU timestamps around
 * the relight, the raster pass and the display pass (with the panel), one
 * query range per frame slot so that a slot's results are read right after
 * its fence without racing the frame in flight, plus the wall time from
 * frame to frame. The history holds the last PRT_TIMING_HISTORY frames.
 *
 * Per frame: prt_timing_mark(cmd, slot, PRT_TIMING_START) first (it resets
 * the slot's queries), then the other marks after each part; after waiting
 * the slot's fence the next time round, prt_timing_collect(slot). */
#ifndef PRT_VIEW_TIMING_H
#define PRT_VIEW_TIMING_H

#include <stdbool.h>

#include "core/error.h"
#include "gpu/gpu.h"

#define PRT_TIMING_HISTORY 240
#define PRT_TIMING_MAX_SLOTS 4

typedef enum prt_timing_mark_id {
    PRT_TIMING_START = 0,
    PRT_TIMING_RELIT,      /* after the relight (compute) */
    PRT_TIMING_RASTERED,   /* after the raster pass */
    PRT_TIMING_DISPLAYED,  /* after the display pass and the panel */
    PRT_TIMING_MARKS,
} prt_timing_mark_id;

/* The graph's series, bottom to top. */
typedef enum prt_timing_series {
    PRT_TIMING_RELIGHT = 0,
    PRT_TIMING_RASTER,
    PRT_TIMING_DISPLAY,
    PRT_TIMING_OTHER,      /* the rest of the wall time: CPU, waiting, present */
    PRT_TIMING_SERIES,
} prt_timing_series;

typedef struct prt_timing {
    prt_gpu *gpu;
    VkQueryPool pool;      /* NULL: the queue has no timestamps (wall time only) */
    double period_ms;
    int slots;
    bool pending[PRT_TIMING_MAX_SLOTS];     /* queries written, not yet read */
    double wall_ms[PRT_TIMING_MAX_SLOTS];   /* of the slot's pending frame */
    float history[PRT_TIMING_SERIES][PRT_TIMING_HISTORY]; /* ring, ms */
    int count, next;
    double mean[PRT_TIMING_SERIES];         /* over the last frames in the ring */
} prt_timing;

bool prt_timing_create(prt_timing *t, prt_gpu *gpu, int slots, prt_error *err);
void prt_timing_destroy(prt_timing *t); /* NULL-safe; device idle */
void prt_timing_mark(prt_timing *t, VkCommandBuffer cmd, int slot, prt_timing_mark_id mark);
/* The wall time of the frame just submitted in slot (ms). */
void prt_timing_submitted(prt_timing *t, int slot, double wall_ms);
/* Reads slot's last frame into the history (its fence has signalled). */
bool prt_timing_collect(prt_timing *t, int slot, prt_error *err);
/* The history oldest first, out[s * PRT_TIMING_HISTORY + i], zeros before
 * the first frame. */
void prt_timing_series_copy(const prt_timing *t, float *out);

#endif
