/* prt_parallel_for (core/parallel.h): every item runs exactly once for 1, 2
 * and 7 threads and 0, 1 and many items, with and without a progress
 * callback; thread indices stay in range and no two calls share one at the
 * same time; the progress callback runs on the calling thread, counts up to
 * the item count and comes periodically on a slow loop; per-thread CPU time
 * is reported. */
#include <pthread.h>
#include <stdatomic.h>
#include <time.h>

#include "core/parallel.h"
#include "test.h"

#define MAX_ITEMS 5000

typedef struct run {
    int threads;
    pthread_t caller;
    atomic_int hits[MAX_ITEMS];
    size_t out[MAX_ITEMS];          /* plain writes, read after the loop */
    atomic_int busy[PRT_PARALLEL_MAX_THREADS];
    atomic_int bad_thread, shared_thread, on_caller;
    int caller_thread_nonzero;      /* no-progress loop: caller ran as thread != 0 */
    long sleep_ns;                  /* per item */
    /* progress: only touched on the calling thread */
    int progress_calls, progress_bad_thread, progress_backwards;
    size_t last_done;
} run;

static void item_fn(void *user, int thread, size_t item)
{
    run *r = user;
    if (thread < 0 || thread >= r->threads) {
        atomic_fetch_add(&r->bad_thread, 1);
        return;
    }
    if (atomic_exchange(&r->busy[thread], 1) != 0)
        atomic_fetch_add(&r->shared_thread, 1);
    if (pthread_equal(pthread_self(), r->caller)) {
        atomic_fetch_add(&r->on_caller, 1);
        if (thread != 0)
            r->caller_thread_nonzero = 1;
    }
    atomic_fetch_add(&r->hits[item], 1);
    r->out[item] = 3 * item + 1;
    volatile double x = 0; /* a little work, so that threads overlap */
    for (int k = 0; k < 200; k++)
        x += (double)k * (double)item;
    (void)x;
    if (r->sleep_ns) {
        struct timespec ts = {0, r->sleep_ns};
        nanosleep(&ts, NULL);
    }
    atomic_store(&r->busy[thread], 0);
}

static void progress_fn(void *user, size_t done)
{
    run *r = user;
    if (!pthread_equal(pthread_self(), r->caller))
        r->progress_bad_thread++;
    if (done < r->last_done)
        r->progress_backwards++;
    r->last_done = done;
    r->progress_calls++;
}

static run R; /* large: not on the stack */

/* asked: the thread count passed (clamped to 1 .. PRT_PARALLEL_MAX_THREADS). */
static void check_run(int asked, size_t count, int with_progress, long sleep_ns, int min_calls)
{
    int threads = asked < 1 ? 1 : asked;
    memset(&R, 0, sizeof R);
    R.threads = threads;
    R.caller = pthread_self();
    R.sleep_ns = sleep_ns;
    double cpu[PRT_PARALLEL_MAX_THREADS];
    for (int t = 0; t < PRT_PARALLEL_MAX_THREADS; t++)
        cpu[t] = -1;
    prt_parallel_for(asked, count, item_fn, &R, with_progress ? progress_fn : NULL, cpu);
    char what[96];
    snprintf(what, sizeof what, "%d threads, %zu items, %s progress", asked, count,
             with_progress ? "with" : "without");
    int wrong = 0;
    for (size_t i = 0; i < count; i++)
        wrong += atomic_load(&R.hits[i]) != 1 || R.out[i] != 3 * i + 1;
    CHECK(wrong == 0, "%s: %d items not run exactly once", what, wrong);
    CHECK(atomic_load(&R.bad_thread) == 0, "%s: thread index out of range", what);
    CHECK(atomic_load(&R.shared_thread) == 0, "%s: one thread index in two calls at once", what);
    CHECK(!R.caller_thread_nonzero, "%s: the calling thread worked as a thread other than 0", what);
    if (with_progress) {
        CHECK(R.progress_bad_thread == 0, "%s: progress called off the calling thread", what);
        CHECK(R.progress_backwards == 0, "%s: items_done went backwards", what);
        CHECK(R.progress_calls >= min_calls, "%s: %d progress calls, want >= %d", what, R.progress_calls,
              min_calls);
        CHECK(R.last_done == count, "%s: last progress call says %zu done", what, R.last_done);
        CHECK(count == 0 || atomic_load(&R.on_caller) == 0, "%s: the calling thread ran %d items", what,
              atomic_load(&R.on_caller));
    }
    int cpu_bad = 0;
    double cpu_sum = 0;
    for (int t = 0; t < threads; t++) {
        cpu_bad += !(cpu[t] >= 0 && cpu[t] < 1e6);
        cpu_sum += cpu[t];
    }
    CHECK(cpu_bad == 0, "%s: CPU seconds not set or out of range", what);
    CHECK(count < 1000 || cpu_sum > 0, "%s: no CPU time reported", what);
    CHECK(threads >= PRT_PARALLEL_MAX_THREADS || cpu[threads] == -1, "%s: wrote past cpu_seconds", what);
}

int main(void)
{
    const int threads[] = {1, 2, 7};
    const size_t counts[] = {0, 1, MAX_ITEMS};
    for (int t = 0; t < 3; t++)
        for (int c = 0; c < 3; c++)
            for (int p = 0; p < 2; p++)
                check_run(threads[t], counts[c], p, 0, 1);
    /* thread counts out of range are clamped */
    check_run(0, 100, 0, 0, 1);
    check_run(-3, 100, 1, 0, 1);
    /* a loop of about 0.6 s: progress at the start, periodically, at the end */
    check_run(2, 120, 1, 10 * 1000 * 1000, 3);
    check_run(1, 60, 1, 10 * 1000 * 1000, 3);
    CHECK(prt_parallel_default_threads() >= 1 && prt_parallel_default_threads() <= PRT_PARALLEL_MAX_THREADS,
          "default threads %d", prt_parallel_default_threads());
    return prt_test_end("core_parallel");
}
