/* Monotonic wall-clock time for progress reports and benchmarks. */
#ifndef PRT_CORE_TIMER_H
#define PRT_CORE_TIMER_H

double prt_now_seconds(void);

/* Median of n values (sorts a copy of at most 1024 values). */
double prt_median(const double *values, int n);

#endif
