/* The pass runner: every pass (probe, move, trace, bounce, error estimate,
 * bare-loop baseline) is a number of work items that c->threads worker
 * threads take in turn from one atomic counter, each with its own buffers
 * (prt_bake_thread); the calling thread meanwhile reports progress. Which
 * thread runs an item never changes its result (bake.c, "Determinism"). */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "bake/bake_internal.h"
#include "core/timer.h"

/* ---- Thread buffers ------------------------------------------------------ */

void prt_bake_thread_free(prt_bake_thread *t)
{
    free(t->y);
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
    t->y = prt_bake_aligned_zalloc(sizeof(float) * n2p);
    t->acc_u = prt_bake_aligned_zalloc(sizeof(float) * n2p);
    t->acc_s = prt_bake_aligned_zalloc(sizeof(float) * n2p);
    t->acc_i = prt_bake_aligned_zalloc(sizeof(float) * 3 * n2p);
    t->eq = prt_bake_aligned_zalloc(sizeof(float) * 3 * n2p);
    bool glossy = c->G > 0;
    t->gm_u = glossy ? prt_bake_aligned_zalloc(sizeof(float) * n2 * n2p) : NULL;
    t->gm_s = glossy ? prt_bake_aligned_zalloc(sizeof(float) * n2 * n2p) : NULL;
    t->gm_i = glossy ? prt_bake_aligned_zalloc(sizeof(float) * 3 * n2 * n2p) : NULL;
    t->tmp_mask = malloc(sizeof(uint64_t) * PRT_BAKE_CHUNK * (size_t)c->hits.mask_words);
    t->ph = malloc(sizeof(prt_bake_hit) * (size_t)c->S);
    t->ps = malloc(sizeof(uint32_t) * (size_t)c->S);
    t->vd = calloc(2 * 5 * n2, sizeof(double));
    t->vg = glossy ? calloc(2 * 5 * n2 * n2, sizeof(double)) : NULL;
    if (!t->y || !t->acc_u || !t->acc_s || !t->acc_i || !t->eq || !t->tmp_mask || !t->ph || !t->ps ||
        !t->vd || (glossy && (!t->gm_u || !t->gm_s || !t->gm_i || !t->vg))) {
        prt_bake_thread_free(t);
        return false;
    }
    return true;
}

/* ---- Workers and progress ------------------------------------------------ */

typedef struct worker_arg {
    prt_bake_ctx *c;
    prt_bake_thread *ts;
} worker_arg;

static double thread_cpu_seconds(void)
{
    struct timespec t;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t) != 0)
        return 0;
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static void *worker(void *arg)
{
    worker_arg *a = arg;
    prt_bake_ctx *c = a->c;
    double cpu0 = thread_cpu_seconds();
    for (;;) {
        uint32_t chunk = atomic_fetch_add(&c->pass.next_chunk, 1);
        if (chunk >= c->pass.items)
            break;
        switch (c->pass.kind) {
        case PRT_BAKE_PASS_PROBE: prt_bake_probe_chunk(c, a->ts, chunk); break;
        case PRT_BAKE_PASS_MOVE: prt_bake_move_chunk(c, a->ts, chunk); break;
        case PRT_BAKE_PASS_TRACE: prt_bake_trace_chunk(c, a->ts, chunk); break;
        case PRT_BAKE_PASS_BOUNCE: prt_bake_bounce_chunk(c, a->ts, chunk); break;
        case PRT_BAKE_PASS_VARIANCE: prt_bake_variance_chunk(c, a->ts, chunk); break;
        default: prt_bake_bare_chunk(c, a->ts, chunk); break;
        }
        atomic_fetch_add_explicit(&c->pass.units, 1, memory_order_relaxed);
    }
    a->ts->cpu_seconds = thread_cpu_seconds() - cpu0;
    atomic_fetch_add(&c->pass.workers_done, 1);
    return NULL;
}

static void report_progress(prt_bake_ctx *c, double base_units, double unit_weight)
{
    const prt_bake_params *p = c->params;
    if (!p || !p->progress)
        return;
    prt_bake_progress pr;
    double done = base_units + unit_weight * (double)atomic_load(&c->pass.units);
    pr.fraction = c->progress.units_total > 0 ? fmin(done / c->progress.units_total, 1.0) : 1.0;
    pr.rays = atomic_load(&c->rays);
    pr.seconds = prt_now_seconds() - c->progress.t0;
    pr.stage = c->progress.stage;
    p->progress(p->progress_user, &pr);
}

/* Runs `items` work items of the current pass on c->threads threads; the
 * calling thread reports progress. unit_weight: progress units per item. */
void prt_bake_run_pass(prt_bake_ctx *c, int pass, uint32_t items, double *base_units, double unit_weight)
{
    c->pass.kind = pass;
    c->pass.items = items;
    atomic_store(&c->pass.next_chunk, 0);
    atomic_store(&c->pass.units, 0);
    atomic_store(&c->pass.workers_done, 0);
    pthread_t tid[256];
    worker_arg args[256];
    int started = 0;
    for (int i = 0; i < c->threads; i++) {
        args[i].c = c;
        args[i].ts = &c->ts[i];
        if (pthread_create(&tid[i], NULL, worker, &args[i]) != 0)
            break;
        started++;
    }
    if (started == 0) {
        worker(&args[0]); /* no threads to be had: do it here */
    } else if (c->params && c->params->progress) {
        while (atomic_load(&c->pass.workers_done) < started) {
            struct timespec ts = {0, 200 * 1000 * 1000};
            report_progress(c, *base_units, unit_weight);
            for (int k = 0; k < 20 && atomic_load(&c->pass.workers_done) < started; k++) {
                struct timespec q = {0, ts.tv_nsec / 20};
                nanosleep(&q, NULL);
            }
        }
    }
    for (int i = 0; i < started; i++)
        pthread_join(tid[i], NULL);
    *base_units += unit_weight * items;
    report_progress(c, *base_units, 0);
}
