#include "core/parallel.h"

#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <time.h>
#include <unistd.h>

typedef struct loop {
    size_t count;
    prt_parallel_fn fn;
    void *user;
    double *cpu_seconds;
    atomic_size_t next, done;  /* items handed out, items finished */
    pthread_mutex_t lock;
    pthread_cond_t ended;      /* signalled when running drops to 0 */
    int running;               /* started threads not yet finished */
} loop;

typedef struct worker {
    loop *l;
    int thread;
} worker;

int prt_parallel_default_threads(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (int)(n < PRT_PARALLEL_MAX_THREADS ? n : PRT_PARALLEL_MAX_THREADS) : 1;
}

static double thread_cpu_seconds(void)
{
    struct timespec t;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t) != 0)
        return 0;
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Takes items until none is left. */
static void run_items(loop *l, int thread)
{
    double cpu0 = l->cpu_seconds ? thread_cpu_seconds() : 0;
    for (;;) {
        size_t item = atomic_fetch_add_explicit(&l->next, 1, memory_order_relaxed);
        if (item >= l->count)
            break;
        l->fn(l->user, thread, item);
        atomic_fetch_add_explicit(&l->done, 1, memory_order_relaxed);
    }
    if (l->cpu_seconds)
        l->cpu_seconds[thread] = thread_cpu_seconds() - cpu0;
}

static void *worker_main(void *arg)
{
    worker *w = arg;
    run_items(w->l, w->thread);
    pthread_mutex_lock(&w->l->lock);
    if (--w->l->running == 0)
        pthread_cond_signal(&w->l->ended);
    pthread_mutex_unlock(&w->l->lock);
    return NULL;
}

/* Calls progress now and then every period until the started threads end. */
static void report_until_ended(loop *l, prt_parallel_progress_fn progress)
{
    pthread_mutex_lock(&l->lock);
    while (l->running > 0) {
        pthread_mutex_unlock(&l->lock);
        progress(l->user, atomic_load_explicit(&l->done, memory_order_relaxed));
        struct timespec deadline;
        clock_gettime(CLOCK_MONOTONIC, &deadline);
        long ns = deadline.tv_nsec + (long)(PRT_PARALLEL_PROGRESS_PERIOD * 1e9);
        deadline.tv_sec += ns / 1000000000L;
        deadline.tv_nsec = ns % 1000000000L;
        pthread_mutex_lock(&l->lock);
        while (l->running > 0 && pthread_cond_timedwait(&l->ended, &l->lock, &deadline) != ETIMEDOUT) {
        }
    }
    pthread_mutex_unlock(&l->lock);
}

void prt_parallel_for(int threads, size_t count, prt_parallel_fn fn, void *user,
                      prt_parallel_progress_fn progress, double *cpu_seconds)
{
    if (threads < 1)
        threads = 1;
    if (threads > PRT_PARALLEL_MAX_THREADS)
        threads = PRT_PARALLEL_MAX_THREADS;
    for (int t = 0; cpu_seconds && t < threads; t++)
        cpu_seconds[t] = 0;
    loop l = {.count = count, .fn = fn, .user = user, .cpu_seconds = cpu_seconds};
    atomic_init(&l.next, 0);
    atomic_init(&l.done, 0);
    pthread_mutex_init(&l.lock, NULL);
    pthread_condattr_t attr;
    pthread_condattr_init(&attr);
    pthread_condattr_setclock(&attr, CLOCK_MONOTONIC);
    pthread_cond_init(&l.ended, &attr);
    pthread_condattr_destroy(&attr);

    /* With progress to report, the calling thread only watches; without,
     * it is thread 0 and works beside the others. */
    int first = progress ? 0 : 1;
    int wanted = (size_t)threads < count ? threads : (int)count;
    pthread_t tid[PRT_PARALLEL_MAX_THREADS];
    worker w[PRT_PARALLEL_MAX_THREADS];
    int started = 0;
    for (int t = first; t < wanted; t++) {
        w[started] = (worker){.l = &l, .thread = t};
        pthread_mutex_lock(&l.lock);
        bool ok = pthread_create(&tid[started], NULL, worker_main, &w[started]) == 0;
        l.running += ok;
        pthread_mutex_unlock(&l.lock);
        if (!ok)
            break;
        started++;
    }
    if (progress && started > 0)
        report_until_ended(&l, progress);
    else if (count > 0)
        run_items(&l, 0); /* no progress, or no thread could be started */
    for (int t = 0; t < started; t++)
        pthread_join(tid[t], NULL);
    pthread_cond_destroy(&l.ended);
    pthread_mutex_destroy(&l.lock);
    if (progress)
        progress(user, count);
}
