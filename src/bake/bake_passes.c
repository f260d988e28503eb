/* The pass runner: every pass (probe, move, trace, bounce, error estimate,
 * bare-loop baseline) is a number of work items run by prt_parallel_for on
 * c->threads threads, each with its own buffers (prt_bake_thread, indexed
 * by the thread); with a progress callback the calling thread meanwhile
 * reports progress. Which thread runs an item never changes its result
 * (bake.c, "Determinism"). */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "bake/bake_internal.h"
#include "core/parallel.h"
#include "core/timer.h"

/* ---- Thread buffers ------------------------------------------------------ */

void prt_bake_thread_free(prt_bake_thread *t)
{
    free(t->y);
    free(t->y2);
    free(t->acc_u);
    free(t->acc_s);
    free(t->acc_i);
    free(t->eq);
    free(t->gm_u);
    free(t->gm_s);
    free(t->gm_i);
    free(t->tmp_recs);
    free(t->tmp_mask);
    free(t->ph);
    free(t->ps);
    free(t->vd);
    free(t->vg);
    memset(t, 0, sizeof *t);
}

bool prt_bake_thread_init(prt_bake_ctx *c, prt_bake_thread *t)
{
    memset(t, 0, sizeof *t);
    size_t n2p = (size_t)c->n2p, n2 = (size_t)c->n2;
    const size_t batch = PRT_BAKE_BATCH;
    t->y = prt_bake_aligned_zalloc(sizeof(float) * batch * n2p);
    /* pass 0's unblocked rays carried over to the next batch: with the
     * unshadowed sums their SH rows too (bake_trace.c, open_rays) */
    t->y2 = prt_bake_aligned_zalloc(sizeof(float) * (c->want_u && c->trace ? 2 : 1) * batch * n2p);
    t->acc_u = prt_bake_aligned_zalloc(sizeof(float) * n2p);
    t->acc_s = prt_bake_aligned_zalloc(sizeof(float) * n2p);
    t->acc_i = prt_bake_aligned_zalloc(sizeof(float) * 3 * n2p);
    t->eq = prt_bake_aligned_zalloc(sizeof(float) * batch * 3 * n2p);
    bool glossy = c->G > 0;
    t->gm_u = glossy ? prt_bake_aligned_zalloc(sizeof(float) * n2 * n2p) : NULL;
    t->gm_s = glossy ? prt_bake_aligned_zalloc(sizeof(float) * n2 * n2p) : NULL;
    t->gm_i = glossy ? prt_bake_aligned_zalloc(sizeof(float) * 3 * n2 * n2p) : NULL;
    t->tmp_mask = malloc(sizeof(uint64_t) * PRT_BAKE_CHUNK * (size_t)c->hits.mask_words);
    t->ph = malloc(sizeof(prt_bake_hit) * (size_t)c->S);
    t->ps = malloc(sizeof(uint32_t) * (size_t)c->S);
    t->vd = calloc(2 * 5 * n2, sizeof(double));
    t->vg = glossy ? calloc(2 * 5 * n2 * n2, sizeof(double)) : NULL;
    if (!t->y || !t->y2 || !t->acc_u || !t->acc_s || !t->acc_i || !t->eq || !t->tmp_mask || !t->ph || !t->ps ||
        !t->vd || (glossy && (!t->gm_u || !t->gm_s || !t->gm_i || !t->vg))) {
        prt_bake_thread_free(t);
        return false;
    }
    return true;
}

/* ---- Passes and progress ------------------------------------------------- */

typedef struct pass_job {
    prt_bake_ctx *c;
    double base_units, unit_weight;
} pass_job;

static void run_chunk(void *user, int thread, size_t item)
{
    prt_bake_ctx *c = ((pass_job *)user)->c;
    prt_bake_thread *ts = &c->ts[thread];
    uint32_t chunk = (uint32_t)item;
    switch (c->pass.kind) {
    case PRT_BAKE_PASS_PROBE: prt_bake_probe_chunk(c, ts, chunk); break;
    case PRT_BAKE_PASS_MOVE: prt_bake_move_chunk(c, ts, chunk); break;
    case PRT_BAKE_PASS_TRACE: prt_bake_trace_chunk(c, ts, chunk); break;
    case PRT_BAKE_PASS_BOUNCE: prt_bake_bounce_chunk(c, ts, chunk); break;
    case PRT_BAKE_PASS_VARIANCE: prt_bake_variance_chunk(c, ts, chunk); break;
    default: prt_bake_bare_chunk(c, ts, chunk); break;
    }
}

static void report_progress(void *user, size_t items_done)
{
    const pass_job *job = user;
    const prt_bake_ctx *c = job->c;
    const prt_bake_params *p = c->params;
    prt_bake_progress pr;
    double done = job->base_units + job->unit_weight * (double)items_done;
    pr.fraction = c->progress.units_total > 0 ? fmin(done / c->progress.units_total, 1.0) : 1.0;
    pr.rays = atomic_load(&c->rays);
    pr.seconds = prt_now_seconds() - c->progress.t0;
    pr.stage = c->progress.stage;
    p->progress(p->progress_user, &pr);
}

/* Runs `items` work items of pass kind `pass` on c->threads threads; with
 * params->progress the calling thread reports progress (and once at the
 * end). unit_weight: progress units per item. */
void prt_bake_run_pass(prt_bake_ctx *c, int pass, uint32_t items, double *base_units, double unit_weight)
{
    c->pass.kind = pass;
    pass_job job = {.c = c, .base_units = *base_units, .unit_weight = unit_weight};
    bool progress = c->params && c->params->progress;
    double cpu[PRT_PARALLEL_MAX_THREADS];
    prt_parallel_for(c->threads, items, run_chunk, &job, progress ? report_progress : NULL, cpu);
    for (int i = 0; i < c->threads; i++)
        c->ts[i].cpu_seconds = cpu[i];
    *base_units += unit_weight * items;
}
