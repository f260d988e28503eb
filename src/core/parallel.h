/* A parallel for: items 0 .. count-1 handed out one at a time from a shared
 * counter to a number of threads, each call told which thread (0 .. threads-1)
 * runs it, so that per-thread scratch can be indexed by it. Which thread
 * takes which item, and in what order, varies from run to run: a caller whose
 * output must not depend on the thread count makes each item's result depend
 * on the item alone, never on the thread or on other items of the loop.
 *
 * Without a progress callback the calling thread takes items too (as thread
 * 0, beside threads-1 new ones); with one, `threads` new threads do the work
 * while the calling thread reports progress. */
#ifndef PRT_CORE_PARALLEL_H
#define PRT_CORE_PARALLEL_H

#include <stddef.h>

/* Most threads one loop runs on. */
#define PRT_PARALLEL_MAX_THREADS 256
/* Seconds between progress calls. */
#define PRT_PARALLEL_PROGRESS_PERIOD 0.2

/* Item `item` of the loop, run on thread `thread`. */
typedef void (*prt_parallel_fn)(void *user, int thread, size_t item);
/* Called on the thread that called prt_parallel_for with the number of items
 * finished so far. */
typedef void (*prt_parallel_progress_fn)(void *user, size_t items_done);

/* The online CPU count, 1 .. PRT_PARALLEL_MAX_THREADS. */
int prt_parallel_default_threads(void);

/* Runs fn(user, t, i) exactly once for each i in [0, count), on up to
 * `threads` threads (clamped to 1 .. PRT_PARALLEL_MAX_THREADS; no more than
 * count), and returns once every call has returned (their writes are then
 * visible to the caller). A thread that cannot be started leaves its share
 * to the others. progress (may be NULL): called when the threads are
 * started, every PRT_PARALLEL_PROGRESS_PERIOD seconds while they run, and
 * once after they have ended, with items_done == count. cpu_seconds (may be
 * NULL; `threads` entries): each thread's CPU time in the loop, 0 for those
 * not started. */
void prt_parallel_for(int threads, size_t count, prt_parallel_fn fn, void *user,
                     prt_parallel_progress_fn progress, double *cpu_seconds);

#endif
