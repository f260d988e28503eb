/* Monotonic wall-clock time, process CPU time and peak memory for progress
 * reports and benchmarks. */
#ifndef PRT_CORE_TIMER_H
#define PRT_CORE_TIMER_H

double prt_now_seconds(void);

/* CPU seconds of this process, all threads, user + system (lavapipe's
 * included): the work done, whatever else shares the cores. */
double prt_cpu_seconds(void);

/* Peak resident memory of this process so far (ru_maxrss), MiB; 0 if unknown. */
double prt_peak_mib(void);

/* Median of n values (sorts a copy of at most 1024 values). */
double prt_median(const double *values, int n);

#endif
